r"""The mobile CRLB: T snapshots of a network linked by INS velocity readings (Section V).

The same ``N`` agents are observed at ``T`` time steps, one networkx graph per
step (the conventions of :mod:`crlb.network`; links and anchors may change
from step to step). Between steps ``t - 1`` and ``t`` every agent's inertial
navigation system reads its displacement,

.. math::

    s_t(m) = u_t(m) - u_{t-1}(m) + w_t(m), \qquad
    w_t(m) \sim \mathcal{N}(0, \sigma^2 I_d), \qquad \sigma = \sigma_{INS}\,\Delta t,

where ``sigma_ins`` [m/s] is the velocity noise and ``dt`` [s] the step, or
``sigma_displacement`` = ``sigma`` [m] is given directly. With the parameters
``eta = [u_R1; u_I1; ...; u_RT; u_IT]`` (each step in the static ordering
``[x_1..x_N, y_1..y_N]``) the Fisher matrix is

.. math::

    F = \operatorname{blockdiag}_t\big(F(t)\big) + F_{INS}, \qquad
    F_{INS} = \frac{1}{\sigma^2}\, L_T \otimes I_{dN},

with ``F(t) = sum_c g(p_c) F_G^c(t)`` the static Fisher matrix of step ``t``
(:func:`crlb.fisher_matrix`) and ``L_T`` the Laplacian of the path graph on
the ``T`` steps: ``1/sigma^2`` on the first and last diagonal blocks (one
velocity reading each), ``2/sigma^2`` inside and ``-1/sigma^2`` next to the
diagonal. (The paper's Theorem "Mobile case" writes ``g F_G + F_INS /
sigma_INS^2`` with ``F_INS`` already holding ``1/sigma_INS^2``, and Appendix C
puts ``2/sigma^2`` on every diagonal block; ``paper_checks/check_mobile.py``
documents both errata.)

Two bounds per agent and step, both computed by the block-tridiagonal
recursions of :mod:`crlb.linalg` in ``O(T (dN)^3)`` time and
``O(T (dN)^2)`` memory:

- the full (smoothing) CRLB, the diagonal blocks of ``F^{-1}``: all
  measurements of all steps;
- the causal (filtering) CRLB of the paper's Section VI: for the state at
  step ``t``, only the measurements up to ``t``.

A state that is not identifiable (at ``t = 1`` before an agent has seen any
anchor, say) has an infinite bound; that is normal here and is reported as
``inf``, never as a number.

Pseudorange links add a random-walk receiver clock per agent and step
(``clock_drift_sigma``, :mod:`crlb.mobile_clock`), and a node ``prior_sigma``
adds prior information to its step (:mod:`crlb.mobile_blocks`); see
:func:`mobile_bounds`.

Examples
--------
One agent ranges to two anchors at right angles (sigma = 1 m, variance 1 m^2
per coordinate) at step 1 only; the INS displacement noise is 0.5 m. With no
later fix, filtering and smoothing agree: the variance grows by 0.25 m^2 per
step. When the fix comes at step 2 instead (sigma_ins = 1 m/s, dt = 0.1 s, so
0.1 m per step), step 1 has no causal bound, but the smoother carries the fix
back: 1 + 0.01 m^2 per coordinate.

>>> import networkx as nx
>>> from crlb import Gaussian
>>> def step(seen):
...     G = nx.Graph()
...     G.add_node("car", pos=(0.0, 0.0))
...     G.add_node("a", pos=(10.0, 0.0), anchor=True)
...     G.add_node("b", pos=(0.0, 10.0), anchor=True)
...     if seen:
...         G.add_edges_from([("car", "a"), ("car", "b")])
...     return G
>>> b = mobile_bounds([step(True), step(False), step(False)], Gaussian(1.0),
...                   sigma_displacement=0.5)
>>> b.causal_cov[:, 0, 0, 0]
array([1.  , 1.25, 1.5 ])
>>> b.full_cov[:, 0, 0, 0]
array([1.  , 1.25, 1.5 ])
>>> b = mobile_bounds([step(False), step(True)], Gaussian(1.0), sigma_ins=1.0, dt=0.1)
>>> b.causal_rmse[:, 0]  # no anchor seen yet at t = 1
array([       inf, 1.41421356])
>>> b.full_rmse[:, 0]  # the smoother carries step 2's fix back through the INS
array([1.42126704, 1.41421356])
"""

