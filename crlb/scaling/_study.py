r"""Scaling-law studies through :func:`crlb.sweep.run_sweep`: the sweep tasks and their driver.

:func:`law_study` runs :func:`~crlb.scaling.anchor_trials` or
:func:`~crlb.scaling.agent_trials` at several parameter points through the
sweep engine, with the tasks :func:`anchor_law_task` and
:func:`agent_law_task`: parallel, resumable, and identical for any number of
workers. The paper checks, the figures and ``crlb scaling`` use it.

Examples
--------
The same study as an :func:`~crlb.scaling.anchor_trials` call, through the
sweep engine (``workers=1``: in-process, for a small study; the default uses
every core):

>>> (u,) = law_study("anchors", [{"n_agents": 10, "n_anchors": 3, "radius": 0.5, "size": 1.0,
...                               "torus": True}], [0, 50], n_deployments=20, seed=1, workers=1)
>>> u.exact.shape, u.params["deployments_per_unit"]
((20, 2), 20)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import integer, positive
from crlb.errors import InvalidParameterError
from crlb.sweep import task as sweep_task

from ._deployments import _radius
from ._fields import Field
from ._laws import LawNotApplicableError
from ._trials import AgentTrials, AnchorTrials, _levels, agent_trials, anchor_trials

__all__ = [
    "LAW_TASK_VERSION",
    "UNIT_SECONDS",
    "agent_law_task",
    "anchor_law_task",
    "bounded_agent_task",
    "bounded_anchor_task",
    "law_study",
]

# ------------------------------------------------------ studies through crlb.sweep

#: Recorded in sweep stores (:mod:`crlb.sweep`): change it when the law tasks' results change.
LAW_TASK_VERSION = "1"

#: Target compute time of one sweep unit [s] (a batch of deployments, vectorized).
UNIT_SECONDS = 0.25

_TASK_PARAMETERS = ("field", "n_agents", "n_anchors", "radius", "size", "levels", "deployments")
_DIMS = {
    "exact": ("deployment", "level"),
    "law": ("deployment", "level"),
    "corollary": ("deployment", "level"),
    "eigenvalues": ("deployment", "eigenvalue"),
    "localizable": ("deployment",),
    "base": ("deployment", "row", "column"),
    "gain": ("deployment", "row", "column"),
    "agents": ("deployment", "agent", "coordinate"),
    "bounded": ("deployment", "level"),
    "jensen": ("deployment", "jensen_term"),
    "increment": ("deployment", "row", "column"),
    "anchors": ("deployment", "anchor", "coordinate"),
}


def _task_trials(params: Mapping[str, Any], rng, driver, **kw):
    """Run ``driver`` (anchor_trials or agent_trials) on one unit's batch of deployments.

    ``field`` is "square" or "torus" (of side ``size``, the original studies) or a polygon
    "polygon:x0 y0,x1 y1,..." in units of ``size`` (:meth:`Field.spec`)."""
    f = Field.from_spec(params["field"], params["size"])
    levels = [int(v) for v in str(params["levels"]).split(",")]
    return driver(
        params["n_agents"],
        params["n_anchors"],
        float(params["radius"]),  # "inf": every pair is linked
        f,
        levels,
        n_deployments=params["deployments"],
        rng=rng,
        **kw,
    )


@sweep_task("crlb.montecarlo:anchor_law_task")
def anchor_law_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, NDArray]:
    """One unit of an anchor-law study: a batch of deployments, exact traces and Theorem 2.

    A task of :func:`crlb.sweep.run_sweep` (see :func:`law_study`, which builds
    its grid): :func:`anchor_trials` on ``params["deployments"]`` deployments
    drawn from ``rng``, every level on the same deployments.

    Parameters
    ----------
    params : mapping
        ``field`` ("square", "torus" or a polygon, :meth:`Field.spec`), ``n_agents``, ``n_anchors``,
        ``radius`` [m] (a number, or the string "inf"), ``size`` [m],
        ``levels`` (the ``M~`` as a comma-separated string, e.g. "30,100"),
        ``deployments`` (the batch size b).
    rng : numpy.random.Generator
        Spawned into one generator per deployment.

    Returns
    -------
    dict
        ``exact`` (b, K) [m^2] (NaN where skipped), ``law`` (b, K) [m^2]
        (Theorem 2 at the field's mean link probability, :func:`rho_field`), ``eigenvalues``
        (b, 2N) of the existing ``F_G``, ``localizable`` (b,), unit g.
    """
    t = _task_trials(params, rng, anchor_trials)
    return {
        "exact": t.exact,
        "law": t.law(t.rho()),
        "eigenvalues": t.eigenvalues,
        "localizable": t.localizable,
    }


@sweep_task("crlb.montecarlo:agent_law_task")
def agent_law_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, NDArray]:
    """One unit of an agent-law study: a batch of deployments, exact traces and Theorem 3.

    As :func:`anchor_law_task` with :func:`agent_trials` (``levels`` are the
    ``N~``). Returns ``exact``, ``law`` (Theorem 3 at ``rho_torus`` or
    ``rho_square``; NaN where :class:`~crlb.scaling.LawNotApplicableError`
    says it does not apply), ``corollary``, ``eigenvalues``, ``localizable``,
    and ``base`` (b, 2N, 2N), ``gain`` (b, 2N, 2N) at the largest level and
    ``agents`` (b, N, 2) [m] (the fields of :class:`AgentTrials`).
    """
    return _agent_outputs(_task_trials(params, rng, agent_trials))


@sweep_task("crlb.scaling:bounded_anchor_task")
def bounded_anchor_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, NDArray]:
    """One unit of a bounded-field anchor-law study: :func:`anchor_law_task` and the new law.

    The outputs of :func:`anchor_law_task` (the same deployments and exact
    traces for the same unit seed), plus ``bounded`` (b, K) [m^2], the law
    :func:`bounded_anchor_law` on each deployment, and ``jensen`` (b, 2), the
    terms of :func:`anchor_law_allowance` (unit g).
    """
    t = _task_trials(params, rng, anchor_trials, bounded=True)
    return {
        "exact": t.exact,
        "law": t.law(t.rho()),
        "bounded": t.bounded,
        "jensen": t.jensen,
        "eigenvalues": t.eigenvalues,
        "localizable": t.localizable,
    }


@sweep_task("crlb.scaling:bounded_agent_task")
def bounded_agent_task(params: Mapping[str, Any], rng: np.random.Generator) -> dict[str, NDArray]:
    """One unit of a finite-radius agent-law study: :func:`agent_law_task` and the new law.

    The outputs of :func:`agent_law_task`, plus ``bounded`` (b, K) [m^2]
    (:func:`bounded_agent_law`) and ``increment`` (b, 2N, 2N), the expected
    Schur increment per new agent (:func:`agent_increment`), unit g, and
    ``anchors`` (b, M, 2) [m].
    """
    t = _task_trials(params, rng, agent_trials, bounded=True)
    out = _agent_outputs(t)
    out.update(bounded=t.bounded, increment=t.increment, anchors=t.anchors)
    return out


def _agent_outputs(t: AgentTrials) -> dict[str, NDArray]:
    rho = t.rho()
    try:
        law = t.law(rho)
    except LawNotApplicableError:  # a property of the point, not of a deployment
        law = np.full(t.exact.shape, np.nan)
    return {
        "exact": t.exact,
        "law": law,
        "corollary": t.corollary(rho),
        "eigenvalues": t.eigenvalues,
        "localizable": t.localizable,
        "base": t.base,
        "gain": t.gain,
        "agents": t.agents,
    }


for _task in (anchor_law_task, agent_law_task, bounded_anchor_task, bounded_agent_task):
    _task.sweep_parameters = _TASK_PARAMETERS  # type: ignore[attr-defined]

_KINDS = {
    ("anchors", False): anchor_law_task,
    ("agents", False): agent_law_task,
    ("anchors", True): bounded_anchor_task,
    ("agents", True): bounded_agent_task,
}


def _seconds_per_deployment(
    kind: str, N: int, M: int, levels: NDArray[np.intp], bounded: bool = False
) -> float:
    """A fixed cost model of one deployment [s] (measured once; it sets the batch size only,
    so it must not depend on the machine: results depend on the batch size)."""
    dense = 1e-5 + 2e-9 * levels.size * (2 * N) ** 3  # its generator; a Cholesky trace a level
    if kind == "anchors":  # links of every agent to the agents and the known nodes
        return 1.5e-8 * N * (N + M + int(levels.sum())) + dense
    top = int(levels[-1])  # the new agents' links, and a (2N, 2N) product per new agent
    quadrature = 1.5e-5 * (N + M) * N * N if bounded else 0.0  # agent_increment's points
    return 6.4e-9 * N * N * top + 1.5e-7 * top * (N + M) + dense + quadrature


def _batch(
    kind: str, cases, levels, n_deployments: int, per_unit: int | None, bounded: bool = False
) -> int:
    if per_unit is not None:
        return integer("deployments_per_unit", per_unit, minimum=0) or 1
    cost = max(
        _seconds_per_deployment(kind, c["n_agents"], c["n_anchors"], levels, bounded) for c in cases
    )
    target = max(1, int(UNIT_SECONDS / cost))
    units = math.ceil(n_deployments / target)
    return math.ceil(n_deployments / units)  # equal units, fewer than `units` deployments wasted


def _case(i: int, case: Mapping[str, Any]) -> dict[str, Any]:
    known = {"n_agents", "n_anchors", "radius", "size", "torus", "field"}
    required = {"n_agents", "radius"}
    ok = isinstance(case, Mapping) and not set(case) - known and not required - set(case)
    if ok:
        ok = ("field" in case) != ("size" in case) and not ("field" in case and "torus" in case)
    if not ok:
        raise InvalidParameterError(
            f"cases[{i}] must be a dict with n_agents, radius, and size (with optionally torus, "
            f"default False) or field (a crlb.scaling.Field), and optionally n_anchors (default "
            f"0), got {case!r}"
        )
    N = integer(f"cases[{i}]['n_agents']", case["n_agents"], minimum=0)
    if N < 1:
        raise InvalidParameterError(f"cases[{i}]['n_agents'] must be >= 1, got {N}")
    out = {
        "n_agents": N,
        "n_anchors": integer(f"cases[{i}]['n_anchors']", case.get("n_anchors", 0), minimum=0),
        "radius": _radius(case["radius"]),
    }
    if "field" in case:
        f = case["field"]
        if not isinstance(f, Field):
            raise InvalidParameterError(
                f"cases[{i}]['field'] must be a crlb.scaling.Field, got {f!r}", param="field"
            )
        spec, size = f.spec()
        out.update(size=size, torus=f.is_torus)
        if spec not in ("square", "torus"):
            out["field"] = spec
    else:
        out["size"] = positive(f"cases[{i}]['size']", case["size"], unit="m")
        out["torus"] = bool(case.get("torus", False))
    return out


def law_study(
    kind: str,
    cases: Sequence[Mapping[str, Any]],
    levels: ArrayLike,
    *,
    n_deployments: int = 100,
    seed: int | None = 0,
    deployments_per_unit: int | None = None,
    bounded: bool = False,
    **sweep_kw: Any,
) -> list[AnchorTrials] | list[AgentTrials]:
    r"""Exact Monte Carlo of Theorem 2 or 3 at several parameter points, through crlb.sweep.

    Each case is a grid point of :func:`crlb.sweep.run_sweep` with the task
    :func:`anchor_law_task` or :func:`agent_law_task`; a unit is a batch of
    ``deployments_per_unit`` deployments evaluated at every level. The sweep
    uses common random numbers, so every case and every level sees the same
    deployments (the same agents, anchors and new nodes, up to their counts),
    and the results are identical for any ``workers``, ``scheduler`` or
    ``chunk_size``; with ``store=DIR`` a study resumes where it stopped.

    Parameters
    ----------
    kind : {"anchors", "agents"}
        Theorem 2 (new anchors, :class:`AnchorTrials`) or Theorem 3 (new
        agents, :class:`AgentTrials`).
    cases : sequence of dict
        ``n_agents``, ``n_anchors`` (default 0), ``radius`` [m] (``inf``:
        full connectivity), and either ``size`` [m] with ``torus`` (default
        False: the square) or ``field``, a :class:`Field` (a rectangle, any
        simple polygon; a square or torus field is the same grid point, and
        uses the same store, as ``size``/``torus``).
    levels : sequence of int
        Strictly increasing ``M~`` or ``N~``.
    n_deployments : int
        Deployments B per case.
    seed : int or None
        Root seed of the sweep.
    deployments_per_unit : int, optional
        Batch size of a unit. Default: from a fixed cost model, about
        :data:`UNIT_SECONDS` of work, adjusted so that the units are of equal
        size and cover B with fewer than one deployment per unit to spare.
    bounded : bool
        Also evaluate the laws that hold in bounded fields on every deployment
        (tasks :func:`bounded_anchor_task`, :func:`bounded_agent_task`):
        :func:`bounded_anchor_law` with its Jensen terms, or
        :func:`bounded_agent_law` with the increment. Other task names, so
        other stores than the plain study.
    **sweep_kw
        ``workers`` (default: every core; pass 1 for small studies, which
        do not repay starting processes), ``scheduler``, ``store``,
        ``chunk_size``, ``quiet``, ``overwrite`` of :func:`crlb.sweep.run_sweep`.

    Returns
    -------
    list of AnchorTrials or AgentTrials
        One per case, in order, each with the first B deployments; ``params``
        also records ``seed`` and ``deployments_per_unit``.

    Raises
    ------
    InvalidParameterError
        Bad kind, case, levels or sweep option.
    crlb.sweep.SweepError
        A unit failed (the message names the case, the replicate and the seed).

    Notes
    -----
    Deployment ``d`` is deployment ``d mod b`` of replicate ``d // b`` (b the
    batch size), whose generator is ``unit_seed(point, d // b, seed=seed,
    common_random_numbers=True)`` spawned into b children. The results
    therefore depend on the seed, the parameters, B and b: changing B may
    change b and with it every deployment (pass ``deployments_per_unit`` to
    keep them when extending a study). Cases whose output shapes differ (other
    ``N``) or whose radius is infinite run as separate sweeps (in
    subdirectories ``group<i>`` of a store).

    Examples
    --------
    >>> s = law_study("anchors", [{"n_agents": 8, "n_anchors": 3, "radius": 0.5, "size": 1.0,
    ...                            "torus": True}], [0, 40], n_deployments=12, workers=1)
    >>> t = s[0]
    >>> t.exact.shape, bool(t.summary().exact_mean[1] < t.summary().exact_mean[0])
    ((12, 2), True)
    """
    from pathlib import Path

    from crlb.sweep import run_sweep

    if kind not in ("anchors", "agents"):
        raise InvalidParameterError(f"kind must be 'anchors' or 'agents', got {kind!r}")
    bounded = bool(bounded)
    task = _KINDS[kind, bounded]
    what = "n_new_anchors" if kind == "anchors" else "n_new_agents"
    lv = _levels(what, levels)
    if isinstance(cases, Mapping) or not isinstance(cases, Sequence) or not cases:
        raise InvalidParameterError(f"cases must be a non-empty list of dicts, got {cases!r}")
    cs = [_case(i, c) for i, c in enumerate(cases)]
    B = integer("n_deployments", n_deployments, minimum=0)
    if B < 2:
        raise InvalidParameterError(f"n_deployments must be >= 2 (for a standard error), got {B}")
    b = _batch(kind, cs, lv, B, deployments_per_unit, bounded)
    groups: dict[tuple[int, bool], list[int]] = {}
    for i, c in enumerate(cs):
        groups.setdefault((c["n_agents"], math.isinf(c["radius"])), []).append(i)
    store = sweep_kw.pop("store", None)
    out: list[Any] = [None] * len(cs)
    for g, idx in enumerate(groups.values()):
        grid = [
            {
                "field": cs[i].get("field", "torus" if cs[i]["torus"] else "square"),
                "n_agents": cs[i]["n_agents"],
                "n_anchors": cs[i]["n_anchors"],
                "radius": "inf" if math.isinf(cs[i]["radius"]) else cs[i]["radius"],
                "size": cs[i]["size"],
                "levels": ",".join(str(int(v)) for v in lv),
                "deployments": b,
            }
            for i in idx
        ]
        where = None if store is None else Path(store) / (f"group{g}" if len(groups) > 1 else "")
        outputs = _OUTPUTS[kind, bounded]
        ds = run_sweep(
            task,
            grid,
            replicates=math.ceil(B / b),
            seed=seed,
            store=where,
            version=LAW_TASK_VERSION,
            dims={k: v for k, v in _DIMS.items() if k in outputs},
            common_random_numbers=True,
            **sweep_kw,
        )
        for j, i in enumerate(idx):
            out[i] = _trials(kind, bounded, ds, j, lv, cs[i], B, b, ds.attrs["sweep_seed"])
    return out


_ANCHOR_OUTPUTS = ("exact", "law", "eigenvalues", "localizable")
_AGENT_OUTPUTS = (*_ANCHOR_OUTPUTS, "corollary", "base", "gain", "agents")
_OUTPUTS = {
    ("anchors", False): _ANCHOR_OUTPUTS,
    ("agents", False): _AGENT_OUTPUTS,
    ("anchors", True): (*_ANCHOR_OUTPUTS, "bounded", "jensen"),
    ("agents", True): (*_AGENT_OUTPUTS, "bounded", "increment", "anchors"),
}


def _trials(kind, bounded: bool, ds, j: int, levels, case, B: int, b: int, seed: str):
    """The Trials object of grid point ``j`` of a law sweep: its first B deployments."""

    def get(name: str) -> NDArray | None:
        if not bounded and name in ("bounded", "jensen", "increment", "anchors"):
            return None
        a = ds[name].values[j]  # (replicate, deployment, ...)
        return np.ascontiguousarray(a.reshape(-1, *a.shape[2:])[:B])

    params = dict(case, n_deployments=B, fixed_base=False, seed=seed, deployments_per_unit=b)
    if kind == "anchors":
        return AnchorTrials(
            levels, get("exact"), get("eigenvalues"), get("localizable"), params,
            get("bounded"), get("jensen"),
        )  # fmt: skip
    return AgentTrials(
        levels,
        get("exact"),
        get("base"),
        get("gain"),
        get("eigenvalues"),
        get("localizable"),
        get("agents"),
        params,
        get("increment"),
        get("bounded"),
        get("anchors"),
    )
