"""Mobile scenario files: write and read them, and the bounds of one (``crlb mobile``).

A scenario is a JSON object ``{"dt", "sigma_ins" | "sigma_displacement", "graphs"}``
with one networkx node-link graph per step, read and checked as
:func:`crlb.read_network` reads a network, and ``"clock_drift_sigma"`` [m per
step] when the graphs have pseudorange links (receiver clocks, see
:func:`crlb.mobile_bounds`); :func:`run_mobile` computes its
:func:`crlb.mobile_bounds` and :func:`mobile_summary` prints them.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path

import networkx as nx
import numpy as np

from crlb._lib.files import MAX_DATA_BYTES, read_json
from crlb._lib.jsonio import numpy_default
from crlb._lib.quote import quote
from crlb._lib.validate import real

from .errors import InvalidNetworkError, InvalidParameterError
from .mobile import displacement_sigma, mobile_bounds
from .network_files import network_from_data

__all__ = ["mobile_summary", "read_mobile", "run_mobile", "write_mobile"]

_INS_KEYS = ("sigma_ins", "dt", "sigma_displacement")
_CLOCK_KEY = "clock_drift_sigma"


def _drift(value) -> float:
    return real(_CLOCK_KEY, value, unit="m per step", minimum=0.0, allow_inf=True)


def write_mobile(
    path: str | Path,
    graphs: Iterable[nx.Graph],
    *,
    sigma_ins: float | None = None,
    dt: float | None = None,
    sigma_displacement: float | None = None,
    clock_drift_sigma: float | None = None,
) -> None:
    """Write a mobile scenario as JSON: ``{"dt", "sigma_ins" | "sigma_displacement", "graphs"}``.

    Parameters
    ----------
    path : str or Path
        Output file.
    graphs : sequence of networkx.Graph
        One network per step; each is stored as networkx node-link data
        (``edges="edges"``).
    sigma_ins, dt, sigma_displacement
        INS noise ([m/s] with [s], or [m]); validated as in :func:`~crlb.mobile.displacement_sigma`.
    clock_drift_sigma : float, optional
        Random-walk receiver clock noise [m per step] (graphs with pseudorange links).

    Examples
    --------
    >>> import networkx as nx, tempfile, os
    >>> G = nx.Graph(); G.add_node(0, pos=(0.0, 0.0))
    >>> p = os.path.join(tempfile.mkdtemp(), "road.json")
    >>> write_mobile(p, [G, G], sigma_ins=1.0, dt=0.1)
    >>> graphs, ins = read_mobile(p)
    >>> len(graphs), ins
    (2, {'sigma_ins': 1.0, 'dt': 0.1})
    """
    displacement_sigma(sigma_ins=sigma_ins, dt=dt, sigma_displacement=sigma_displacement)

    doc: dict = {
        k: v
        for k, v in zip(_INS_KEYS, (sigma_ins, dt, sigma_displacement), strict=True)
        if v is not None
    }
    if clock_drift_sigma is not None:
        doc[_CLOCK_KEY] = _drift(clock_drift_sigma)
    doc["graphs"] = [nx.node_link_data(G, edges="edges") for G in graphs]
    Path(path).write_text(json.dumps(doc, indent=1, default=numpy_default))


def read_mobile(path: str | Path) -> tuple[list[nx.Graph], dict]:
    """Read a mobile scenario file (format of :func:`write_mobile`).

    The file is read and checked as :func:`crlb.read_network` reads a network
    (at most 512 MiB of UTF-8 JSON), each graph by the same rules; its keys
    are ``graphs`` and the INS keys, numbers (not numeric strings) that
    :func:`~crlb.mobile.displacement_sigma` accepts.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    graphs : list of networkx.Graph
    ins : dict
        The INS keys present in the file (``sigma_ins`` [m/s] and ``dt`` [s],
        or ``sigma_displacement`` [m]), and ``clock_drift_sigma`` [m per step]
        if present; pass them to :func:`~crlb.mobile_bounds`.

    Raises
    ------
    InvalidNetworkError
        The file cannot be read or decoded, is not valid JSON (with line and
        column), is not an object with a ``graphs`` list, has an unknown key,
        or holds a malformed graph (named by its key path,
        ``graphs[2].nodes[0].pos``, in the message and in ``exc.param``).
    InvalidParameterError
        INS values that :func:`~crlb.mobile.displacement_sigma` refuses, or a
        ``clock_drift_sigma`` that is not a positive number (``exc.path`` set).
    """
    source = str(path)
    doc = read_json(path, error=InvalidNetworkError, limit=MAX_DATA_BYTES, what="mobile scenario")
    if not isinstance(doc, Mapping) or not isinstance(doc.get("graphs"), list):
        raise InvalidNetworkError(
            f"{source}: a mobile scenario is a JSON object with a 'graphs' list of node-link "
            "graphs",
            path=source,
        )
    unknown = [k for k in doc if k not in ("graphs", *_INS_KEYS, _CLOCK_KEY)]
    if unknown:
        raise InvalidNetworkError(
            f"{source}: unknown key {quote(unknown[0])} (a mobile scenario has the keys "
            f"graphs, {', '.join(_INS_KEYS)}, {_CLOCK_KEY})",
            path=source,
            param=str(unknown[0]),
        )
    graphs = [
        network_from_data(g, source=source, prefix=f"graphs[{i}]")
        for i, g in enumerate(doc["graphs"])
    ]
    ins = {k: doc[k] for k in _INS_KEYS if k in doc}
    try:
        if ins:
            displacement_sigma(**ins)
        if _CLOCK_KEY in doc:
            ins[_CLOCK_KEY] = _drift(doc[_CLOCK_KEY])
    except InvalidParameterError as exc:
        raise InvalidParameterError(f"{source}: {exc}", **{**exc.fields, "path": source}) from None
    return graphs, ins


def run_mobile(
    path: str | Path,
    noise,
    *,
    sigma_ins: float | None = None,
    dt: float | None = None,
    sigma_displacement: float | None = None,
    clock_drift_sigma: float | None = None,
    smoothing: bool = True,
    causal: bool = True,
    modalities: Mapping | None = None,
) -> dict:
    """Bounds of a mobile scenario file, as a JSON-ready dict (for ``crlb mobile FILE --json``).

    Parameters
    ----------
    path : str or Path
        Scenario file, see :func:`write_mobile`.
    noise : noise model or dict
        As in :func:`~crlb.mobile_bounds`.
    sigma_ins, dt, sigma_displacement : float, optional
        Override the file's INS noise (all three keys of the file are then ignored).
    clock_drift_sigma : float, optional
        Override the file's receiver clock noise [m per step].
    smoothing, causal : bool
        Which bounds to compute.
    modalities : dict, optional
        Extra measurement models.

    Returns
    -------
    dict
        ``{"file", "sigma_displacement" [m], "agents", "n_steps", "full", "causal"}``,
        each bound ``{"rmse": [[per agent] per step] [m] (None = inf),
        "localizable", "mean_rmse" (per step; None if some agent is inf)}``
        (and ``clock_rmse`` [m] with clocks).
    """
    graphs, ins = read_mobile(path)
    in_file = ins.pop(_CLOCK_KEY, None)
    drift = in_file if clock_drift_sigma is None else clock_drift_sigma
    if any(v is not None for v in (sigma_ins, dt, sigma_displacement)):
        ins = {"sigma_ins": sigma_ins, "dt": dt, "sigma_displacement": sigma_displacement}
    try:
        sigma = displacement_sigma(**ins)
    except InvalidParameterError as exc:  # the file's values were checked by read_mobile
        raise InvalidParameterError(f"{path}: {exc}", **{**exc.fields, "path": str(path)}) from None
    b = mobile_bounds(
        graphs,
        noise,
        sigma_displacement=sigma,
        clock_drift_sigma=drift,
        smoothing=smoothing,
        causal=causal,
        modalities=modalities,
    )
    return {"file": str(path), "sigma_displacement": sigma, **b.to_dict()}


def mobile_summary(payload: Mapping, limit: int = 40) -> str:
    """Plain-text table of a :func:`run_mobile` result: one line per step (at most ``limit``).

    Each line gives the step, the mean RMSE bound over the agents (full and
    causal, [m]; ``inf`` while some agent is not localizable: the rule of
    :func:`crlb.bounds.rmse_summary`, as in the JSON) and how many agents are
    localizable. Longer runs are subsampled evenly (first and last steps
    always shown).

    Examples
    --------
    >>> print(mobile_summary({"n_steps": 1, "agents": [0],
    ...     "full": {"mean_rmse": [1.5], "localizable": [[True]]}, "causal": None}))
    step    full mean RMSE [m]  localizable
       1                   1.5          1/1
    """
    T, N = int(payload["n_steps"]), len(payload["agents"])
    parts = [(k, payload.get(k)) for k in ("full", "causal") if payload.get(k) is not None]
    head = "step" + "".join(f"  {k + ' mean RMSE [m]':>20}  {'localizable':>11}" for k, _ in parts)
    steps = np.unique(np.linspace(0, T - 1, min(T, limit)).round().astype(int)) if T else []
    lines = [head]
    for t in steps:
        row = f"{t + 1:>4}"
        for _, p in parts:
            m = p["mean_rmse"][t]
            count = f"{sum(p['localizable'][t])}/{N}"
            row += f"  {'inf' if m is None else f'{m:.6g}':>20}  {count:>11}"
        lines.append(row)
    return "\n".join(lines)