from __future__ import annotations

import math
import sys
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.jsonio import json_label, json_ready
from crlb._lib.validate import integer, is_real, real
from crlb.linalg import (
    DEFAULT_RTOL,
    as_coupling,
    as_information_blocks,
    check_psd_blocks,
    check_rtol,
    filtered_information,
    marginal_covariances,
    smoothed_information,
)

from .bounds import PositionBounds, agent_labels, rmse_summary
from .errors import InvalidParameterError
from .mobile_blocks import MobileBlocks, mobile_step_blocks

__all__ = [
    "MobileBounds",
    "block_tridiagonal_bounds",
    "displacement_sigma",
    "ins_information",
    "mobile_bounds",
    "mobile_fisher",
]


#: The displacement noise per INS reading and coordinate [m] that crlb accepts (or inf):
#: its information 1/sigma^2 is then a normal float, [1e-306, 1e308] 1/m^2.
SIGMA_RANGE = (1e-154, 1e153)


def _positive(name: str, value, unit: str, *, allow_inf: bool) -> float:
    """:func:`crlb._lib.validate.real` with ``minimum=0``, in this module's words."""
    try:
        return real(name, value, unit=unit, minimum=0.0, allow_inf=allow_inf)
    except InvalidParameterError:
        what = "> 0 (inf: no INS)" if allow_inf else "finite and > 0"
        what = what if is_real(value) else "a number"
        raise InvalidParameterError(
            f"{name} must be {what} [{unit}], got {value!r}", param=name
        ) from None


def _in_range(sigma: float, what: str) -> float:
    """``sigma`` [m] if it is inf or in :data:`SIGMA_RANGE` (``1/sigma^2`` a normal float)."""
    low, high = SIGMA_RANGE
    if not (sigma == np.inf or low <= sigma <= high):
        raise InvalidParameterError(
            f"{what} must be in [{low:g}, {high:g}] m (its information 1/sigma^2 must be a "
            "normal float), or inf for no INS; express lengths in another unit",
            param=what.split(" ")[0],
        )
    return sigma


def displacement_sigma(
    *,
    sigma_ins: float | None = None,
    dt: float | None = None,
    sigma_displacement: float | None = None,
) -> float:
    """Standard deviation of one INS displacement reading per coordinate [m].

    Parameters
    ----------
    sigma_ins : float, optional
        Velocity noise [m/s] (the paper's sigma_INS, 1 m/s in Section VI).
        Needs ``dt``.
    dt : float, optional
        Time step [s] (100 ms in Section VI).
    sigma_displacement : float, optional
        The displacement noise itself [m]. Give either this or
        ``sigma_ins`` and ``dt``. ``inf`` means no INS (the steps decouple).

    Returns
    -------
    float
        ``sigma_ins * dt`` or ``sigma_displacement`` [m].

    Raises
    ------
    InvalidParameterError
        Neither or both forms, ``sigma_ins`` without ``dt`` (or ``dt`` alone),
        a value that is not positive, or a displacement noise outside
        ``[1e-154, 1e153]`` m (``SIGMA_RANGE``; its information
        ``1/sigma^2`` would not be a normal float).

    Examples
    --------
    >>> displacement_sigma(sigma_ins=1.0, dt=0.1)
    0.1
    >>> displacement_sigma(sigma_displacement=1e-300)
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: sigma_displacement = 1e-300 m must be in [1e-154, ...
    """
    if sigma_displacement is not None:
        if sigma_ins is not None or dt is not None:
            raise InvalidParameterError(
                "give either sigma_displacement [m] or sigma_ins [m/s] with dt [s], not both "
                f"(got sigma_displacement={sigma_displacement!r}, sigma_ins={sigma_ins!r}, "
                f"dt={dt!r})"
            )
        sigma = _positive("sigma_displacement", sigma_displacement, "m", allow_inf=True)
        return _in_range(sigma, f"sigma_displacement = {sigma!r} m")
    if sigma_ins is None or dt is None:
        raise InvalidParameterError(
            "the INS noise needs sigma_ins [m/s] together with dt [s], or sigma_displacement [m] "
            f"(got sigma_ins={sigma_ins!r}, dt={dt!r})"
        )
    v = _positive("sigma_ins", sigma_ins, "m/s", allow_inf=True)
    step = _positive("dt", dt, "s", allow_inf=False)
    what = f"sigma_ins * dt = {v!r} m/s * {step!r} s"
    if math.isfinite(v) and not math.isfinite(v * step):  # an overflow, not "no INS"
        raise InvalidParameterError(
            f"{what} overflows: it must be in [1e-154, 1e153] m", param="sigma_ins"
        )
    return _in_range(v * step, what)


