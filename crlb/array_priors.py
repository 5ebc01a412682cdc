"""Node priors of an array network: ``pos_sigma`` and ``prior_sigma`` as arrays.

The array form of the node attributes of :mod:`crlb.network` (used by
:mod:`crlb.arrays`): one value per node, either a standard deviation [m]
(shape ``(n,)``) or a ``d x d`` covariance [m^2] (shape ``(n, d, d)``), or one
number for every node of the kind that takes it. NaN (a NaN block) means "not
given"; so does 0 (a zero block) at a node of the other kind. ``pos_sigma``
of an anchor: 0 is an exact anchor (the default), a positive value an
uncertain anchor. ``prior_sigma`` of an agent: a positive value is a prior.

The prior information ``Sigma^{-1}`` is computed as for a graph (a Cholesky
factor and its inverse, per node), so both routes give the same matrices.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from crlb._lib.nodelink import SIGMA_RTOL

from .errors import InvalidNetworkError

__all__: list[str] = []

#: The two node attributes and the kind of node each belongs to.
TAKES = {"pos_sigma": "anchors", "prior_sigma": "agents"}


def node_sigmas(name: str, value, anchor: NDArray[np.bool_], dim: int, nodes):
    """A validated ``pos_sigma`` / ``prior_sigma`` array, shape ``(n,)`` or ``(n, d, d)``.

    NaN where not given (zeros at nodes of the other kind become NaN); None
    when no node has one. Errors name the array, the index and the node.
    """
    if value is None:
        return None
    arr = np.asarray(value)
    n = anchor.size
    if arr.dtype == object or arr.dtype.kind not in "iuf":
        raise InvalidNetworkError(
            f"{name} must be an array of numbers (got dtype {arr.dtype})", param=name
        )
    arr = arr.astype(float)
    own = anchor if name == "pos_sigma" else ~anchor  # the nodes that take this attribute
    if arr.ndim == 0:  # one value for every node of its kind
        arr = np.where(own, float(arr), np.nan)
    if arr.shape not in ((n,), (n, dim, dim)):
        raise InvalidNetworkError(
            f"{name} must have shape ({n},) (standard deviations [m]) or ({n}, {dim}, {dim}) "
            f"(covariances [m^2]), or be one number, got shape {arr.shape}",
            param=name,
        )
    flat = arr.reshape(n, -1)
    unset = np.isnan(flat).all(axis=1)
    partial = np.flatnonzero(np.isnan(flat).any(axis=1) & ~unset)
    if partial.size:
        _refuse(name, int(partial[0]), nodes, arr, "a covariance is NaN in part")
    bad = np.flatnonzero(~unset & ~np.isfinite(flat).all(axis=1))
    if bad.size:
        _refuse(name, int(bad[0]), nodes, arr, "must be finite (NaN: not given)")
    other = ~own & ~unset
    wrong = np.flatnonzero(other & (flat != 0).any(axis=1))
    if wrong.size:
        i = int(wrong[0])
        kind = "an anchor" if anchor[i] else "an agent"
        use = "pos_sigma (anchors)" if anchor[i] else "prior_sigma (agents)"
        _refuse(name, i, nodes, arr, f"node is {kind}, which takes {use}; give NaN or 0 here")
    flat[other] = np.nan
    arr = flat.reshape(arr.shape)
    _check_values(name, arr, ~np.isnan(flat).all(axis=1), nodes)
    return arr if not np.isnan(flat).all() else None


def _check_values(name: str, arr, given: NDArray[np.bool_], nodes) -> None:
    """Standard deviations >= 0; covariances symmetric and positive semidefinite."""
    idx = np.flatnonzero(given)
    if arr.ndim == 1:
        neg = idx[arr[idx] < 0]
        if neg.size:
            _refuse(name, int(neg[0]), nodes, arr, "must be >= 0 [m]")
        zero = idx[arr[idx] == 0] if name == "prior_sigma" else idx[:0]
        if zero.size:
            why = "must be > 0 [m] (0 is a position known exactly: use anchor=True)"
            _refuse(name, int(zero[0]), nodes, arr, why)
        return
    C = arr[idx]
    scale = np.abs(C).max(axis=(1, 2), initial=0.0)
    if name == "prior_sigma" and np.any(scale == 0):
        why = "is zero: a position known exactly (use anchor=True)"
        _refuse(name, int(idx[np.argmax(scale == 0)]), nodes, arr, why)
    asym = np.abs(C - np.swapaxes(C, 1, 2)).max(axis=(1, 2)) > SIGMA_RTOL * scale
    if asym.any():
        _refuse(name, int(idx[np.argmax(asym)]), nodes, arr, "is not symmetric")
    low = np.linalg.eigvalsh(0.5 * C + 0.5 * np.swapaxes(C, 1, 2))[:, 0] if C.size else scale
    neg = low < -SIGMA_RTOL * scale * C.shape[-1]
    if neg.any():
        j = int(np.argmax(neg))
        why = f"is not positive semidefinite (eigenvalue {low[j]:.3g} < 0)"
        _refuse(name, int(idx[j]), nodes, arr, why)


def _refuse(name: str, i: int, nodes, arr, why: str):
    node = nodes[i]
    shown = str(np.asarray(arr[i]).tolist())
    raise InvalidNetworkError(
        f"{name}[{i}] = {shown:.80} (node {node!r}): {why}", node=node, param=name
    )


def uncertain_anchors(pos_sigma, n: int) -> NDArray[np.bool_]:
    """The nodes whose validated ``pos_sigma`` is given and nonzero (0: an exact anchor)."""
    if pos_sigma is None:
        return np.zeros(n, dtype=bool)
    flat = pos_sigma.reshape(n, -1)
    return ~np.isnan(flat).all(axis=1) & (flat != 0).any(axis=1)


def prior_information(
    pos_sigma, prior_sigma, anchor: NDArray[np.bool_], pos: NDArray[np.float64], dim: int, nodes
):
    """Uncertain anchors and the prior information ``Sigma^{-1}`` in parameter order.

    Returns ``(uncertain, prior)``: the mask of anchors with a positive
    ``pos_sigma`` (node order) and the ``(P, d, d)`` information over the
    agents then the uncertain anchors (zero blocks where there is none), or
    None when no node has a prior; as :func:`crlb.network.extract_links` with
    ``nuisance=True`` gives for the graph.
    """
    n = anchor.size
    uncertain = np.zeros(n, dtype=bool)
    covs = np.zeros((n, dim, dim))
    has = np.zeros(n, dtype=bool)
    for name, arr in (("pos_sigma", pos_sigma), ("prior_sigma", prior_sigma)):
        if arr is None:
            continue
        given = ~np.isnan(arr.reshape(n, -1)).all(axis=1)
        if name == "pos_sigma":
            given = uncertain = uncertain_anchors(arr, n)
        if arr.ndim == 1:
            with np.errstate(over="ignore", invalid="ignore"):  # beyond 1.8e308: see _inverse
                covs[given] = np.eye(dim) * (arr[given] * arr[given])[:, None, None]
        else:
            covs[given] = arr[given]
        has |= given
    lifted = np.flatnonzero(uncertain & (pos[:, dim:] != 0).any(axis=1))
    if lifted.size:
        i = int(lifted[0])
        raise InvalidNetworkError(
            f"pos_sigma[{i}] (node {nodes[i]!r}): an uncertain anchor must lie in the agents' "
            f"{dim}-D space; a {pos.shape[1]}-D anchor with {dim}-D agents is not supported",
            node=nodes[i],
            param="pos_sigma",
        )
    if not has.any():
        return uncertain, None
    order = np.concatenate([np.flatnonzero(~anchor), np.flatnonzero(uncertain)])
    prior = np.zeros((order.size, dim, dim))
    rows = np.flatnonzero(has[order])
    prior[rows] = _inverse(covs[order[rows]], order[rows], anchor, pos_sigma, prior_sigma, nodes)
    return uncertain, prior


def covariance_information(C: NDArray[np.float64]):
    """``C^{-1}`` of each ``(m, d, d)`` covariance by its Cholesky factor, without raising.

    The one numerical route for prior information, shared by the graph
    (:func:`crlb.network.extract_links`) and array routes, so both give the
    same matrices. Returns ``(info, huge, ok)``: the symmetrized inverses
    (zero where not ``ok``), the covariances beyond the float range, and the
    ones positive definite with a finite inverse.
    """
    huge = ~np.isfinite(C).all(axis=(1, 2))
    ok = np.zeros(C.shape[0], dtype=bool)
    ok[~huge] = np.linalg.eigvalsh(C[~huge])[:, 0] > 0 if C[~huge].size else ok[~huge]
    info = np.zeros_like(C)
    if ok.any():
        try:  # batched: one LAPACK call per node
            Li = np.linalg.inv(np.linalg.cholesky(C[ok]))
        except np.linalg.LinAlgError:  # rare (eigenvalues > 0 but no factor): one at a time
            Li = np.zeros((int(ok.sum()), *C.shape[1:]))
            for r, i in enumerate(np.flatnonzero(ok)):
                try:
                    Li[r] = np.linalg.inv(np.linalg.cholesky(C[i]))
                except np.linalg.LinAlgError:
                    Li[r] = np.nan
        with np.errstate(over="ignore", invalid="ignore"):  # reported as not ok: not finite
            info[ok] = np.swapaxes(Li, 1, 2) @ Li
    ok &= np.isfinite(info).all(axis=(1, 2))
    info[~ok] = 0.0
    return 0.5 * (info + np.swapaxes(info, 1, 2)), huge, ok


def _inverse(C, which, anchor, pos_sigma, prior_sigma, nodes) -> NDArray[np.float64]:
    """``C^{-1}`` per node (:func:`covariance_information`), or an error naming the node."""
    info, huge, ok = covariance_information(C)
    if huge.any():
        i = int(which[np.argmax(huge)])
        name = "pos_sigma" if anchor[i] else "prior_sigma"
        why = "its variance exceeds the float range (1.8e308 m^2): express lengths in a larger unit"
        _refuse(name, i, nodes, pos_sigma if anchor[i] else prior_sigma, why)
    if not ok.all():
        j = int(np.flatnonzero(~ok)[0])
        i = int(which[j])
        name = "pos_sigma" if anchor[i] else "prior_sigma"
        use = "0 for an exact anchor" if anchor[i] else "anchor=True for a known position"
        arr = pos_sigma if anchor[i] else prior_sigma
        _refuse(
            name,
            i,
            nodes,
            arr,
            "is singular (or too small to invert): a direction known exactly is not "
            f"supported; give it a small variance, or use {use}",
        )
    return info


def graph_sigmas(values: list, dim: int):
    """``pos_sigma`` / ``prior_sigma`` node attributes (None: absent) as one array.

    Floats only: shape ``(n,)``; any covariance: ``(n, d, d)`` with each
    standard deviation ``s`` as ``s^2 I``. None when no node has one.
    """
    if all(v is None for v in values):
        return None
    if all(v is None or np.ndim(v) == 0 for v in values):
        return np.array([np.nan if v is None else float(v) for v in values])
    out = np.full((len(values), dim, dim), np.nan)
    for i, v in enumerate(values):
        if v is not None:
            out[i] = (
                np.eye(dim) * (float(v) * float(v)) if np.ndim(v) == 0 else np.asarray(v, float)
            )
    return out


def sigma_value(arr, i: int):
    """Node ``i``'s attribute for a graph (a float or nested lists), or None if not given."""
    if arr is None or np.isnan(arr[i]).all():
        return None
    return float(arr[i]) if arr.ndim == 1 else arr[i].tolist()
