"""Symbolic analysis of the supernodal LDL^T: ordering, supernodes and their row structure.

Everything here depends on the pattern of ``F`` only: the agents' blocks are
ordered by nested dissection, the elimination tree is postordered, columns
with the same structure are grouped into (relaxed) supernodes, and the block
structure is expanded to the dofs (:func:`analyze`).

Small problems run the same kernels interpreted (:func:`_kernels`): on a
fresh install, compiling the ordering and the symbolic kernels would cost
more than half of the first call's compilation.
"""

from __future__ import annotations

import importlib
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import scipy.sparse as sp
from numba import njit

from crlb._lib.jit import numba_kernels, plain_python

from ._ordering import _prepare

#: Problems of at most this many blocks (or rows, for the input checks) run
#: the ordering, symbolic and bookkeeping kernels interpreted (a few ms at 100
#: blocks, 0.2 s at 1000, where compiling them costs ~10 s on a fresh install);
#: larger ones compiled. The factorization and the selected inversion are
#: always compiled.
INTERPRET_MAX = 500

_KERNEL_MODULES = ("_ordering", "_symbolic", "_multifrontal", "_selinv")


def kernels(size: int) -> SimpleNamespace:
    """The kernels of crlb.linalg by name, for a problem of ``size`` blocks: interpreted
    (:func:`crlb._lib.jit.plain_python`) up to :data:`INTERPRET_MAX`, compiled beyond.
    Both run the same code and give the same result."""
    modules = tuple(importlib.import_module(f"crlb.linalg.{m}") for m in _KERNEL_MODULES)
    return plain_python(*modules) if size <= INTERPRET_MAX else numba_kernels(*modules)


# --------------------------------------------------------------------------- #
# symbolic analysis
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _supernodes(parent, count, relax_cols, relax_frac):
    """Partition postordered columns into (relaxed) supernodes.

    Columns ``j-1, j`` share a supernode when ``parent[j-1] == j`` and
    ``count[j-1] == count[j] + 1`` (identical structure below ``j``). Then a
    supernode is merged into its parent supernode when the parent follows it
    directly and the explicit zeros stay below ``relax_frac`` of the merged
    entries, or the merged supernode has at most ``relax_cols`` columns.
    """
    n = parent.size
    start = np.empty(n + 1, dtype=np.int64)
    ns = 0
    for j in range(n):
        if j == 0 or not (parent[j - 1] == j and count[j - 1] == count[j] + 1):
            start[ns] = j
            ns += 1
    start[ns] = n
    out = np.empty(ns + 1, dtype=np.int64)
    nout = 0
    a = start[0]
    b = start[1] - 1
    z = 0.0
    for t in range(1, ns):
        c0 = start[t]
        c = start[t + 1] - 1
        merge = False
        if parent[b] == c0:
            nc = c - a + 1
            dz = (b - a + 1) * ((c - b) + count[c] - count[b])
            newz = z + dz
            total = nc * (count[c] + 1.0) + nc * (nc - 1.0) / 2.0
            if nc <= relax_cols or newz <= relax_frac * total:
                merge = True
                z = newz
                b = c
        if not merge:
            out[nout] = a
            nout += 1
            a = c0
            b = c
            z = 0.0
    out[nout] = a
    nout += 1
    out[nout] = n
    return out[: nout + 1]