def ins_information(n_agents: int, n_steps: int, sigma: float, *, dim: int = 2) -> sp.csr_array:
    r"""F_INS: Fisher matrix of the INS displacement readings, shape (T d N, T d N).

    Parameters
    ----------
    n_agents : int
        Number of agents ``N``.
    n_steps : int
        Number of time steps ``T`` (``T - 1`` readings per agent).
    sigma : float
        Displacement noise per reading and coordinate [m] (see
        :func:`displacement_sigma`), in ``[1e-154, 1e153]``; ``inf`` gives
        the zero matrix.
    dim : int
        Coordinates per agent ``d``.

    Returns
    -------
    scipy.sparse.csr_array
        ``(1/sigma^2) L_T kron I_{dN}`` [1/m^2] in the ordering
        ``[u_R1; u_I1; ...; u_RT; u_IT]``.

    Notes
    -----
    ``F_INS = J^T J / sigma^2`` with ``J`` the ``((T-1) dN x T dN)`` difference
    matrix (the Jacobian of the readings ``s_t = u_t - u_{t-1} + w_t``): the
    first and last steps are in one reading each (``1/sigma^2`` on the
    diagonal), the others in two (``2/sigma^2``); consecutive steps share one
    (``-1/sigma^2``). ``T = 1`` gives the zero matrix.

    Examples
    --------
    >>> ins_information(1, 3, 0.5, dim=1).toarray()
    array([[ 4., -4.,  0.],
           [-4.,  8., -4.],
           [ 0., -4.,  4.]])
    """
    N = integer("n_agents", n_agents, minimum=1)
    T = integer("n_steps", n_steps, minimum=1)
    if integer("dim", dim) not in (1, 2, 3):
        raise InvalidParameterError(f"dim must be 1, 2 or 3, got {dim!r}", param="dim")
    s = _in_range(_positive("sigma", sigma, "m", allow_inf=True), f"sigma = {sigma!r} m")
    q = 1.0 / (s * s)
    ends = np.zeros(T)
    ends[[0, -1]] = 1.0
    main = q * (2.0 - ends) if T > 1 else np.zeros(1)
    path = sp.diags_array([main, -q * np.ones(T - 1), -q * np.ones(T - 1)], offsets=[0, -1, 1])
    return sp.csr_array(sp.kron(path, sp.eye_array(dim * N), format="csr"))


def _clock_drift(value: float | None, blocks: MobileBlocks) -> float | None:
    """The validated ``clock_drift_sigma`` [m per step], required when ``blocks`` have clocks.

    Parameters
    ----------
    value : float or None
        Standard deviation of each receiver clock's change per step [m]
        (``inf``: a new clock at every step).
    blocks : MobileBlocks
        The steps' blocks (their ``clock_agents``).

    Returns
    -------
    float or None
        ``value`` as a float (None if not given and not needed).

    Raises
    ------
    InvalidParameterError
        Missing while some agent has a pseudorange link, not a positive
        number, or outside ``[1e-154, 1e153]`` m.
    """
    if value is None:
        if blocks.n_clocks:
            who = ", ".join(repr(blocks.agents[k]) for k in blocks.clock_agents[:5])
            raise InvalidParameterError(
                f"the graphs have pseudorange links (agents {who}"
                f"{', ...' if blocks.n_clocks > 5 else ''}), so each of these agents has a "
                "random-walk clock bias: give clock_drift_sigma, the standard deviation of its "
                "change per step [m]",
                param="clock_drift_sigma",
            )
        return None
    drift = _positive("clock_drift_sigma", value, "m per step", allow_inf=True)
    return _in_range(drift, f"clock_drift_sigma = {drift!r} m per step")


