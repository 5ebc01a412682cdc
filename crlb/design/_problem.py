r"""The design problem: a deployment to plan and the accuracy it must reach.

:class:`DesignProblem` holds N agents uniform in an ``L x L`` square (or
given), the communication radius R, the LOS/NLOS ranging noise, the LOS
fraction(s) ``alpha``, the target RMSE and what must meet it: a per-deployment
statistic (:func:`parse_statistic`: ``"mean"``, ``"worst"`` or a quantile of
the agents such as ``"q90"``) met in a fraction ``reliability`` of random
deployments, within a budget of new anchors.

>>> p = DesignProblem(n_agents=12, size=100.0, radius=45.0, target=0.6, alpha=(0.5, 0.9))
>>> p.alphas.tolist(), p.describe_statistic()
([0.5, 0.9], 'network RMSE bound sqrt(tr F^-1 / N)')
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb._lib.validate import fraction, integer, positions_2d, positive
from crlb.errors import InvalidParameterError
from crlb.information import los_nlos_information
from crlb.noise import ExGaussian, Gaussian, NoiseModel

__all__ = ["DesignProblem", "parse_statistic", "statistic_label"]

_Q_RE = re.compile(r"^q(\d+(?:\.\d*)?)$")


def parse_statistic(statistic: str) -> tuple[str, float | None]:
    """``("mean", None)``, ``("worst", None)`` or ``("quantile", q)`` from ``"q90"`` etc.

    Parameters
    ----------
    statistic : str
        ``"mean"``, ``"worst"`` or ``"q<percent>"``.

    Returns
    -------
    (str, float or None)
        The kind and, for a quantile, its level in (0, 1).

    Raises
    ------
    InvalidParameterError
        Unknown name, or a quantile outside (0, 100) percent.

    Examples
    --------
    >>> parse_statistic("q90"), parse_statistic("mean")
    (('quantile', 0.9), ('mean', None))
    """
    if statistic in ("mean", "worst"):
        return statistic, None
    m = _Q_RE.match(statistic) if isinstance(statistic, str) else None
    if m is None:
        raise InvalidParameterError(
            f"statistic must be 'mean', 'worst' or a quantile 'q<percent>' such as 'q90', "
            f"got {statistic!r}"
        )
    q = float(m.group(1)) / 100.0
    if not 0 < q < 1:
        raise InvalidParameterError(
            f"statistic {statistic!r}: the quantile must be in (0, 100) percent, got {100 * q:g}"
        )
    return "quantile", q


def statistic_label(statistic: str) -> str:
    """The statistic named in words, for reports and axis labels.

    Parameters
    ----------
    statistic : str
        ``"mean"``, ``"worst"`` or ``"q<percent>"``.

    Returns
    -------
    str

    Raises
    ------
    InvalidParameterError
        An unknown statistic (see :func:`parse_statistic`).

    Examples
    --------
    >>> statistic_label("worst"), statistic_label("q90")
    ("worst agent's RMSE bound", '90th-percentile agent RMSE bound')
    """
    kind, q = parse_statistic(statistic)
    if kind == "mean":
        return "network RMSE bound sqrt(tr F^-1 / N)"
    if kind == "worst":
        return "worst agent's RMSE bound"
    return f"{100 * q:g}th-percentile agent RMSE bound"


def _positions(name: str, value: Any) -> tuple[tuple[float, float], ...] | None:
    return tuple((float(x), float(y)) for x, y in positions_2d(name, value)) or None


def _alpha(value: Any) -> float | tuple[float, ...]:
    if isinstance(value, (str, bytes, bool)):
        raise InvalidParameterError(f"alpha must be a number or a list in [0, 1], got {value!r}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"alpha must be a number or a list in [0, 1], got {value!r}"
        ) from None
    if a.ndim > 1 or a.size == 0:
        raise InvalidParameterError(f"alpha must be a number or a 1-D list, got {value!r}")
    bad = np.flatnonzero(~(np.isfinite(a) & (a >= 0) & (a <= 1)).ravel())
    if bad.size:
        raise InvalidParameterError(f"alpha must be in [0, 1], got {float(a.ravel()[bad[0]])!r}")
    return float(a) if a.ndim == 0 else tuple(map(float, a))


@dataclass(frozen=True)
class DesignProblem:
    """A deployment to plan and the accuracy it must reach.

    Parameters
    ----------
    n_agents : int
        Number of agents N (uniform in the field, unless ``agent_positions``).
    size : float
        Side L of the square field [m] (see :meth:`from_density`).
    radius : float
        Communication radius R [m]: every pair within R measures its range.
    target : float
        Target RMSE bound [m] for ``statistic``.
    alpha : float or sequence of float
        LOS fraction(s) in [0, 1]; several give the feasible region.
    los, nlos : NoiseModel
        LOS and NLOS ranging noise [m] (default N(0, 1 m^2) and an ex-Gaussian
        with sigma = 1 m and mean excess delay tau = 5 m, as in the CLI).
    statistic : str
        Per deployment: ``"mean"``, ``"worst"`` or a quantile of the agents
        such as ``"q90"`` (:func:`crlb.design.deployment_statistic`).
    reliability : float
        Fraction of random deployments that must meet the target, in (0, 1).
    max_anchors : int
        Anchor budget: the largest M searched (beyond it the answer is
        "infeasible").
    anchors : array_like (M0, 2), optional
        Anchors already in place [m]; the answer counts the *new* anchors.
    agent_positions : array_like (N, 2), optional
        A given agent deployment [m] instead of uniform random agents (the
        Monte Carlo then randomizes the new anchors only).
    torus : bool
        Wrap the field into a torus (no boundary effects, as the law assumes).
    confidence : float
        Confidence level of every interval, in (0, 1).
    rho : float, optional
        Probability that a new anchor is within R of an agent, for the law;
        default the exact value (:func:`crlb.scaling.rho_square`, or
        :func:`crlb.scaling.rho_torus` on a torus).

    Raises
    ------
    InvalidParameterError
        A field outside its domain (the message names it).
    IrregularDensityError
        A noise model violates the assumptions of Theorem 1.

    Examples
    --------
    >>> p = DesignProblem.from_density(16, 1e-3, radius=50.0, target=1.0)
    >>> round(p.size, 3), p.statistic, p.reliability
    (126.491, 'mean', 0.9)
    >>> DesignProblem(n_agents=4, size=10.0, radius=5.0, target=1.0, alpha=1.5)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: alpha must be in [0, 1], got 1.5
    """

    n_agents: int
    size: float
    radius: float
    target: float
    alpha: float | tuple[float, ...] = 0.5
    los: NoiseModel = field(default_factory=lambda: Gaussian(1.0))
    nlos: NoiseModel = field(default_factory=lambda: ExGaussian(1.0, tau=5.0))
    statistic: str = "mean"
    reliability: float = 0.9
    max_anchors: int = 1000
    anchors: Any = None
    agent_positions: Any = None
    torus: bool = False
    confidence: float = 0.95
    rho: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "n_agents", integer("n_agents", self.n_agents, minimum=1))
        set_(self, "size", positive("size [m]", self.size))
        set_(self, "radius", positive("radius [m]", self.radius))
        set_(self, "target", positive("target [m]", self.target))
        set_(self, "alpha", _alpha(self.alpha))
        for name in ("los", "nlos"):
            if not isinstance(getattr(self, name), NoiseModel):
                raise InvalidParameterError(
                    f"{name} must be a crlb.noise model, got {getattr(self, name)!r}"
                )
        parse_statistic(self.statistic)
        set_(self, "reliability", fraction("reliability", self.reliability, interval="(0, 1)"))
        set_(self, "max_anchors", integer("max_anchors", self.max_anchors, minimum=1))
        set_(self, "anchors", _positions("anchors", self.anchors))
        pos = _positions("agent_positions", self.agent_positions)
        if pos is not None and len(pos) != self.n_agents:
            raise InvalidParameterError(
                f"agent_positions has {len(pos)} positions but n_agents = {self.n_agents}"
            )
        set_(self, "agent_positions", pos)
        set_(self, "torus", bool(self.torus))
        set_(self, "confidence", fraction("confidence", self.confidence, interval="(0, 1)"))
        if self.rho is not None:
            set_(self, "rho", fraction("rho", self.rho, interval="(0, 1]"))
        self.g()  # validates the noise models
        self.rho_value()  # and that rho is a probability (R not vanishingly small for L)

    @classmethod
    def from_density(cls, n_agents: int, density: float, **kw: Any) -> DesignProblem:
        """The problem with ``size = sqrt(n_agents / density)``, density in agents/m^2."""
        d = positive("density [1/m^2]", density)
        n = integer("n_agents", n_agents, minimum=1)
        return cls(n_agents=n_agents, size=math.sqrt(n / d), **kw)

    @property
    def alphas(self) -> NDArray[np.float64]:
        """The LOS fraction(s) as a 1-D array."""
        return np.atleast_1d(np.asarray(self.alpha, dtype=float))

    def g(self) -> NDArray[np.float64]:
        """Fisher information g(alpha) [1/m^2] of the LOS/NLOS mixture at each alpha."""
        return np.atleast_1d(los_nlos_information(self.alphas, self.los, self.nlos))

    def rho_value(self) -> tuple[float, str]:
        """``(rho, how)``: the law's probability that a new anchor is within R of an agent."""
        from crlb.scaling import rho_square, rho_torus

        if self.rho is not None:
            return self.rho, "given"
        if self.torus:
            return rho_torus(self.radius, self.size), "exact on the torus, rho_torus"
        return (
            rho_square(self.radius, self.size),
            "exact mean pair probability in the square, rho_square = pi r^2 - 8/3 r^3 + r^4/2",
        )

    def describe_statistic(self) -> str:
        """The statistic that must meet the target, in words (:func:`statistic_label`)."""
        return statistic_label(self.statistic)

    def describe(self) -> str:
        """One line describing the deployment."""
        where = "torus" if self.torus else "square"
        agents = "given" if self.agent_positions else "uniform"
        extra = f", {len(self.anchors)} existing anchors" if self.anchors else ""
        return (
            f"N = {self.n_agents} agents ({agents}) in a {self.size:g} m x {self.size:g} m "
            f"{where}, R = {self.radius:g} m{extra}; LOS {self.los!r}, NLOS {self.nlos!r}"
        )