@njit(cache=True)
def _supernode_structure(sn_start, parent, count, indptr, indices, order, inv):
    """Row structure (below the supernode) of each supernode, in block units."""
    nsn = sn_start.size - 1
    n = parent.size
    sn_of = np.empty(n, dtype=np.int64)
    for s in range(nsn):
        for j in range(sn_start[s], sn_start[s + 1]):
            sn_of[j] = s
    sn_parent = np.full(nsn, -1, dtype=np.int64)
    for s in range(nsn):
        p = parent[sn_start[s + 1] - 1]
        if p >= 0:
            sn_parent[s] = sn_of[p]
    nchild = np.zeros(nsn, dtype=np.int64)
    for s in range(nsn):
        if sn_parent[s] >= 0:
            nchild[sn_parent[s]] += 1
    ch_ptr = np.zeros(nsn + 1, dtype=np.int64)
    for s in range(nsn):
        ch_ptr[s + 1] = ch_ptr[s] + nchild[s]
    ch_idx = np.empty(ch_ptr[nsn], dtype=np.int64)
    fill = ch_ptr[:-1].copy()
    for s in range(nsn):
        p = sn_parent[s]
        if p >= 0:
            ch_idx[fill[p]] = s
            fill[p] += 1
    rptr = np.zeros(nsn + 1, dtype=np.int64)
    for s in range(nsn):
        rptr[s + 1] = rptr[s] + count[sn_start[s + 1] - 1]
    rows = np.empty(rptr[nsn], dtype=np.int64)
    mark = np.full(n, -1, dtype=np.int64)
    for s in range(nsn):
        last = sn_start[s + 1] - 1
        k = rptr[s]
        for j in range(sn_start[s], last + 1):
            v = order[j]
            for p in range(indptr[v], indptr[v + 1]):
                i = inv[indices[p]]
                if i > last and mark[i] != s:
                    mark[i] = s
                    rows[k] = i
                    k += 1
        for q in range(ch_ptr[s], ch_ptr[s + 1]):
            c = ch_idx[q]
            for t in range(rptr[c], rptr[c + 1]):
                i = rows[t]
                if i > last and mark[i] != s:
                    mark[i] = s
                    rows[k] = i
                    k += 1
        if k != rptr[s + 1]:
            return sn_parent, nchild, ch_ptr, ch_idx, rptr, rows, False
        rows[rptr[s] : k].sort()
    return sn_parent, nchild, ch_ptr, ch_idx, rptr, rows, True


@njit(cache=True)
def _expand_to_dofs(sn_start, rptr, rows, bstart):
    """Dof-level first column, column count and row lists of each supernode."""
    nsn = sn_start.size - 1
    sn_fc = np.empty(nsn, dtype=np.int64)
    sn_ns = np.empty(nsn, dtype=np.int64)
    drptr = np.zeros(nsn + 1, dtype=np.int64)
    for s in range(nsn):
        sn_fc[s] = bstart[sn_start[s]]
        sn_ns[s] = bstart[sn_start[s + 1]] - sn_fc[s]
        c = 0
        for t in range(rptr[s], rptr[s + 1]):
            c += bstart[rows[t] + 1] - bstart[rows[t]]
        drptr[s + 1] = drptr[s] + c
    drows = np.empty(drptr[nsn], dtype=np.int64)
    for s in range(nsn):
        k = drptr[s]
        for t in range(rptr[s], rptr[s + 1]):
            for g in range(bstart[rows[t]], bstart[rows[t] + 1]):
                drows[k] = g
                k += 1
    return sn_fc, sn_ns, drptr, drows


@njit(cache=True)
def _block_graph(indptr, indices, bid, nblk):
    """CSR pattern (no diagonal, no duplicates) of the graph of the blocks of F."""
    n = indptr.size - 1
    # dofs of each block, grouped
    cnt = np.zeros(nblk + 1, dtype=np.int64)
    for r in range(n):
        cnt[bid[r] + 1] += 1
    for b in range(nblk):
        cnt[b + 1] += cnt[b]
    dofs = np.empty(n, dtype=np.int64)
    fill = cnt[:-1].copy()
    for r in range(n):
        dofs[fill[bid[r]]] = r
        fill[bid[r]] += 1
    mark = np.full(nblk, -1, dtype=np.int64)
    gptr = np.zeros(nblk + 1, dtype=np.int64)
    for sweep in range(2):
        if sweep == 1:
            for b in range(nblk):
                gptr[b + 1] += gptr[b]
            gind = np.empty(gptr[nblk], dtype=np.int64)
            mark[:] = -1
        else:
            gind = np.empty(0, dtype=np.int64)
        for b in range(nblk):
            k = gptr[b]
            for t in range(cnt[b], cnt[b + 1]):
                r = dofs[t]
                for p in range(indptr[r], indptr[r + 1]):
                    c = bid[indices[p]]
                    if c != b and mark[c] != b:
                        mark[c] = b
                        if sweep == 0:
                            gptr[b + 1] += 1
                        else:
                            gind[k] = c
                            k += 1
    return gptr, gind