def mobile_fisher(
    graphs: Iterable[nx.Graph],
    noise,
    *,
    sigma_ins: float | None = None,
    dt: float | None = None,
    sigma_displacement: float | None = None,
    clock_drift_sigma: float | None = None,
    modalities: Mapping | None = None,
) -> sp.csr_array:
    r"""The whole Fisher matrix ``F = blockdiag_t(F(t)) + F_INS`` of the mobile problem (sparse).

    Parameters
    ----------
    graphs : sequence of networkx.Graph
        One network per time step, all with the same agents in the same
        node order and the same dimension (anchors and links may differ).
        A ``prior_sigma`` on an agent adds its information to that step.
    noise : noise model or dict
        As in :func:`crlb.fisher_matrix` (one model, or ``{link_class: model}``).
    sigma_ins, dt, sigma_displacement
        INS noise, see :func:`displacement_sigma` ([m/s], [s] or [m]).
    clock_drift_sigma : float, optional
        Random-walk clock noise [m per step]; required when a graph has
        pseudorange links (see :func:`mobile_bounds`).
    modalities : dict, optional
        Extra measurement models, as in :func:`crlb.fisher_matrix`.

    Returns
    -------
    scipy.sparse.csr_array, shape (T n, T n)
        In the ordering ``[u_R1; u_I1; ...; u_RT; u_IT]`` [1/m^2] (``n = d N``);
        with clocks, each step's block is followed by its ``C`` clocks
        (``n = d N + C``, the order of :func:`crlb.mobile_blocks.mobile_step_blocks`).

    Raises
    ------
    InvalidNetworkError
        A graph breaks the conventions, or the steps differ in agents, order
        or dimension (the message names the step and the agents).
    InvalidParameterError
        Invalid INS or clock parameters.

    Notes
    -----
    Appendix C of the paper: the measurement part is block diagonal (noise
    independent across time), the INS part block tridiagonal.
    """
    sigma = displacement_sigma(sigma_ins=sigma_ins, dt=dt, sigma_displacement=sigma_displacement)
    b = mobile_step_blocks(graphs, noise, modalities=modalities)
    FG = sp.block_diag([sp.csr_array(B) for B in b.blocks], format="csr")
    if not b.n_clocks:
        if clock_drift_sigma is not None:
            _clock_drift(clock_drift_sigma, b)  # validated even when unused
        T = b.blocks.shape[0]
        return sp.csr_array(FG + ins_information(len(b.agents), T, sigma, dim=b.dim))
    q = _coupling_diagonal(b, sigma, _clock_drift(clock_drift_sigma, b))
    path = ins_information(1, b.blocks.shape[0], 1.0, dim=1)  # the path Laplacian L_T
    return sp.csr_array(FG + sp.kron(path, sp.diags_array(q), format="csr"))


def _coupling_diagonal(b: MobileBlocks, sigma: float, drift: float | None):
    """Information of one step's link per row: ``1/sigma^2`` (positions), ``1/drift^2`` (clocks)."""
    n_pos = b.dim * len(b.agents)
    q_clock = 0.0 if drift is None or drift == np.inf else 1.0 / drift**2
    q_pos = 0.0 if sigma == np.inf else 1.0 / sigma**2
    return np.concatenate([np.full(n_pos, q_pos), np.full(b.n_clocks, q_clock)])


