r"""Motion models for the mobile CRLB: linear-Gaussian dynamics with position-only network data.

The mobile bound of :mod:`crlb.mobile` links the steps by the paper's INS
random walk. Here each agent carries a state ``x`` of ``s`` components
(position, optionally velocity and acceleration) that evolves as

.. math::

    x_{t+1}(m) = A\, x_t(m) + w_t(m), \qquad w_t(m) \sim \mathcal{N}(0, Q),

with the same ``A`` and ``Q`` (``s x s``) for every agent. The network
measurements of step ``t`` see the positions only (their Fisher matrix
``F(t) = sum_c g(p_c) F_G^c(t)`` as in :mod:`crlb.mobile`); each agent's own
sensors add ``S = H^T R^{-1} H`` per step (INS velocity readings: ``H`` picks
the velocity, ``R = sigma_ins^2 I``), and an optional prior ``J_0`` informs
the first state. With ``W = Q^{-1}`` the Fisher matrix of all states is block
tridiagonal in time (blocks of ``N s``):

.. math::

    F_{tt} = F(t) + S + [t = 1] J_0 + [t < T] A^T W A + [t > 1] W, \qquad
    F_{t,t+1} = -A^T W,

each matrix acting on every agent (``A`` stands for ``A kron I_N``).

Singular ``Q`` is refused: the information form needs ``Q^{-1}``. All presets
have a positive definite ``Q``. ``A`` must be invertible (every motion model of
this kind is: ``A`` is the exponential of a drift matrix). Both are judged, and
the recursions run, in balanced units: the non-position components rescaled by
powers of two (exact) so that their process noise is comparable to the
positions' (the NCA ``Q`` at ``dt = 1 ms`` spans 14 orders of magnitude in
seconds, its correlation matrix none).

Bounds
    The causal (filtering) bound is the posterior CRLB recursion of Tichavsky,
    Muravchik and Nehorai (1998): with ``Y_1 = F(1) + S + J_0``,

    .. math:: Y_{t+1} = (Q + A Y_t^{-1} A^T)^{-1} + F(t+1) + S,

    computed as ``W (Ỹ + W)^{-1} Ỹ`` with ``Ỹ = A^{-T} Y_t A^{-1}`` (the
    information about ``A x_t``): only ``Ỹ + W``, positive definite, is
    factored, and a state that is not identifiable (``Y_t`` singular) passes
    no information. The full (smoothing) bound adds the backward messages
    ``Z_t = A^T W (M + W)^{-1} M A``, ``M = F(t+1) + S + Z_{t+1}``:
    ``J_t = Y_t + Z_t`` and ``J_t^{-1} = [F^{-1}]_{tt}``. Where the link is
    far weaker than the information it carries (``lambda_min(W) <
    WEAK_LINK max M_ii``) the pass goes through the eigenvalues of ``M``, as in
    :mod:`crlb.linalg`. Cost ``O(T (N s)^3)``: per step two links and two
    marginals, each one Cholesky factor, its triangular inverse and (links)
    two triangular products; every product with ``A``, ``W`` or ``S`` (``X
    kron I_N``) is ``O((N s)^2 s)``. Memory ``O(T (N s)^2)``: the filtered
    informations, as lower triangles, are kept for the smoother. The
    recursions live in ``crlb._motion_recursion``.

Presets
    :func:`random_walk` (the paper's INS, the bound of :mod:`crlb.mobile`
    exactly), :func:`constant_velocity` (white acceleration) and
    :func:`constant_acceleration` (white jerk), with the discretized ``Q`` of
    Bar-Shalom, Li and Kirubarajan (2001), Sections 6.2.2 and 6.2.3.

Examples
--------
One agent on a line ranges to an anchor (information 1 m^-2 per step), nearly
constant velocity with ``q = 1 m^2/s^3`` at ``dt = 1 s``. At the first step
its velocity is unknown (inf); from the second on the dynamics tie it to the
positions. The smoother carries the later fixes back.

>>> import numpy as np
>>> b = motion_block_bounds(np.ones((3, 1, 1)), constant_velocity(1.0, 1.0, dim=1))
>>> b.causal_rmse[:, 0].round(4)
array([1.   , 1.   , 0.922])
>>> b.causal_velocity_rmse[:, 0].round(4)
array([   inf, 1.5275, 1.0626])
>>> b.full_rmse[:, 0].round(4)
array([0.922 , 0.6325, 0.922 ])
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.jsonio import json_ready
from crlb._lib.validate import integer, real
from crlb.linalg import CERT, DEFAULT_RTOL, EPS, as_information_blocks, check_psd_blocks, check_rtol

from ._motion_recursion import Layout, Link, layout, permuted, sweeps
from .bounds import agent_labels, rmse_summary
from .errors import InvalidParameterError
from .mobile import MobileBounds

__all__ = [
    "MotionBounds",
    "MotionModel",
    "constant_acceleration",
    "constant_velocity",
    "motion_block_bounds",
    "random_walk",
]


def _matrix(name: str, value: ArrayLike, s: int | None, unit: str) -> NDArray[np.float64]:
    """``value`` as a finite real (s, s) float array (any square size if ``s`` is None)."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = np.asarray("")
    if arr.dtype.kind not in "iuf":
        raise InvalidParameterError(
            f"{name} must be a real matrix [{unit}], got {value!r:.80}", param=name
        )
    arr = arr.astype(np.float64)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] < 1:
        want = "square" if s is None else f"of shape ({s}, {s})"
        raise InvalidParameterError(
            f"{name} must be a {want} matrix [{unit}], got shape {arr.shape}", param=name
        )
    if s is not None and arr.shape != (s, s):
        raise InvalidParameterError(
            f"{name} must have shape ({s}, {s}) (the state dimension of A), got {arr.shape}",
            param=name,
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError(
            f"{name} must be finite [{unit}], got {arr.tolist()}", param=name
        )
    return arr


def _symmetric(name: str, M: NDArray[np.float64]) -> None:
    asym = float(np.max(np.abs(M - M.T)))
    if asym > 1e-12 * float(np.max(np.abs(M))):  # rounding level of a symmetric assembly
        raise InvalidParameterError(
            f"{name} must be symmetric (max |{name} - {name}^T| = {asym:.3g})", param=name
        )


def _psd(name: str, M: NDArray[np.float64]) -> NDArray[np.float64]:
    _symmetric(name, M)
    M = 0.5 * (M + M.T)
    lam = np.linalg.eigvalsh(M)
    if lam[0] < -1e-10 * max(float(np.max(np.diag(M))), 0.0):  # the test of check_psd_blocks
        raise InvalidParameterError(
            f"{name} must be positive semidefinite (eigenvalue {lam[0]:.3g})", param=name
        )
    return M


def _indices(name: str, value, s: int) -> tuple[int, ...]:
    try:
        idx = tuple(integer(f"{name}[{i}]", v, minimum=0) for i, v in enumerate(value))
    except TypeError:
        raise InvalidParameterError(
            f"{name} must be a sequence of state indices, got {value!r:.80}", param=name
        ) from None
    if not 1 <= len(idx) <= 3 or len(set(idx)) != len(idx) or max(idx) >= s:
        raise InvalidParameterError(
            f"{name} must be 1 to 3 distinct indices in 0..{s - 1} (one per coordinate), "
            f"got {value!r}",
            param=name,
        )
    return idx


@dataclass(frozen=True, eq=False)
class MotionModel:
    r"""Linear-Gaussian dynamics of one agent's state, ``x_{t+1} = A x_t + w_t``, ``w_t ~ N(0, Q)``.

    Compares and hashes by identity; the array fields are read-only.

    Parameters
    ----------
    A : array_like, shape (s, s)
        State transition of one step (invertible).
    Q : array_like, shape (s, s)
        Process noise covariance of one step, symmetric positive definite
        [units of the state squared: m^2, m^2/s^2, ...].
    positions : sequence of int
        The state components that are the position coordinates, in the
        order ``x, y(, z)`` of the network (``d`` = their number).
    velocities : sequence of int, optional
        The velocity components (same order), for the velocity bounds.
    step_information : array_like, shape (s, s), optional
        ``H^T R^{-1} H`` of each agent's own sensors, added at every step
        (positive semidefinite; e.g. INS velocity readings). Zero if omitted.
    prior : array_like, shape (s, s), optional
        Information ``J_0`` about each agent's state at the first step
        (positive semidefinite). Zero (no prior) if omitted.
    name : str
        A label for reports.

    Raises
    ------
    InvalidParameterError
        A matrix of the wrong shape, not finite, ``Q`` not symmetric positive
        definite (a singular ``Q`` is refused: the information form needs
        ``Q^{-1}``), ``A`` singular, an information matrix not symmetric
        positive semidefinite, bad component indices (the message names the
        parameter).

    Examples
    --------
    >>> m = MotionModel(A=[[1.0]], Q=[[0.25]], positions=[0])
    >>> m.state_dim, m.dim
    (1, 1)
    >>> MotionModel(A=[[1.0, 1.0], [0.0, 1.0]], Q=[[1.0, 0.0], [0.0, 0.0]], positions=[0])
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: Q must be positive definite (a singular process noise ...
    """

    A: NDArray[np.float64]
    Q: NDArray[np.float64]
    positions: tuple[int, ...]
    velocities: tuple[int, ...] | None = None
    step_information: NDArray[np.float64] | None = None
    prior: NDArray[np.float64] | None = None
    name: str = "custom"

    def __post_init__(self) -> None:
        A = _matrix("A", self.A, None, "1")
        s = A.shape[0]
        Q = _matrix("Q", self.Q, s, "state^2")
        _symmetric("Q", Q)
        Q = 0.5 * (Q + Q.T)
        # Judged on Q and A in balanced units (a state scaled to unit process noise): a
        # well-posed model at dt = 1 ms must not look singular because of the units.
        qd = np.diag(Q)
        r = 1.0 / np.sqrt(np.where(qd > 0, qd, 1.0))
        lam = np.linalg.eigvalsh(Q * r[:, None] * r[None, :])
        if not (np.all(qd > 0) and lam[0] > CERT * EPS * s * lam[-1]):
            raise InvalidParameterError(
                "Q must be positive definite (a singular process noise is not supported: the "
                "information form needs Q^-1); scaled to unit diagonal its eigenvalues are "
                f"{lam[0]:.3g} .. {lam[-1]:.3g}",
                param="Q",
            )
        sv = np.linalg.svd(A * r[:, None] / r[None, :], compute_uv=False)
        if not sv[-1] > CERT * EPS * s * sv[0]:
            raise InvalidParameterError(
                f"A must be invertible (singular values {sv[0]:.3g} .. {sv[-1]:.3g} in the units "
                "where Q has a unit diagonal)",
                param="A",
            )
        pos = _indices("positions", self.positions, s)
        vel = None
        if self.velocities is not None:
            vel = _indices("velocities", self.velocities, s)
            if len(vel) != len(pos) or set(vel) & set(pos):
                raise InvalidParameterError(
                    f"velocities must be {len(pos)} indices (one per coordinate) disjoint from "
                    f"positions {pos}, got {self.velocities!r}",
                    param="velocities",
                )
        zeros = np.zeros((s, s))
        S = zeros if self.step_information is None else self.step_information
        S = _psd("step_information", _matrix("step_information", S, s, "1/state^2"))
        P0 = zeros if self.prior is None else self.prior
        P0 = _psd("prior", _matrix("prior", P0, s, "1/state^2"))
        for key, value in (
            ("A", A),
            ("Q", Q),
            ("positions", pos),
            ("velocities", vel),
            ("step_information", S),
            ("prior", P0),
            ("name", str(self.name)),
        ):
            object.__setattr__(self, key, value)
        freeze_arrays(self)

    @property
    def state_dim(self) -> int:
        """Components per agent ``s``."""
        return int(self.A.shape[0])

    @property
    def dim(self) -> int:
        """Position coordinates per agent ``d``."""
        return len(self.positions)


def _kinematic(order: int, dt: float, dim: int) -> tuple[NDArray, NDArray]:
    """``A`` and ``Q / q`` of the white-noise model of the ``order``-th derivative, per axis.

    State ``[p, v(, a)]`` per axis; ``A_ij = dt^(j-i)/(j-i)!`` and
    ``Q_ij = q dt^(2m-1-i-j) / ((2m-1-i-j) (m-1-i)! (m-1-j)!)`` for ``m = order``
    components, the integral of ``e^{A tau} b b^T e^{A^T tau}`` over one step.
    """
    m = order
    i, j = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    fact = np.vectorize(math.factorial)
    k = np.maximum(j - i, 0)
    A1 = np.where(j >= i, dt**k / fact(k), 0.0)
    e = 2 * m - 1 - i - j
    Q1 = dt**e / (e * fact(m - 1 - i) * fact(m - 1 - j))
    eye = np.eye(dim)
    return np.kron(A1, eye), np.kron(Q1, eye)  # component o*d + a: derivative o, axis a


def _dim(dim) -> int:
    if integer("dim", dim) not in (1, 2, 3):
        raise InvalidParameterError(f"dim must be 1, 2 or 3, got {dim!r}", param="dim")
    return int(dim)


def _velocity_information(sigma_ins, d: int, s: int) -> NDArray | None:
    if sigma_ins is None:
        return None
    v = real("sigma_ins", sigma_ins, unit="m/s", minimum=0.0, allow_inf=True)
    S = np.zeros((s, s))
    if math.isfinite(v):
        S[d : 2 * d, d : 2 * d] = np.eye(d) / v**2
    return S


def random_walk(sigma: float, dim: int = 2, *, prior: ArrayLike | None = None) -> MotionModel:
    r"""The paper's INS random walk: ``x_{t+1} = x_t + w_t``, ``w_t ~ N(0, sigma^2 I_d)``.

    Parameters
    ----------
    sigma : float
        Displacement noise per step and coordinate [m] (``sigma_ins dt`` of
        :func:`crlb.mobile.displacement_sigma`), finite and > 0.
    dim : int
        Coordinates ``d``.
    prior : array_like, shape (d, d), optional
        Information about the first position [1/m^2].

    Returns
    -------
    MotionModel
        ``s = d``, the state is the position; with it
        :func:`crlb.mobile_bounds` gives the bound of the INS path to
        rounding.

    Examples
    --------
    >>> random_walk(0.5, dim=1).Q
    array([[0.25]])
    """
    d = _dim(dim)
    sig = real("sigma", sigma, unit="m", minimum=0.0)
    return MotionModel(
        A=np.eye(d), Q=sig**2 * np.eye(d), positions=range(d), prior=prior, name="random_walk"
    )


def constant_velocity(
    q: float,
    dt: float,
    dim: int = 2,
    *,
    sigma_ins: float | None = None,
    prior: ArrayLike | None = None,
) -> MotionModel:
    r"""Nearly constant velocity: white acceleration of spectral density ``q`` [m^2/s^3].

    Parameters
    ----------
    q : float
        Power spectral density of the acceleration noise per axis [m^2/s^3], > 0.
    dt : float
        Time step [s], > 0.
    dim : int
        Coordinates ``d``.
    sigma_ins : float, optional
        INS velocity readings at every step, noise per coordinate [m/s]
        (``inf``: none).
    prior : array_like, shape (2d, 2d), optional
        Information about the first state [1/m^2, 1/(m^2/s^2)].

    Returns
    -------
    MotionModel
        State ``[p_1..p_d, v_1..v_d]`` (``s = 2d``), ``A = [[I, dt I], [0, I]]``,
        ``Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]] kron I_d`` (Bar-Shalom et
        al. 2001, eq. 6.2.2-12).

    Examples
    --------
    >>> m = constant_velocity(2.0, 0.5, dim=1)
    >>> m.A.tolist(), m.Q.tolist()
    ([[1.0, 0.5], [0.0, 1.0]], [[0.08333333333333333, 0.25], [0.25, 1.0]])
    """
    return _kinematic_model("constant_velocity", 2, q, dt, dim, sigma_ins, prior)


def constant_acceleration(
    q: float,
    dt: float,
    dim: int = 2,
    *,
    sigma_ins: float | None = None,
    prior: ArrayLike | None = None,
) -> MotionModel:
    r"""Nearly constant acceleration: white jerk of spectral density ``q`` [m^2/s^5].

    Parameters
    ----------
    q : float
        Power spectral density of the jerk noise per axis [m^2/s^5], > 0.
    dt : float
        Time step [s], > 0.
    dim : int
        Coordinates ``d``.
    sigma_ins : float, optional
        INS velocity readings at every step, noise per coordinate [m/s].
    prior : array_like, shape (3d, 3d), optional
        Information about the first state.

    Returns
    -------
    MotionModel
        State ``[p, v, a]`` per axis, axis-minor (``s = 3d``), ``A`` with
        ``dt`` and ``dt^2/2``, and ``Q = q [[dt^5/20, dt^4/8, dt^3/6],
        [dt^4/8, dt^3/3, dt^2/2], [dt^3/6, dt^2/2, dt]] kron I_d``
        (Bar-Shalom et al. 2001, eq. 6.2.3-8).

    Examples
    --------
    >>> m = constant_acceleration(1.0, 1.0, dim=1)
    >>> m.Q[0].tolist()
    [0.05, 0.125, 0.16666666666666666]
    """
    return _kinematic_model("constant_acceleration", 3, q, dt, dim, sigma_ins, prior)


def _kinematic_model(name, order, q, dt, dim, sigma_ins, prior) -> MotionModel:
    d = _dim(dim)
    qq = real("q", q, unit="m^2/s^3" if order == 2 else "m^2/s^5", minimum=0.0)
    step = real("dt", dt, unit="s", minimum=0.0)
    A, Q1 = _kinematic(order, step, d)
    return MotionModel(
        A=A,
        Q=qq * Q1,
        positions=range(d),
        velocities=range(d, 2 * d),
        step_information=_velocity_information(sigma_ins, d, order * d),
        prior=prior,
        name=name,
    )


@dataclass(frozen=True, eq=False)
class MotionBounds(MobileBounds):
    """Position and velocity CRLB of every agent at every step under a motion model.

    The position fields are those of :class:`crlb.MobileBounds` (so
    :meth:`~crlb.MobileBounds.at` and the summaries work unchanged).

    Attributes
    ----------
    full_velocity_rmse, causal_velocity_rmse : ndarray, shape (T, N), or None
        ``sqrt(trace)`` of the velocity covariance bound [m/s]; ``inf`` where
        not identifiable; ``None`` when not computed or the model has no
        velocity.
    full_velocity_cov, causal_velocity_cov : ndarray, shape (T, N, d, d), or None
        Velocity covariance bounds [m^2/s^2].
    full_velocity_identifiable, causal_velocity_identifiable : ndarray of bool or None
    model : MotionModel
    """

    full_velocity_rmse: NDArray[np.float64] | None
    causal_velocity_rmse: NDArray[np.float64] | None
    full_velocity_cov: NDArray[np.float64] | None
    causal_velocity_cov: NDArray[np.float64] | None
    full_velocity_identifiable: NDArray[np.bool_] | None
    causal_velocity_identifiable: NDArray[np.bool_] | None
    model: MotionModel

    def to_dict(self) -> dict:
        """:meth:`crlb.MobileBounds.to_dict` plus ``full_velocity`` and ``causal_velocity``
        (the same layout, [m/s]) and the model's name."""
        out = super().to_dict()
        for which in ("full", "causal"):
            rmse = getattr(self, f"{which}_velocity_rmse")
            ok = getattr(self, f"{which}_velocity_identifiable")
            part = None
            if rmse is not None:
                steps = [json_ready(rmse_summary(r, o)) for r, o in zip(rmse, ok, strict=True)]
                part = {"rmse": json_ready(rmse), "identifiable": ok.tolist()}
                part["mean_rmse"] = [s["mean_rmse"] for s in steps]
            out[f"{which}_velocity"] = part
        out["motion"] = self.model.name
        return out


def motion_block_bounds(
    measurement_blocks: ArrayLike,
    motion: MotionModel,
    *,
    agents: Sequence[Hashable] | None = None,
    smoothing: bool = True,
    causal: bool = True,
    rtol: float = DEFAULT_RTOL,
    check_input: bool = True,
) -> MotionBounds:
    r"""Full and causal CRLB of positions and velocities under a motion model, from the blocks.

    Parameters
    ----------
    measurement_blocks : array_like, shape (T, d N, d N)
        ``F(t)``: Fisher matrix of the network measurements of step ``t`` about
        the positions, in the ordering ``[x_1..x_N, y_1..y_N(, z_1..z_N)]``
        [1/m^2] (as for :func:`crlb.mobile.block_tridiagonal_bounds`).
    motion : MotionModel
        The dynamics, own-sensor information and prior of every agent.
    agents : sequence, optional
        Agent labels (default ``0..N-1``).
    smoothing, causal : bool
        Which bounds to compute (the other fields are ``None``).
    rtol : float
        Identifiability tolerance (as in :func:`crlb.position_bounds`).
    check_input : bool
        Check that every block is symmetric positive semidefinite.

    Returns
    -------
    MotionBounds

    Raises
    ------
    InvalidParameterError
        ``motion`` not a :class:`MotionModel`, blocks of the wrong shape (not a
        multiple of the model's ``d``), non-finite, asymmetric or indefinite
        blocks, or informations too far apart for the float range.

    Notes
    -----
    The recursions of the module docstring; the filtered informations
    ``Y_t`` (``T (N s)^2`` floats) are kept for the smoother. All
    informations are scaled by one even power of two, which is exact.

    Examples
    --------
    A random walk gives the bound of :func:`crlb.mobile.block_tridiagonal_bounds`:

    >>> import numpy as np
    >>> from crlb.mobile import block_tridiagonal_bounds
    >>> b = motion_block_bounds(np.ones((4, 1, 1)), random_walk(1.0, dim=1))
    >>> ref = block_tridiagonal_bounds(np.ones((4, 1, 1)), 1.0, dim=1)
    >>> bool(np.allclose(b.causal_cov, ref.causal_cov, rtol=1e-14))
    True
    """
    if not isinstance(motion, MotionModel):
        raise InvalidParameterError(
            f"motion must be a crlb.motion.MotionModel, got {motion!r:.80}", param="motion"
        )
    G = as_information_blocks(measurement_blocks, "measurement_blocks")
    n = G.shape[1]
    d = motion.dim
    if n % d:
        raise InvalidParameterError(
            f"measurement_blocks have {n} rows, not a multiple of the model's dim={d}",
            param="measurement_blocks",
        )
    N = n // d
    labels = agent_labels(agents, N)
    check_rtol(rtol)
    if check_input:
        check_psd_blocks(G, "measurement_blocks")
    lay = layout(motion, N)
    k = _scale(G, motion)
    Q = permuted(motion.Q, lay, 1.0)
    e = _balance(np.diag(Q), lay)  # x' = 2**e x: the same problem, balanced units
    up, down = e[:, None] + e[None, :], e[:, None] - e[None, :]
    with np.errstate(under="ignore"):  # exact but for entries below 2**-1022 of the largest
        S = np.ldexp(permuted(motion.step_information, lay, 1.0), -k - up)
        P0 = np.ldexp(permuted(motion.prior, lay, 0.0), -k - up)
        Qs = np.ldexp(Q, k + up)
        A = np.ldexp(permuted(motion.A, lay, 1.0), down)
    if not (np.all(np.isfinite(Qs)) and np.all(np.isfinite(S))):
        raise InvalidParameterError(
            "the process noise Q and the measurement information differ by more than the float "
            "range: the bounds cannot be computed in these units",
            param="motion",
        )
    nb = 2 * N if motion.velocities else N
    blocks = np.arange(nb)[:, None] + (lay.m * N) * np.arange(d)[None, :]  # pseudo-agents
    parts: dict = {}
    if smoothing or causal:
        raw = dict(
            zip(
                ("causal", "full"),
                sweeps(
                    G,
                    k,
                    lay,
                    Link(A, Qs, N),
                    S,
                    P0,
                    blocks,
                    rtol,
                    causal=causal,
                    smoothing=smoothing,
                ),
                strict=True,
            )
        )
        for which, (cov, ok) in ((w, r) for w, r in raw.items() if r is not None):
            parts[which] = _marginal_bounds(cov, ok, lay, motion, k, e, labels)
    fields = {}
    for which in ("full", "causal"):
        pos, vel = parts.get(which, ((None,) * 3, (None,) * 3))
        fields[f"{which}_rmse"], fields[f"{which}_cov"], fields[f"{which}_localizable"] = pos
        (
            fields[f"{which}_velocity_rmse"],
            fields[f"{which}_velocity_cov"],
            fields[f"{which}_velocity_identifiable"],
        ) = vel
    return MotionBounds(agents=labels, model=motion, **fields)


def _balance(q_diag: NDArray[np.float64], lay: Layout) -> NDArray[np.intp]:
    """Per-slot powers of two ``e`` with ``2**(2 e_c) Q_cc`` near the positions' ``Q_pp``.

    The positions keep their unit (``e = 0``: the network blocks are used as
    they are); velocity and acceleration are measured in units that make
    their process noise comparable (at ``dt = 1 ms`` the NCA ``Q`` spans 14
    orders of magnitude in seconds, its correlation matrix none). Powers of
    two make the change of units exact.
    """
    logq = np.log2(q_diag)
    pos = np.arange(lay.d) * lay.m
    e = np.round(0.5 * (np.mean(logq[pos]) - logq)).astype(np.intp)
    e[pos] = 0
    return e


def _scale(G: NDArray[np.float64], motion: MotionModel) -> int:
    """An even ``k`` with the largest information ``2**-k`` in [0.25, 1) (as in crlb.mobile)."""
    top = max(float(G.max()), -float(G.min()))  # max |G| without a copy of G
    if top == 0.0:
        top = float(np.max(np.abs(np.linalg.inv(motion.Q))))
    return 2 * (math.frexp(top)[1] // 2) if 0.0 < top < math.inf else 0


def _marginal_bounds(cov, ok, lay: Layout, motion: MotionModel, k, e, labels):
    """Position and velocity bounds from the blocks ``cov`` (T, pseudo-agents, d, d) of each
    step's inverse information, back in the model's units (the information scaled by
    ``2**-k``, the state by ``2**e``); ``inf`` where not identifiable."""
    N, d = lay.N, lay.d
    cov[~ok] = np.inf
    ev = e[np.arange(d) * lay.m + 1] if motion.velocities else np.zeros(d, dtype=np.intp)
    with np.errstate(over="ignore"):  # checked below: a bound beyond the float range
        cov = np.ldexp(cov, -k)
        cov[:, N:] = np.ldexp(cov[:, N:], -(ev[:, None] + ev[None, :]))
        rmse = np.sqrt(np.trace(cov, axis1=2, axis2=3))
    bad = ok & ~(np.isfinite(rmse) & np.isfinite(cov).all(axis=(2, 3)))
    if bad.any():
        t, a = (int(i[0]) for i in np.nonzero(bad))
        raise InvalidParameterError(
            f"the bound of agent {labels[a % N]!r} at step t = {t + 1} exceeds the float range: "
            "the information is too small in these units",
            param="measurement_blocks",
        )
    pos = (rmse[:, :N], cov[:, :N], ok[:, :N])
    if not motion.velocities:
        return pos, (None, None, None)
    return pos, (rmse[:, N:], cov[:, N:], ok[:, N:])
