"""Fill-reducing orderings and symbolic Cholesky analysis of sparse graphs.

Factoring a sparse symmetric matrix ``F = L D L^T`` creates *fill*: entries of
``L`` that are zero in ``F``. How much depends only on the order in which the
unknowns are eliminated, and on the graph of ``F``, not on its values. This
module works on that graph (one vertex per agent, one edge per pair of agents
that share a nonzero block of the Fisher matrix):

* :func:`nested_dissection` orders the vertices so that fill stays small. It
  needs no coordinates: a breadth-first level structure from a pseudo-peripheral
  vertex (George and Liu, 1981), or the level sets of the difference of the
  distances to two far-apart vertices, is cut in the middle, the cut vertices
  (the *separator*) are numbered last, and both halves are ordered
  recursively. On a random geometric graph in the plane a separator holds
  ``O(sqrt(n))`` vertices, so ``L`` has ``O(n log n)`` entries instead of the
  ``O(n^2)`` of an arbitrary order.
* :func:`elimination_tree`, :func:`postorder` and :func:`column_counts` are the
  symbolic analysis: the parent of column ``j`` is the row of the first
  below-diagonal entry of column ``j`` of ``L``, and column ``j`` of ``L`` has
  entries exactly in the rows ``i`` whose row subtree contains ``j``.
* :func:`cholesky_nnz` counts the entries of ``L`` for a given order.

All graphs are given as CSR pairs ``(indptr, indices)`` of a symmetric pattern;
self loops are ignored.

Examples
--------
On a 30 x 30 grid graph the row-by-row order fills ``L`` like a band of
width 30; nested dissection cuts that by more than half:

>>> import numpy as np
>>> import scipy.sparse as sp
>>> T = sp.diags([np.ones(29), np.ones(29)], [-1, 1])
>>> A = sp.csr_array(sp.kron(sp.identity(30), T) + sp.kron(T, sp.identity(30)))
>>> order = nested_dissection(A.indptr, A.indices)
>>> bool(np.array_equal(np.sort(order), np.arange(900)))
True
>>> cholesky_nnz(A.indptr, A.indices, np.arange(900)), cholesky_nnz(A.indptr, A.indices, order)
(27029, 10181)
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Parts smaller than this are cut by a level of the search only.
_DIFF_MIN = 64

# 0 as an argument of a call between kernels, typed as a value: a literal ``0`` makes
# numba compile the callee once more
_ZERO = np.int64(0)

__all__ = [
    "cholesky_nnz",
    "column_counts",
    "elimination_tree",
    "nested_dissection",
    "postorder",
]


# --------------------------------------------------------------------------- #
# nested dissection
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _bfs(root, indptr, indices, level, queue):
    """Breadth-first search from ``root`` over the vertices with ``level < 0``.

    Fills ``level`` for the reached vertices and ``queue`` with them in BFS
    order; returns (number reached, number of levels).
    """
    level[root] = 0
    queue[0] = root
    head = 0
    tail = 1
    while head < tail:
        v = queue[head]
        head += 1
        lv = level[v] + 1
        for p in range(indptr[v], indptr[v + 1]):
            w = indices[p]
            if level[w] < 0:
                level[w] = lv
                queue[tail] = w
                tail += 1
    return tail, level[queue[tail - 1]] + 1


@njit(cache=True)
def _subgraph(indptr, indices, verts):
    """CSR of the subgraph induced by ``verts``, vertex ``verts[i]`` renumbered ``i``.

    Neighbour lists keep their order and lose self loops. Parts are handed
    down the recursion this way so that every search works on a compact,
    cache-friendly graph (the vertices in breadth-first order of the parent).
    """
    k = verts.size
    local = np.full(indptr.size - 1, -1, dtype=np.int64)
    for i in range(k):
        local[verts[i]] = i
    ptr = np.zeros(k + 1, dtype=np.int64)
    for i in range(k):
        v = verts[i]
        c = 0
        for p in range(indptr[v], indptr[v + 1]):
            w = local[indices[p]]
            if w >= 0 and w != i:
                c += 1
        ptr[i + 1] = ptr[i] + c
    idx = np.empty(ptr[k], dtype=np.int64)
    for i in range(k):
        v = verts[i]
        q = ptr[i]
        for p in range(indptr[v], indptr[v + 1]):
            w = local[indices[p]]
            if w >= 0 and w != i:
                idx[q] = w
                q += 1
    return ptr, idx


@njit(cache=True)
def _min_cover(U, V, indptr, indices, level, lv, insep):
    """Smallest vertex set covering the edges between level ``lv`` (``U``) and ``lv + 1`` (``V``).

    Maximum bipartite matching by augmenting paths (Kuhn, greedy start), then
    Koenig's theorem: with ``Z`` the vertices reachable from unmatched ``U``
    vertices by alternating paths, ``(U - Z) u (V n Z)`` is a minimum cover.
    Sets ``insep[v]`` for the cover and returns its size.
    """
    nu = U.size
    nv = V.size
    loc = np.empty(indptr.size - 1, dtype=np.int64)
    for i in range(nu):
        loc[U[i]] = i
    for i in range(nv):
        loc[V[i]] = i
    uptr = np.zeros(nu + 1, dtype=np.int64)
    for i in range(nu):
        u = U[i]
        c = 0
        for p in range(indptr[u], indptr[u + 1]):
            if level[indices[p]] == lv + 1:
                c += 1
        uptr[i + 1] = uptr[i] + c
    uadj = np.empty(uptr[nu], dtype=np.int64)
    for i in range(nu):
        u = U[i]
        k = uptr[i]
        for p in range(indptr[u], indptr[u + 1]):
            w = indices[p]
            if level[w] == lv + 1:
                uadj[k] = loc[w]
                k += 1
    mu = np.full(nu, -1, dtype=np.int64)
    mv = np.full(nv, -1, dtype=np.int64)
    for i in range(nu):  # greedy start
        for p in range(uptr[i], uptr[i + 1]):
            if mv[uadj[p]] == -1:
                mu[i] = uadj[p]
                mv[uadj[p]] = i
                break
    seen = np.full(nv, -1, dtype=np.int64)
    su = np.empty(nu + 1, dtype=np.int64)
    sit = np.empty(nu + 1, dtype=np.int64)
    sv = np.empty(nu + 1, dtype=np.int64)
    for r in range(nu):
        if mu[r] != -1:
            continue
        top = 0
        su[0] = r
        sit[0] = uptr[r]
        while top >= 0:
            u = su[top]
            if sit[top] == uptr[u + 1]:
                top -= 1
                continue
            v = uadj[sit[top]]
            sit[top] += 1
            if seen[v] == r:
                continue
            seen[v] = r
            sv[top] = v
            if mv[v] == -1:  # augmenting path found: flip it
                for k in range(top, -1, -1):
                    mu[su[k]] = sv[k]
                    mv[sv[k]] = su[k]
                break
            top += 1
            su[top] = mv[v]
            sit[top] = uptr[mv[v]]
    zu = np.zeros(nu, dtype=np.bool_)
    zv = np.zeros(nv, dtype=np.bool_)
    q = np.empty(nu, dtype=np.int64)
    head = 0
    tail = 0
    for i in range(nu):
        if mu[i] == -1:
            zu[i] = True
            q[tail] = i
            tail += 1
    while head < tail:
        u = q[head]
        head += 1
        for p in range(uptr[u], uptr[u + 1]):
            v = uadj[p]
            if not zv[v]:
                zv[v] = True
                w = mv[v]
                if w != -1 and not zu[w]:
                    zu[w] = True
                    q[tail] = w
                    tail += 1
    ns = 0
    for i in range(nu):
        insep[U[i]] = not zu[i]
        ns += not zu[i]
    for i in range(nv):
        insep[V[i]] = zv[i]
        ns += zv[i]
    return ns


@njit(cache=True)
def _components(n, nreach, indptr, indices, level, queue):
    """Vertices ``0..n-1`` regrouped component by component (the first, of ``nreach``
    vertices, already in ``queue``; the others found in vertex order), and the
    start of each component in that list."""
    verts = np.empty(n, dtype=np.int64)
    starts = [0]
    verts[:nreach] = queue[:nreach]
    pos = nreach
    for v in range(n):
        if level[v] < 0:
            starts.append(pos)
            nr, _ = _bfs(v, indptr, indices, level, verts[pos:])
            pos += nr
    starts.append(n)
    return verts, starts


@njit(cache=True)
def _peripheral_levels(nlev, size, indptr, indices, level, queue):
    """Level structure from a pseudo-peripheral vertex (George-Liu); returns its depth.

    Starts from the structure rooted at ``queue[0]`` and restarts from a
    vertex of minimum degree in the last level while the eccentricity grows;
    the level structure of the last root is left in ``level`` / ``queue``.
    """
    for _it in range(2):
        cand = -1
        bestdeg = 1 << 60
        q = size - 1
        while q >= 0 and level[queue[q]] == nlev - 1:
            v = queue[q]
            dg = indptr[v + 1] - indptr[v]
            if dg < bestdeg:
                bestdeg = dg
                cand = v
            q -= 1
        kept_level = level.copy()  # copying is cheaper than searching again
        kept_queue = queue.copy()
        level[:] = -1
        _, nl = _bfs(cand, indptr, indices, level, queue)
        if nl > nlev:
            nlev = nl
            continue
        if nl < nlev:  # keep the deeper structure of the previous root
            level[:] = kept_level
            queue[:] = kept_queue
        break
    return nlev


@njit(cache=True)
def _best_level(size, nlev, indptr, indices, level, queue, flag):
    """The level whose separator minimises size times an imbalance penalty.

    Flags (``flag[v]``) the vertices of each level that touch the next one
    (the candidate separator ``S_l``); returns ``(l, cnt, sep)`` with the
    vertices and flagged vertices per level, ``l = -1`` if no level splits.
    """
    cnt = np.zeros(nlev + 1, dtype=np.int64)  # vertices per level
    sep = np.zeros(nlev + 1, dtype=np.int64)  # candidate separator size per level
    for q in range(size):
        v = queue[q]
        lv = level[v]
        cnt[lv] += 1
        f = False
        for p in range(indptr[v], indptr[v + 1]):
            if level[indices[p]] == lv + 1:
                f = True
                break
        flag[v] = f
        if f:
            sep[lv] += 1
    best_l = -1
    best_cost = np.inf
    below = 0
    for lv in range(nlev - 1):
        a = below + cnt[lv] - sep[lv]  # part A: levels < lv and unflagged of lv
        b = size - below - cnt[lv]
        below += cnt[lv]
        if a == 0 or b == 0:
            continue
        small = min(a, b)
        large = max(a, b)
        cost = sep[lv] * (1.0 + (large / small - 1.0) ** 2 * 0.125)
        if cost < best_cost:
            best_cost = cost
            best_l = lv
    return best_l, cnt, sep


@njit(cache=True)
def _split(size, best_l, level, queue, insep):
    """The parts ``A`` (levels ``<= l``), ``B`` and the separator ``S``, each in BFS order."""
    na = 0
    nb = 0
    for q in range(size):
        v = queue[q]
        if insep[v]:
            continue
        if level[v] <= best_l:
            na += 1
        else:
            nb += 1
    A = np.empty(na, dtype=np.int64)
    B = np.empty(nb, dtype=np.int64)
    S = np.empty(size - na - nb, dtype=np.int64)
    ia = 0
    ib = 0
    js = 0
    for q in range(size):
        v = queue[q]
        if insep[v]:
            S[js] = v
            js += 1
        elif level[v] <= best_l:
            A[ia] = v
            ia += 1
        else:
            B[ib] = v
            ib += 1
    return A, B, S


@njit(cache=True)
def _cost(a, b, nsep):
    """Separator size times the imbalance penalty ``1 + (r - 1)^2 / 8`` (``r`` = large / small)."""
    if a == 0 or b == 0:
        return np.inf
    return nsep * (1.0 + (max(a, b) / min(a, b) - 1.0) ** 2 * 0.125)


@njit(cache=True)
def _level_cut(size, nlev, indptr, indices, level, queue):
    """``(A, B, S)`` from the best level of the structure in ``level`` / ``queue``."""
    empty = np.empty(0, dtype=np.int64)
    flag = np.zeros(size, dtype=np.bool_)
    best_l, cnt, sep = _best_level(size, nlev, indptr, indices, level, queue, flag)
    if best_l < 0:
        return empty, empty, empty
    # shrink the separator to a minimum cover of the edges between levels l and
    # l+1 (both halves stay apart: every such edge has an end in the cover, and
    # no other edges join the two sides)
    start = 0
    for lv in range(best_l):
        start += cnt[lv]
    U = np.empty(sep[best_l], dtype=np.int64)
    k = 0
    for q in range(start, start + cnt[best_l]):
        if flag[queue[q]]:
            U[k] = queue[q]
            k += 1
    V = queue[start + cnt[best_l] : start + cnt[best_l] + cnt[best_l + 1]].copy()
    insep = np.zeros(size, dtype=np.bool_)
    _min_cover(U, V, indptr, indices, level, best_l, insep)
    return _split(size, best_l, level, queue, insep)


@njit(cache=True)
def _difference_cut(size, indptr, indices, level, queue):
    """``(A, B, S)`` from a level set of ``f = d_a - d_b``, ``a`` and ``b`` far apart.

    ``level`` holds the distances ``d_a`` from ``a = queue[0]`` (a
    pseudo-peripheral vertex); ``b`` is the last vertex reached. In a
    geometric graph the level sets of ``f`` are close to planes across the
    part, where those of ``d_a`` are spheres around a corner: in 3-D the
    plane is the smaller cut (about 15% fewer vertices across a cube). The
    threshold ``t`` minimises the separator estimate (vertices with
    ``f <= t`` next to one with ``f > t``) times the imbalance penalty, and
    the separator is then shrunk to a minimum cover of the edges across.
    """
    empty = np.empty(0, dtype=np.int64)
    db = np.full(size, -1, dtype=np.int64)
    qb = np.empty(size, dtype=np.int64)
    _, nb = _bfs(queue[size - 1], indptr, indices, db, qb)
    off = nb - 1  # f + off lies in [0, off + nlev_a)
    width = off + level[queue[size - 1]] + 1
    f = np.empty(size, dtype=np.int64)
    for v in range(size):
        f[v] = level[v] - db[v] + off
    hist = np.zeros(width + 1, dtype=np.int64)
    diff = np.zeros(width + 1, dtype=np.int64)
    for v in range(size):
        hist[f[v]] += 1
        g = f[v]
        for p in range(indptr[v], indptr[v + 1]):
            g = max(g, f[indices[p]])
        if g > f[v]:  # v is next to the far side for the thresholds f[v] .. g - 1
            diff[f[v]] += 1
            diff[g] -= 1
    best_t = -1
    best = np.inf
    below = 0
    nsep = 0
    for t in range(width):
        below += hist[t]
        nsep += diff[t]
        c = _cost(below - nsep, size - below, nsep)
        if c < best:
            best = c
            best_t = t
    if best_t < 0:
        return empty, empty, empty
    side = np.empty(size, dtype=np.int64)
    for v in range(size):
        side[v] = 0 if f[v] <= best_t else 1
    nu = 0
    nv = 0
    for v in range(size):
        for p in range(indptr[v], indptr[v + 1]):
            if side[indices[p]] != side[v]:
                if side[v] == 0:
                    nu += 1
                else:
                    nv += 1
                break
    U = np.empty(nu, dtype=np.int64)
    V = np.empty(nv, dtype=np.int64)
    nu = 0
    nv = 0
    for q in range(size):
        v = queue[q]
        for p in range(indptr[v], indptr[v + 1]):
            if side[indices[p]] != side[v]:
                if side[v] == 0:
                    U[nu] = v
                    nu += 1
                else:
                    V[nv] = v
                    nv += 1
                break
    insep = np.zeros(size, dtype=np.bool_)
    _min_cover(U, V, indptr, indices, side, _ZERO, insep)
    return _split(size, _ZERO, side, queue, insep)


@njit(cache=True)
def _separator(size, nlev, indptr, indices, level, queue):
    """``(A, B, S)`` of a connected part, all empty when no level splits it.

    ``level`` and ``queue`` hold the ``nlev`` levels of a search from vertex 0.
    Of the two cuts, by a level of the search from a pseudo-peripheral vertex
    and by a level set of a distance difference, the one of smaller cost
    (:func:`_cost`, on the final separator) is taken.
    """
    nlev = _peripheral_levels(nlev, size, indptr, indices, level, queue)
    empty = np.empty(0, dtype=np.int64)
    if nlev < 3:
        return empty, empty, empty  # (nearly) a clique: no useful separator
    A, B, S = _level_cut(size, nlev, indptr, indices, level, queue)
    if S.size == 0 or size < _DIFF_MIN:
        return A, B, S
    A2, B2, S2 = _difference_cut(size, indptr, indices, level, queue)
    if S2.size and _cost(A2.size, B2.size, S2.size) < _cost(A.size, B.size, S.size):
        return A2, B2, S2
    return A, B, S


@njit(cache=True)
def _nested_dissection(n, indptr, indices, leaf_size):
    """Parts are kept on a stack as compact subgraphs with the global ids of their
    vertices and the first position they fill in the order."""
    perm = np.arange(n)
    # the whole graph renumbered in breadth-first order from vertex 0 (the vertices it
    # does not reach after, in their order): every search below then reads memory
    # nearly in sequence, several times faster than in a random numbering, and the
    # order found is the same
    level = np.full(n, -1, dtype=np.int64)
    first = np.empty(n, dtype=np.int64)
    nreach = _bfs(_ZERO, indptr, indices, level, first)[0] if n else 0
    for v in range(n):
        if level[v] < 0:
            first[nreach] = v
            nreach += 1
    ptr0, idx0 = _subgraph(indptr, indices, first)
    ptrs = [ptr0]
    idxs = [idx0]
    globs = [first]
    los = [0]
    while len(ptrs) > 0:
        ptr = ptrs.pop()
        idx = idxs.pop()
        glob = globs.pop()
        lo = los.pop()
        size = glob.size
        if size <= leaf_size:
            perm[lo : lo + size] = glob
            continue
        level = np.full(size, -1, dtype=np.int64)
        queue = np.empty(size, dtype=np.int64)
        nreach, nlev = _bfs(_ZERO, ptr, idx, level, queue)
        if nreach < size:  # not connected: order the components one after another
            verts, starts = _components(size, nreach, ptr, idx, level, queue)
            for c in range(len(starts) - 1):
                part = verts[starts[c] : starts[c + 1]]
                sub_ptr, sub_idx = _subgraph(ptr, idx, part)
                ptrs.append(sub_ptr)
                idxs.append(sub_idx)
                globs.append(glob[part])
                los.append(lo + starts[c])
            continue
        A, B, S = _separator(size, nlev, ptr, idx, level, queue)
        if A.size + B.size + S.size == 0:
            perm[lo : lo + size] = glob  # not split: the order the part came in
            continue
        perm[lo + A.size + B.size : lo + size] = glob[S]
        for part, at in ((A, lo), (B, lo + A.size)):
            sub_ptr, sub_idx = _subgraph(ptr, idx, part)
            ptrs.append(sub_ptr)
            idxs.append(sub_idx)
            globs.append(glob[part])
            los.append(at)
    return perm


def nested_dissection(indptr: np.ndarray, indices: np.ndarray, *, leaf_size: int = 4) -> np.ndarray:
    """Nested-dissection elimination order of a symmetric graph.

    Parameters
    ----------
    indptr, indices : ndarray of int
        CSR pattern of a symmetric ``n x n`` matrix (self loops are ignored).
    leaf_size : int, optional
        Parts with at most this many vertices are not split further; they keep
        the breadth-first order in which they were found.

    Returns
    -------
    order : ndarray of int, shape (n,)
        ``order[k]`` is the vertex eliminated ``k``-th (a permutation of
        ``range(n)``).

    Notes
    -----
    Each connected part is split by a level set of a breadth-first search from
    a pseudo-peripheral vertex. The level ``l`` is chosen to minimise
    ``|S_l| (1 + (r - 1)^2 / 8)``, with ``S_l`` the vertices of level ``l``
    that have a neighbour in level ``l + 1`` and ``r >= 1`` the size ratio of
    the two sides. The separator is then shrunk to a minimum vertex cover of
    the edges between levels ``l`` and ``l + 1`` (maximum bipartite matching
    and Koenig's theorem): on random geometric graphs that is about 17% fewer
    vertices than ``S_l`` and a third fewer flops in the factorization.
    A second cut is tried on parts of at least 64 vertices: a level set
    ``d_a - d_b <= t`` of the difference of the distances to the
    pseudo-peripheral vertex ``a`` and to the vertex ``b`` found last from it,
    with ``t`` chosen by the same cost, and shrunk the same way; the cheaper
    of the two is taken. Where levels of ``d_a`` are spheres around a corner,
    those of ``d_a - d_b`` are nearly planes across the part: on random
    geometric graphs in 3-D that is a third fewer flops, in 2-D a fifth.
    Separators are numbered after both sides; disconnected parts are ordered
    one after another. Each part is copied into a compact graph numbered in
    breadth-first order before it is cut, so that the searches read memory
    nearly in sequence (a random numbering of a million vertices is several
    times slower).
    """
    indptr = np.ascontiguousarray(indptr, dtype=np.int64)
    indices = np.ascontiguousarray(indices, dtype=np.int64)
    n = indptr.size - 1
    return _nested_dissection(n, indptr, indices, max(int(leaf_size), 1))


# --------------------------------------------------------------------------- #
# symbolic analysis
# --------------------------------------------------------------------------- #
def _prepare(indptr, indices, order):
    """(n, indptr, indices, order, inverse order) as contiguous int64 arrays."""
    order = np.ascontiguousarray(order, dtype=np.int64)
    inv = np.empty_like(order)
    inv[order] = np.arange(order.size)
    return (
        order.size,
        np.ascontiguousarray(indptr, dtype=np.int64),
        np.ascontiguousarray(indices, dtype=np.int64),
        order,
        inv,
    )


@njit(cache=True)
def _etree(n, indptr, indices, order, inv):
    parent = np.full(n, -1, dtype=np.int64)
    ancestor = np.full(n, -1, dtype=np.int64)
    for j in range(n):
        v = order[j]
        for p in range(indptr[v], indptr[v + 1]):
            i = inv[indices[p]]
            # walk from i (< j) to the root of its current subtree, compressing
            while i != -1 and i < j:
                nxt = ancestor[i]
                ancestor[i] = j
                if nxt == -1:
                    parent[i] = j
                i = nxt
    return parent


def elimination_tree(indptr: np.ndarray, indices: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Elimination tree of the Cholesky factor of a symmetric pattern.

    Parameters
    ----------
    indptr, indices : ndarray of int
        CSR pattern of a symmetric ``n x n`` matrix.
    order : ndarray of int, shape (n,)
        Elimination order (``order[k]`` is the vertex eliminated ``k``-th).

    Returns
    -------
    parent : ndarray of int, shape (n,)
        ``parent[j]`` (in the permuted numbering) is the smallest ``i > j``
        with ``L[i, j] != 0``, ``-1`` for roots (Liu's algorithm with path
        compression).
    """
    return _etree(*_prepare(indptr, indices, order))


@njit(cache=True)
def _postorder(parent):
    n = parent.size
    head = np.full(n, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    # children lists in increasing order (insert in reverse)
    for j in range(n - 1, -1, -1):
        p = parent[j]
        if p != -1:
            nxt[j] = head[p]
            head[p] = j
    post = np.empty(n, dtype=np.int64)
    stack = np.empty(n, dtype=np.int64)
    k = 0
    for r in range(n):
        if parent[r] != -1:
            continue
        top = 0
        stack[0] = r
        while top >= 0:
            v = stack[top]
            c = head[v]
            if c == -1:
                post[k] = v
                k += 1
                top -= 1
            else:
                head[v] = nxt[c]
                top += 1
                stack[top] = c
    return post


def postorder(parent: np.ndarray) -> np.ndarray:
    """Postorder of a forest given by parent pointers.

    Returns ``post`` with ``post[k]`` the ``k``-th vertex visited; children
    come before their parent and every subtree is contiguous. Renumbering the
    columns by a postorder of the elimination tree does not change the fill.
    """
    return _postorder(np.ascontiguousarray(parent, dtype=np.int64))


@njit(cache=True)
def _column_counts(n, indptr, indices, order, inv, parent):
    count = np.zeros(n, dtype=np.int64)
    mark = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        mark[i] = i
        v = order[i]
        for p in range(indptr[v], indptr[v + 1]):
            j = inv[indices[p]]
            while j < i and mark[j] != i:
                mark[j] = i
                count[j] += 1
                j = parent[j]
    return count


def column_counts(
    indptr: np.ndarray, indices: np.ndarray, order: np.ndarray, parent: np.ndarray
) -> np.ndarray:
    """Number of below-diagonal entries of each column of ``L`` (permuted numbering).

    Row ``i`` of ``L`` has entries in the columns of the union of the tree
    paths from each ``j < i`` with ``A[i, j] != 0`` up to ``i`` (the row
    subtree); walking those paths with a marker costs ``O(nnz(L))``.
    """
    return _column_counts(
        *_prepare(indptr, indices, order), np.ascontiguousarray(parent, dtype=np.int64)
    )


def cholesky_nnz(indptr: np.ndarray, indices: np.ndarray, order: np.ndarray) -> int:
    """Entries of the Cholesky factor ``L`` (diagonal included) for an elimination order."""
    parent = elimination_tree(indptr, indices, order)
    return int(column_counts(indptr, indices, order, parent).sum() + len(order))