@dataclass(frozen=True, eq=False)
class MobileBounds:
    """Full (smoothing) and causal (filtering) CRLB of every agent at every step.

    Compares and hashes by identity; the array fields are read-only.

    Attributes
    ----------
    agents : tuple
        Agent labels (matrix order).
    full_rmse, causal_rmse : ndarray, shape (T, N), or None
        ``sqrt(trace)`` of the position covariance bound [m]; ``inf`` where
        the position is not identifiable. ``None`` when not computed.
    full_cov, causal_cov : ndarray, shape (T, N, d, d), or None
        Position covariance bounds [m^2] (``inf`` blocks where not identifiable).
    full_localizable, causal_localizable : ndarray of bool, shape (T, N), or None
    full_clock_rmse, causal_clock_rmse : ndarray, shape (T, N), or None
        Bound on each agent's clock bias [m] (pseudorange links, see
        :func:`mobile_bounds`): NaN for an agent without pseudorange links
        (all NaN when there are none), ``inf`` where the clock is not
        identifiable (not yet observed, for the causal bound). ``None``
        when that bound was not computed. Keyword-only.
    """

    agents: tuple
    full_rmse: NDArray[np.float64] | None
    causal_rmse: NDArray[np.float64] | None
    full_cov: NDArray[np.float64] | None
    causal_cov: NDArray[np.float64] | None
    full_localizable: NDArray[np.bool_] | None
    causal_localizable: NDArray[np.bool_] | None
    full_clock_rmse: NDArray[np.float64] | None = field(default=None, kw_only=True)
    causal_clock_rmse: NDArray[np.float64] | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        for which in ("full", "causal"):  # no clocks: NaN, as PositionBounds.clock_rmse
            rmse = getattr(self, f"{which}_rmse")
            if getattr(self, f"{which}_clock_rmse") is None and rmse is not None:
                object.__setattr__(self, f"{which}_clock_rmse", np.full(np.shape(rmse), np.nan))
        freeze_arrays(self)

    @property
    def n_steps(self) -> int:
        """Number of time steps ``T``."""
        cov = self.full_cov if self.full_cov is not None else self.causal_cov
        return 0 if cov is None else int(cov.shape[0])

    def at(self, step: int, which: str = "full") -> PositionBounds:
        """The bounds of one time step, as the static :class:`~crlb.PositionBounds`.

        Parameters
        ----------
        step : int
            Index of the step, ``0 .. T-1`` (the paper's ``t = step + 1``).
        which : {"full", "causal"}
            The smoothing or the filtering bound.

        Returns
        -------
        PositionBounds
            With its summaries (``mean_rmse``, ``n_localizable``, ...: the
            one rule of :mod:`crlb.bounds`).

        Raises
        ------
        InvalidParameterError
            ``step`` out of range, ``which`` unknown, or that bound not computed.

        Examples
        --------
        >>> import numpy as np
        >>> b = block_tridiagonal_bounds(np.ones((3, 1, 1)), 1.0, dim=1)
        >>> round(b.at(2, "causal").mean_rmse, 6)
        0.790569
        """
        if which not in ("full", "causal"):
            raise InvalidParameterError(
                f"which must be 'full' or 'causal', got {which!r}", param="which"
            )
        cov = self.full_cov if which == "full" else self.causal_cov
        if cov is None:
            raise InvalidParameterError(f"the {which} bound was not computed", param="which")
        t = integer("step", step, minimum=0)
        if t >= self.n_steps:
            raise InvalidParameterError(
                f"step must be in 0..{self.n_steps - 1}, got {step!r}", param="step"
            )
        rmse = self.full_rmse if which == "full" else self.causal_rmse
        ok = self.full_localizable if which == "full" else self.causal_localizable
        clock = self.full_clock_rmse if which == "full" else self.causal_clock_rmse
        return PositionBounds(
            agents=self.agents, covariance=cov[t], rmse=rmse[t], localizable=ok[t],
            clock_rmse=clock[t],
        )  # fmt: skip

    def to_dict(self) -> dict:
        """JSON-ready summary: per-step RMSE bounds (``None`` for inf), localizability and
        the summaries of :func:`crlb.bounds.rmse_summary` per step (lists over the steps);
        ``clock_rmse`` too when an agent has a clock (``None`` for inf and NaN)."""

        def part(rmse, loc, clock):
            if rmse is None:
                return None
            steps = [json_ready(rmse_summary(r, ok)) for r, ok in zip(rmse, loc)]
            out = {"rmse": json_ready(rmse), "localizable": loc.tolist()}
            if not np.isnan(clock).all():  # None for inf and NaN (no clock), as the rmse
                out["clock_rmse"] = json_ready(clock)
            for key in ("mean_rmse", "n_localizable", "mean_rmse_localizable"):
                out[key] = [s[key] for s in steps]
            return out

        return {
            "agents": [json_label(a) for a in self.agents],
            "n_steps": self.n_steps,
            "full": part(self.full_rmse, self.full_localizable, self.full_clock_rmse),
            "causal": part(self.causal_rmse, self.causal_localizable, self.causal_clock_rmse),
        }