@njit(cache=True)
def _permuted_lower_csc(indptr, indices, data, newpos):
    """Lower triangle (rows >= column) of ``P F P^T`` in CSC, zeros dropped."""
    n = indptr.size - 1
    cnt = np.zeros(n + 1, dtype=np.int64)
    for r in range(n):
        i = newpos[r]
        for p in range(indptr[r], indptr[r + 1]):
            j = newpos[indices[p]]
            if i >= j and data[p] != 0.0:
                cnt[j + 1] += 1
    for j in range(n):
        cnt[j + 1] += cnt[j]
    rowidx = np.empty(cnt[n], dtype=np.int64)
    vals = np.empty(cnt[n])
    fill = cnt[:-1].copy()
    for r in range(n):
        i = newpos[r]
        for p in range(indptr[r], indptr[r + 1]):
            j = newpos[indices[p]]
            if i >= j and data[p] != 0.0:
                rowidx[fill[j]] = i
                vals[fill[j]] = data[p]
                fill[j] += 1
    return cnt, rowidx, vals


@contextmanager
def stopwatch(times: dict, cpu: dict, name: str):
    """Record the wall-clock (``times``) and CPU seconds (``cpu``) of a phase.

    On a shared machine the CPU time is the one to compare: it does not count
    the time the process waited for a core.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        yield
    finally:
        times[name] = times.get(name, 0.0) + time.perf_counter() - t0
        cpu[name] = cpu.get(name, 0.0) + time.process_time() - c0


@dataclass
class Symbolic:
    """Ordering and supernodal structure (dof level, permuted numbering)."""

    n: int
    dof_order: np.ndarray  # dof_order[new] = original dof
    dof_newpos: np.ndarray  # inverse permutation
    block_of_new: np.ndarray  # original block id of each new block position
    bstart: np.ndarray  # dof start of each new block position
    sn_fc: np.ndarray
    sn_ns: np.ndarray
    sn_rptr: np.ndarray
    sn_rows: np.ndarray
    sn_parent: np.ndarray
    nchild: np.ndarray
    ch_ptr: np.ndarray
    ch_idx: np.ndarray
    sn_bstart: np.ndarray  # first new block of each supernode (size nsn + 1)
    uoff: np.ndarray
    loff: np.ndarray
    kernels: SimpleNamespace  # the kernels for this size (interpreted or compiled)
    times: dict = field(default_factory=dict)  # wall-clock seconds per phase
    cpu: dict = field(default_factory=dict)  # CPU seconds per phase

    def phase(self, name: str):
        """Context that times a phase into ``times`` and ``cpu``."""
        return stopwatch(self.times, self.cpu, name)

    @property
    def nnz_l(self) -> int:
        """Entries of ``L`` held by the supernodes (diagonal blocks as triangles)."""
        ns = self.sn_ns
        nr = np.diff(self.sn_rptr)
        return int(np.sum(ns * (ns + 1) // 2 + ns * nr))


def _block_members(blocks: np.ndarray, n: int):
    """Dof -> block id; dofs outside ``blocks`` become singleton blocks.

    A ``-1`` in ``blocks`` is padding (a block narrower than the widest).
    """
    nb = blocks.shape[0]
    valid = blocks >= 0
    used = blocks[valid]  # row-major: each block's dofs in its order
    bid = np.full(n, -1, dtype=np.int64)
    bid[used] = np.repeat(np.arange(nb), valid.sum(axis=1))
    extra = np.flatnonzero(bid < 0)
    bid[extra] = nb + np.arange(extra.size)
    nblk = nb + extra.size
    size = np.ones(nblk, dtype=np.int64)
    size[:nb] = valid.sum(axis=1)
    members = np.empty(n, dtype=np.int64)  # dofs of block b in members[mptr[b]:mptr[b+1]]
    mptr = np.zeros(nblk + 1, dtype=np.int64)
    mptr[1:] = np.cumsum(size)
    members[: used.size] = used
    members[used.size :] = extra
    return bid, nblk, size, members, mptr


def analyze(F: sp.csr_array, blocks: np.ndarray, method: str, relax=(8, 0.05)) -> Symbolic:
    times: dict = {}
    cpu: dict = {}
    with stopwatch(times, cpu, "ordering"):
        bid, nblk, size, members, mptr, order, gptr, gind = _order(F, blocks, method)
    with stopwatch(times, cpu, "symbolic"):
        return _structure(F.shape[0], bid, nblk, size, members, mptr, order, gptr, gind, method,
                          relax, times, cpu)  # fmt: skip


def _order(F: sp.csr_array, blocks: np.ndarray, method: str):
    """Blocks, their graph and its nested-dissection order (natural for ``"dense"``)."""
    n = F.shape[0]
    bid, nblk, size, members, mptr = _block_members(blocks, n)
    k = kernels(nblk)
    gptr, gind = k._block_graph(F.indptr.astype(np.int64), F.indices.astype(np.int64), bid, nblk)
    if method == "dense":
        order = np.arange(nblk)
    else:
        order = k._nested_dissection(nblk, gptr, gind, 4)  # nested_dissection's leaf size
    return bid, nblk, size, members, mptr, order, gptr, gind


def _structure(n, bid, nblk, size, members, mptr, order, gptr, gind, method, relax, times, cpu):
    """Elimination tree, supernodes and their rows, expanded to the dofs.

    The block graph is renumbered in elimination order first (twice: by the
    ordering, then by the postorder of its tree), so that the tree, the column
    counts and the supernode rows are computed on a graph whose neighbours lie
    close in memory (several times faster than in the user's numbering).
    """
    k = kernels(nblk)
    ident = np.arange(nblk)
    gptr, gind = k._subgraph(gptr, gind, order)
    post = k._postorder(k._etree(*_prepare(gptr, gind, ident)))
    order = order[post]
    gptr, gind = k._subgraph(gptr, gind, post)
    parent = k._etree(*_prepare(gptr, gind, ident))
    count = k._column_counts(*_prepare(gptr, gind, ident), parent)
    if method == "dense":
        # one supernode holding everything: a dense LDL^T of the whole matrix
        sn_start = np.array([0, nblk], dtype=np.int64)
        parent = np.full(nblk, -1, dtype=np.int64)
        parent[:-1] = np.arange(1, nblk)
        count = np.arange(nblk - 1, -1, -1, dtype=np.int64)
    else:
        sn_start = k._supernodes(parent, count, relax[0], relax[1])
    sn_parent, nchild, ch_ptr, ch_idx, rptr, rows, ok = k._supernode_structure(
        sn_start, parent, count, gptr, gind, ident, ident
    )
    if not ok:  # pragma: no cover - would be a bug in the symbolic analysis
        raise RuntimeError("internal error: supernode structure does not match column counts")
    bsz = size[order]
    bstart = np.zeros(nblk + 1, dtype=np.int64)
    bstart[1:] = np.cumsum(bsz)
    sn_fc, sn_ns, drptr, drows = k._expand_to_dofs(sn_start, rptr, rows, bstart)
    # dofs of new block q are members[mptr[order[q]] + (0 .. bsz[q])]
    dof_order = members[np.repeat(mptr[order] - bstart[:-1], bsz) + np.arange(n)]
    dof_newpos = np.empty(n, dtype=np.int64)
    dof_newpos[dof_order] = np.arange(n)
    uoff = np.zeros(sn_fc.size + 1, dtype=np.int64)
    uoff[1:] = np.cumsum(sn_ns * sn_ns)
    loff = np.zeros(sn_fc.size + 1, dtype=np.int64)
    loff[1:] = np.cumsum(sn_ns * np.diff(drptr))
    return Symbolic(
        n=n,
        dof_order=dof_order,
        dof_newpos=dof_newpos,
        block_of_new=order,
        bstart=bstart,
        sn_fc=sn_fc,
        sn_ns=sn_ns,
        sn_rptr=drptr,
        sn_rows=drows,
        sn_parent=sn_parent,
        nchild=nchild,
        ch_ptr=ch_ptr,
        ch_idx=ch_idx,
        sn_bstart=sn_start,
        uoff=uoff,
        loff=loff,
        kernels=k,
        times=times,
        cpu=cpu,
    )