def block_tridiagonal_bounds(
    measurement_blocks: ArrayLike,
    coupling: ArrayLike,
    *,
    dim: int = 2,
    agents: Sequence[Hashable] | None = None,
    smoothing: bool = True,
    causal: bool = True,
    rtol: float = DEFAULT_RTOL,
    check_input: bool = True,
) -> MobileBounds:
    r"""Full and causal CRLB from the blocks of a block-tridiagonal Fisher matrix.

    Parameters
    ----------
    measurement_blocks : array_like, shape (T, n, n)
        ``F(t)``: Fisher matrix of the measurements of step ``t`` alone (the
        block-diagonal part of ``F``; the INS is *not* included), in the
        ordering ``[x_1..x_N, y_1..y_N(, z_1..z_N)]``, ``n = d N`` [1/m^2].
    coupling : float, array (T-1,) or array (T-1, n, n)
        Information of the link between consecutive steps [1/m^2]:
        ``1/sigma_displacement^2`` for the INS; ``F``'s off-diagonal block is
        minus this and each link adds it to both diagonal blocks it joins
        (see :mod:`crlb.linalg`).
    dim : int
        Coordinates per agent ``d``.
    agents : sequence, optional
        Agent labels (default ``0..N-1``).
    smoothing, causal : bool
        Which bounds to compute (the other fields are ``None``).
    rtol : float
        Relative tolerance of the identifiability test (as in
        :func:`crlb.position_bounds`).
    check_input : bool
        Check that every block is symmetric and positive semidefinite (a
        batched Cholesky factorization of each block plus ``1e-10 max|F(t)|``,
        about a tenth of the total cost).

    Returns
    -------
    MobileBounds

    Raises
    ------
    InvalidParameterError
        Bad shapes, non-finite, asymmetric or indefinite blocks, negative link
        information.

    Notes
    -----
    Causal: ``Y_1 = F(1)``, ``Y_t = F(t) + q (Y_{t-1} + q I)^{-1} Y_{t-1}`` (the
    information filter; ``q I - q^2 (Y + q I)^{-1}`` in the form without
    cancellation). Full: ``J_t = Y_t + Z_t`` with the backward messages
    ``Z_t``; ``J_t^{-1} = [F^{-1}]_{tt}``. Both are exact for singular ``F``:
    only ``Y + q I`` (positive definite) is ever factored, and the per-step
    inverses use the singular-safe path of :func:`crlb.position_bounds`
    where a Cholesky factor fails.

    Examples
    --------
    A scalar state seen with information 1 at every one of 4 steps, random-walk
    links of information 1:

    >>> import numpy as np
    >>> b = block_tridiagonal_bounds(np.ones((4, 1, 1)), 1.0, dim=1)
    >>> np.round(b.causal_cov[:, 0, 0, 0], 4)
    array([1.    , 0.6667, 0.625 , 0.619 ])
    >>> bool(np.all(b.full_cov <= b.causal_cov))
    True
    """
    G = as_information_blocks(measurement_blocks, "measurement_blocks")
    T, n, _ = G.shape
    Q = as_coupling(coupling, T, n)
    if integer("dim", dim) not in (1, 2, 3) or n % dim:
        raise InvalidParameterError(f"blocks have {n} rows, which is not a multiple of dim={dim}")
    labels = agent_labels(agents, n // dim)
    check_rtol(rtol)
    if check_input:
        check_psd_blocks(G, "measurement_blocks")
    k = _binary_scale(G, Q)
    _check_link_scale(Q, G, k)
    with np.errstate(under="ignore"):  # exact but for entries below 2**-1022 of the largest
        G, Q = np.ldexp(G, -k), np.ldexp(Q, -k)
    out = {"full": (None, None, None), "causal": (None, None, None)}
    if smoothing or causal:
        Y = filtered_information(G, Q)
        if causal:
            out["causal"] = _bounds(Y, dim, rtol, k, labels)
        if smoothing:
            J = smoothed_information(G, Q, filtered=Y, overwrite_filtered=True)
            out["full"] = _bounds(J, dim, rtol, k, labels)
    (fr, fc, fl), (cr, cc, cl) = out["full"], out["causal"]
    return MobileBounds(
        agents=labels,
        full_rmse=fr,
        causal_rmse=cr,
        full_cov=fc,
        causal_cov=cc,
        full_localizable=fl,
        causal_localizable=cl,
    )


def _binary_scale(G: NDArray[np.float64], Q: NDArray[np.float64]) -> int:
    """An even ``k`` with ``max|G| 2**-k`` in [0.25, 1) (``max|Q|`` if ``G = 0``).

    The recursions run on ``G 2**-k`` and ``Q 2**-k``: exact (an even power
    of two also passes square roots exactly), so the bounds are those of the
    unscaled problem bit for bit, and no intermediate over- or underflows
    where the bounds themselves do not.
    """
    top = float(np.max(np.abs(G)))
    if top == 0.0:
        top = float(np.max(np.abs(Q), initial=0.0))
    return 2 * (math.frexp(top)[1] // 2) if 0.0 < top < math.inf else 0


def _check_link_scale(Q: NDArray[np.float64], G: NDArray[np.float64], k: int) -> None:
    """Refuse links whose information relative to ``2**k`` (the measurements') is not normal."""
    top = np.max(np.abs(Q.reshape(Q.shape[0], -1)), axis=1) if Q.size else np.zeros(0)
    exp = np.frexp(top)[1] - k
    bad = (top != 0) & ((exp < sys.float_info.min_exp) | (exp > sys.float_info.max_exp))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InvalidParameterError(
            f"coupling[{i}] (link between steps t = {i + 1} and {i + 2}) = {top[i]:.3g} 1/m^2 "
            f"and the measurement information (up to {np.max(np.abs(G)):.3g} 1/m^2) differ by "
            "more than the float range (a ratio beyond 1e308): the bounds cannot be computed in "
            "these units",
            param="coupling",
        )


def _bounds(info: NDArray[np.float64], dim: int, rtol: float, k: int, labels: tuple):
    """Per-step blocks of ``info^{-1}`` for information scaled by ``2**-k``, back in m^2."""
    cov, ok = marginal_covariances(info, dim, rtol=rtol)
    with np.errstate(over="ignore"):  # checked below: a bound beyond the float range
        cov = np.ldexp(cov, -k)
        rmse = np.sqrt(np.trace(cov, axis1=2, axis2=3))
    bad = ok & ~(np.isfinite(rmse) & np.isfinite(cov).all(axis=(2, 3)))
    if bad.any():
        t, a = (int(i[0]) for i in np.nonzero(bad))
        raise InvalidParameterError(
            f"the bound of agent {labels[a]!r} at step t = {t + 1} exceeds the float range (a "
            "covariance above 1.8e308 m^2): the information is too small in these units",
            param="measurement_blocks",
        )
    return rmse, cov, ok


def mobile_bounds(
    graphs: Iterable[nx.Graph],
    noise,
    *,
    sigma_ins: float | None = None,
    dt: float | None = None,
    sigma_displacement: float | None = None,
    clock_drift_sigma: float | None = None,
    modalities: Mapping | None = None,
    smoothing: bool = True,
    causal: bool = True,
    rtol: float = DEFAULT_RTOL,
    motion=None,
) -> MobileBounds:
    r"""Full (smoothing) and causal (filtering) CRLB of a moving network.

    Parameters
    ----------
    graphs : sequence of networkx.Graph
        One network per time step ``t = 1..T`` (see :func:`mobile_fisher`).
        Pseudorange links (``modality="pseudorange"``) hold the agent's
        clock bias; a ``prior_sigma`` on an agent is prior information on its
        position at that step (the first step's coarse fix, usually).
    noise : noise model or dict
        As in :func:`crlb.fisher_matrix` (per link class).
    sigma_ins, dt, sigma_displacement
        INS noise: velocity noise [m/s] with the step [s], or the displacement
        noise [m] (see :func:`displacement_sigma`).
    clock_drift_sigma : float, optional
        Standard deviation of each receiver clock's change per step [m]
        (the clock's frequency noise times the speed of light and ``dt``;
        ``inf``: an independent clock at every step). Required when any
        graph has a pseudorange link, ignored otherwise.
    modalities : dict, optional
        Extra measurement models.
    smoothing, causal : bool
        Which bounds to compute.
    rtol : float
        Identifiability tolerance (as in :func:`crlb.position_bounds`).
    motion : crlb.motion.MotionModel, optional
        Dynamics with velocity (and acceleration) states instead of the INS
        random walk (then give no INS parameters); see :mod:`crlb.motion`.
        Not with pseudorange links.

    Returns
    -------
    MobileBounds
        A :class:`crlb.motion.MotionBounds` (with velocity bounds) when
        ``motion`` is given. ``full_*``: diagonal blocks of ``F^{-1}`` (all measurements);
        ``causal_*``: for step ``t``, the bound from the measurements up to
        ``t`` (the paper's causal CRLB, Section VI). ``inf`` where an agent's
        position at a step is not identifiable. ``full_clock_rmse`` and
        ``causal_clock_rmse``: the clock-bias bounds [m] (NaN without clock).

    Raises
    ------
    InvalidNetworkError
        See :func:`mobile_fisher`; an anchor with ``pos_sigma`` (see Notes).
    InvalidParameterError
        Invalid INS parameters; pseudorange links without ``clock_drift_sigma``
        or together with ``motion``.

    Notes
    -----
    Theorem "Mobile case" (Section V, Appendix C), with ``F_INS`` as in
    :func:`ins_information`; the recursions are those of
    :func:`block_tridiagonal_bounds`. Cost ``O(T (dN)^3)``; the dense
    ``(T d N)^2`` matrix is never formed.

    Receiver clocks: every agent with a pseudorange link at any step has a
    clock bias ``b_t`` [m] at every step, a random walk ``b_t = b_{t-1} +
    v_t``, ``v_t ~ N(0, clock_drift_sigma^2)``; the state of a step is its
    positions, then these clocks, and the bounds come from
    :func:`crlb.mobile_clock.clock_block_bounds` (cost ``O(T (dN + C)^3)``).
    Localizability is that of the position: a clock not yet observed
    (``clock_rmse = inf``) does not make a position fixed by ranges
    unlocalizable. Without pseudorange links and priors the result is the
    paper's bound bit for bit.

    Uncertain anchors (``pos_sigma``) are refused: a surveyed anchor's error
    is the same at every step, so it is one parameter shared by all steps,
    which breaks the block-tridiagonal structure; eliminating it per step, as
    if its error were new at every step, would understate the bound.

    Examples
    --------
    One car, four satellites (pseudoranges) at every step, clock drift
    0.1 m per step: alone, a step bounds the clock to 0.5 m; the drift model carries
    information between steps, and the smoother uses the later steps too.

    >>> import networkx as nx
    >>> from crlb import Gaussian
    >>> def step():
    ...     G = nx.Graph()
    ...     G.add_node("car", pos=(0.0, 0.0))
    ...     for i, p in enumerate([(2e7, 0, 2e7), (-2e7, 0, 2e7), (0, 2e7, 2e7), (0, -2e7, 2e7)]):
    ...         G.add_node(i, pos=p, anchor=True)
    ...         G.add_edge("car", i, modality="pseudorange")
    ...     return G
    >>> b = mobile_bounds([step() for _ in range(3)], Gaussian(1.0),
    ...                   sigma_displacement=0.5, clock_drift_sigma=0.1)
    >>> b.causal_clock_rmse.round(4)[:, 0], b.full_clock_rmse.round(4)[:, 0]
    (array([0.5   , 0.357 , 0.2978]), array([0.2978, 0.2924, 0.2978]))
    """
    if motion is not None:
        if any(v is not None for v in (sigma_ins, dt, sigma_displacement)):
            raise InvalidParameterError(
                "give either motion or the INS noise (sigma_ins, dt, sigma_displacement), not "
                "both: the motion model holds the dynamics",
                param="motion",
            )
    else:
        sigma = displacement_sigma(
            sigma_ins=sigma_ins, dt=dt, sigma_displacement=sigma_displacement
        )
    blocks = mobile_step_blocks(graphs, noise, modalities=modalities)
    d, agents = blocks.dim, blocks.agents
    if blocks.n_clocks:
        if motion is not None:
            raise InvalidParameterError(
                "pseudorange links (receiver clocks) are not supported together with a motion "
                "model: the clock states are not in crlb.motion's state; use the INS random "
                "walk (sigma_ins, dt or sigma_displacement) with clock_drift_sigma",
                param="motion",
            )
        from .mobile_clock import clock_block_bounds  # crlb.mobile_clock builds on this module

        return clock_block_bounds(
            blocks, sigma, _clock_drift(clock_drift_sigma, blocks),
            smoothing=smoothing, causal=causal, rtol=rtol,
        )  # fmt: skip
    if clock_drift_sigma is not None:
        _clock_drift(clock_drift_sigma, blocks)  # validated even when unused
    G = np.asarray(blocks.blocks)
    if motion is not None:
        from .motion import motion_block_bounds  # crlb.motion builds on this module

        if getattr(motion, "dim", d) != d:
            raise InvalidParameterError(
                f"the motion model has {motion.dim} position coordinates but the network is {d}-D",
                param="motion",
            )

        return motion_block_bounds(
            G,
            motion,
            agents=agents,
            smoothing=smoothing,
            causal=causal,
            rtol=rtol,
            check_input=False,
        )
    return block_tridiagonal_bounds(
        G,
        1.0 / sigma**2,
        dim=d,
        agents=agents,
        smoothing=smoothing,
        causal=causal,
        rtol=rtol,
        check_input=False,  # assembled from rank-one link terms: symmetric PSD by construction
    )
