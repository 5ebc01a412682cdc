r"""The recursions of :mod:`crlb.motion`, one time step at a time on preallocated buffers.

The unknowns of a step are in *slot order* (:class:`Layout`): slot ``c`` of
agent ``k`` at ``c N + k``, so that every per-agent matrix ``X`` (``A``, ``W =
Q^{-1}``, ``S``, ...) acts on all agents as ``X kron I_N``. Products with such a
matrix are ``(s x s) @ (s x N n)`` reshapes, ``O(n^2 s)`` for ``n = N s``
unknowns; only three kinds of ``O(n^3)`` work remain per link and step:

* the link ``P = W (M + W)^{-1} M`` (:meth:`Link.through`): a Cholesky factor
  ``L`` of ``M + W`` (positive definite), ``L^{-1}`` (:func:`tri_inverse`) and
  two triangular products ``L^{-T} (L^{-1} M)``. The error of ``P`` scales with
  ``M``, not with ``W``: a direction that ``M`` does not inform passes
  nothing (``W - W (M + W)^{-1} W`` would save one product but leak
  round-off of ``W`` into it);
* the marginals (:class:`Marginals`): a Cholesky factor of the information
  and its inverse, whose columns give the diagonal blocks of the inverse,
  with the pivot and identifiability checks of :mod:`crlb.linalg`;
* nothing else: the congruences ``A^{-T} Y A^{-1}`` and ``A^T P A``, the
  additions of ``W``, ``S`` and the network blocks are ``O(n^2 s)``.

The buffers are Fortran-ordered where LAPACK works on them (a symmetric
C-ordered matrix is copied into the transpose of one, a contiguous copy),
and the triangular products overwrite their input. At ``N s = 128`` a step
(forward link, backward link and both marginals) costs about a millisecond
(see ``benchmarks/bench_motion.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import as_strided
from numpy.typing import NDArray
from scipy.linalg import blas, lapack, solve_triangular

from crlb.linalg import (
    EPS,
    NOISE_C,
    dense_inverse_blocks,
    identifiable,
    information_eigh,
    uncertain_pivots,
)

#: Below ``WEAK_LINK max M_ii`` (``lambda_min(W)``) a link goes through the eigenvalues of ``M``.
WEAK_LINK = 1e-6

#: Orders up to this go to LAPACK's ``dtrtri``; above, :func:`tri_inverse` splits in halves
#: (OpenBLAS's ``dtrtri`` at order 128 runs at a third of its ``dtrmm`` speed: 110 us against
#: 70 us by halves down to 32, one thread).
TRI_BLOCK = 32


@dataclass(frozen=True)
class Layout:
    """The internal order of one step's unknowns: slot ``c = a m + o`` of agent ``k`` at
    ``c N + k`` (axis ``a``, derivative slot ``o``; position ``o = 0``, velocity ``o = 1``).
    An agent's position block is then ``{k + a m N}`` and its velocity block
    ``{N + k + a m N}``, and the network's ``[x_1..x_N, y_1..y_N]`` maps to ``a m N + k``."""

    perm: NDArray[np.intp]  # slot -> model component (-1: padding)
    m: int  # slots per axis
    d: int
    N: int

    @property
    def n(self) -> int:
        return self.d * self.m * self.N


def layout(model, N: int) -> Layout:
    """The :class:`Layout` of ``N`` agents under ``model`` (a :class:`crlb.motion.MotionModel`)."""
    s, d = model.state_dim, model.dim
    m = -(-s // d)
    perm = np.full((d, m), -1, dtype=np.intp)
    perm[:, 0] = model.positions
    if model.velocities is not None:
        perm[:, 1] = model.velocities
    rest = iter(c for c in range(s) if c not in set(perm.ravel()))
    for a in range(d):
        for o in range(m):
            if perm[a, o] < 0:
                perm[a, o] = next(rest, -1)
    return Layout(perm.ravel(), m, d, N)


def permuted(M: NDArray[np.float64], lay: Layout, pad: float) -> NDArray[np.float64]:
    """``M`` (model order) in slot order; padding slots get ``pad`` on the diagonal (decoupled)."""
    k = lay.perm.size
    out = np.zeros((k, k))
    real_ = lay.perm >= 0
    out[np.ix_(real_, real_)] = M[np.ix_(lay.perm[real_], lay.perm[real_])]
    out[~real_, ~real_] = pad
    return out


def add_kron_eye(M: NDArray[np.float64], X: NDArray[np.float64], N: int) -> None:
    """``M += X kron I_N`` in place (the diagonal of each ``N x N`` block; any memory order)."""
    r, c = M.strides
    k = X.shape[0]
    view = as_strided(M, shape=(k, k, N), strides=(N * r, N * c, r + c))
    view += X[:, :, None]


def kron_left(X: NDArray[np.float64], Z: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """``out = (X kron I_N) Z`` for C-ordered ``Z`` and ``out`` (one ``(k x k) @ (k x N n)``)."""
    k = X.shape[0]
    np.matmul(X, Z.reshape(k, -1), out=out.reshape(k, -1))


def kron_right(Z: NDArray[np.float64], XT: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """``out = Z (X kron I_N)`` for C-ordered ``Z`` and ``out``, given ``XT = X^T``."""
    n, k = Z.shape[0], XT.shape[0]
    np.matmul(XT, Z.reshape(n, k, -1), out=out.reshape(n, k, -1))


def tri_inverse(c: NDArray[np.float64]) -> None:
    """``c <- c^{-1}`` in place, for a lower triangular ``c`` in Fortran order (or a block of
    one) that is zero above the diagonal, as ``dpotrf(..., clean=1)`` leaves it.

    By halves, ``[[L11, 0], [L21, L22]]^{-1} = [[L11^{-1}, 0], [-L22^{-1} L21 L11^{-1},
    L22^{-1}]]`` (the blocked algorithm of LAPACK's ``dtrtri``, with the products
    at the largest size), down to :data:`TRI_BLOCK`. The diagonal of ``c`` must be
    nonzero (a Cholesky factor's is positive).
    """
    n = c.shape[0]
    if n <= TRI_BLOCK:
        c[...] = lapack.dtrtri(c, lower=1)[0]
        return
    h = n // 2
    tri_inverse(c[:h, :h])
    tri_inverse(c[h:, h:])
    x = blas.dtrmm(-1.0, c[:h, :h], c[h:, :h], side=1, lower=1)  # -L21 L11^{-1}
    c[h:, :h] = blas.dtrmm(1.0, c[h:, h:], x, lower=1, overwrite_b=1)


class Workspace:
    """The ``n x n`` buffers of one sweep, reused at every step: at ``n = 128`` each is 128 kB,
    and a step's working set must stay in the L2 cache."""

    def __init__(self, n: int):
        self.factor = np.empty((n, n), order="F")  # a Cholesky factor, then its inverse
        self.a = np.empty((n, n))
        self.c = np.empty((n, n))


class Link:
    """One step of the dynamics for all agents, in slot order and scaled units.

    :meth:`through` returns ``H`` with ``H + H^T`` the link's information
    (half of it, transposed: ``H + H^T`` is the exactly symmetric part at the
    cost of one addition); ``H`` lives in the :class:`Workspace`, valid until
    the next call.
    """

    def __init__(self, A, Q, N: int, work: Workspace | None = None):
        s = A.shape[0]
        c = np.linalg.cholesky(Q)
        cinv = solve_triangular(c, np.eye(s), lower=True)
        W = cinv.T @ cinv
        self.W = 0.5 * (W + W.T)
        self.Q = Q
        self.A = np.ascontiguousarray(A)
        self.Ainv = np.linalg.solve(A, np.eye(s))
        self.N = N
        self.QJ = np.kron(Q, np.eye(N))
        self.weak = WEAK_LINK**-1 * float(np.linalg.eigvalsh(self.W)[0])
        self._AT, self._AinvT = np.ascontiguousarray(A.T), np.ascontiguousarray(self.Ainv.T)
        self._halfW = 0.5 * self.W  # exact
        self.work = Workspace(s * N) if work is None else work

    def _congruence(self, BT, Z, tmp, out) -> None:
        """``out = (B kron I)^T Z (B kron I)`` (C order), given ``BT = B^T``."""
        kron_left(BT, Z, tmp)
        kron_right(tmp, BT, out)

    def forward(self, Y: NDArray[np.float64], step: int, out: NDArray[np.float64]) -> None:
        """``out += W (Ỹ + W)^{-1} Ỹ``, ``Ỹ = A^{-T} Y A^{-1}``: the information about
        ``x_{t+1}`` that ``Y`` (about ``x_t``) carries."""
        w = self.work
        self._congruence(self._AinvT, Y, w.c, w.a)
        H = self.through(w.a, step)
        out += np.add(H, H.T, out=w.a)  # the symmetric link first, as crlb.linalg adds it

    def backward(self, M: NDArray[np.float64], step: int, out: NDArray[np.float64]) -> None:
        """``out = A^T W (M + W)^{-1} M A``: the information about ``x_t`` that ``M`` (about
        ``x_{t+1}``) carries. ``M`` (C order) is overwritten."""
        H = self.through(M, step)
        self._congruence(self._AT, H, self.work.a, M)
        np.add(M, M.T, out=out)

    def through(self, M: NDArray[np.float64], step: int) -> NDArray[np.float64]:
        """``H`` with ``H + H^T`` the symmetric part of ``W (M + W)^{-1} M``, for a C-ordered ``M``
        (overwritten, or left to the eigenvalue path)."""
        if self.weak < float(np.max(np.diagonal(M), initial=0.0)):
            return 0.5 * self.through_eigen(M, step)
        f = self.work.factor
        np.copyto(f.T, M)  # f = M^T = M: a contiguous copy into Fortran order
        add_kron_eye(f, self.W, self.N)
        c, info = lapack.dpotrf(f, lower=1, clean=1, overwrite_a=1)
        if info != 0:  # M + W not positive definite: M is not PSD, the eigen path says so
            return 0.5 * self.through_eigen(M, step)
        tri_inverse(c)
        # (M + W)^{-1} M = L^{-T} (L^{-1} M), in M's memory (M^T is Fortran-ordered)
        K = blas.dtrmm(1.0, c, M.T, lower=1, overwrite_b=1)
        K = blas.dtrmm(1.0, c, K, lower=1, trans_a=1, overwrite_b=1)
        H = self.work.c
        kron_right(np.ascontiguousarray(K.T), self._halfW, H)  # K^T W / 2 = ((W kron I) K)^T / 2
        return H

    def through_eigen(self, M: NDArray[np.float64], step: int) -> NDArray[np.float64]:
        """``U (Lambda^{-1} + U^T Q U)^{-1} U^T`` for ``M = U Lambda U^T`` (Woodbury), with the
        eigenvalues at round-off level (``<= CERT eps lambda_max``) taken as the zeros they are."""
        P = np.zeros_like(M)
        seen, lam, V = information_eigh(M, step)  # refuses a matrix that is not PSD
        keep = lam > 0
        if not keep.any():
            return P
        U, lam = V[:, keep], lam[keep]
        K = U.T @ self.QJ[np.ix_(seen, seen)] @ U
        K.flat[:: K.shape[0] + 1] += 1.0 / lam
        R = np.linalg.cholesky(0.5 * (K + K.T))
        B = solve_triangular(R, U.T, lower=True)
        P[np.ix_(seen, seen)] = B.T @ B
        return P


class Marginals:
    """The ``blocks`` of ``Y^{-1}`` and their identifiability, by the rule of :mod:`crlb.linalg`.

    The fast path of :func:`crlb.linalg.marginal_covariances` for one step and
    the blocks asked for only: a Cholesky factor none of whose pivots (those of
    the unit-diagonal matrix, ``L_jj^2 / Y_jj``) the rule could call zero gives
    the blocks from the columns of ``L^{-1}`` (``Y^{-1} = L^{-T} L^{-1}``); any
    other step goes to :func:`crlb.linalg.dense_inverse_blocks`. Coordinate ``a``
    of the blocks must be a run of consecutive unknowns (``blocks[:, a] =
    blocks[0, a] + 0, 1, ...``, as the slot order makes them).
    """

    def __init__(self, blocks: NDArray[np.intp], rtol: float, work: Workspace):
        nb = blocks.shape[0]
        if not np.array_equal(blocks, blocks[0] + np.arange(nb)[:, None]):
            raise ValueError("each coordinate of the blocks must be a run of unknowns")
        self.blocks = blocks
        self.rtol = rtol
        self.work = work
        self._runs = [slice(int(b), int(b) + nb) for b in blocks[0]]

    def __call__(self, Y: NDArray[np.float64], Z: NDArray[np.float64] | None = None):
        """The blocks of ``(Y + Z)^{-1}`` (``Z`` = 0 if omitted) and their identifiability."""
        f = self.work.factor
        if Z is None:
            np.copyto(f.T, Y)  # symmetric: f = Y
        else:
            np.add(Y, Z, out=f.T)
        diag = np.diagonal(f).copy()
        if diag.min() > 0:
            c, info = lapack.dpotrf(f, lower=1, clean=1, overwrite_a=1)
            if info == 0 and not self._uncertain(np.diagonal(c) ** 2 / diag):
                tri_inverse(c)
                return self._blocks(c.T, diag)
        return dense_inverse_blocks(Y if Z is None else Y + Z, self.blocks, self.rtol)

    @staticmethod
    def _uncertain(pivots: NDArray[np.float64]) -> bool:
        # p_min^2 > NOISE_C eps means no pivot is <= NOISE_C eps / p_k for any k (the rule's
        # bound): the rule itself only when that cheap test fails
        p = float(pivots.min())
        return not p * p > NOISE_C * EPS and bool(uncertain_pivots(pivots).any())

    def _blocks(self, Lt: NDArray[np.float64], diag: NDArray[np.float64]):
        """``cov[k, a, b] = sum_j Lt[run_a k, j] Lt[run_b k, j]`` (``Lt = L^{-T}``, C order)."""
        nb, d = self.blocks.shape
        cov = np.empty((nb, d, d))
        for a, ra in enumerate(self._runs):
            for b in range(a + 1):
                cov[:, a, b] = cov[:, b, a] = np.einsum("kj,kj->k", Lt[ra], Lt[self._runs[b]])
        ok = identifiable(np.diagonal(cov, axis1=1, axis2=2) * diag[self.blocks], self.rtol)
        return cov, ok.all(axis=1)


def step_information(
    G_t: NDArray[np.float64],
    k: int,
    base: NDArray[np.float64],
    lay: Layout,
    out: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``out = base + 2**-k F(t)``: ``base`` (``S``, plus ``J_0`` at the first step) in slot
    order and the network's position block ``G_t``, scaled, at the position slots."""
    np.copyto(out, base)
    d, m, N = lay.d, lay.m, lay.N
    out.reshape(d, m, N, d, m, N)[:, 0, :, :, 0, :] += np.ldexp(G_t, -k).reshape(d, N, d, N)
    return out


class PackedSymmetric:
    """``T`` symmetric ``n x n`` matrices kept as their lower triangles (half the memory: at
    ``N s = 128`` and ``T = 1e4`` the filtered informations take 0.66 GB instead of 1.3, and
    fresh memory costs time to touch)."""

    def __init__(self, T: int, n: int):
        i, j = np.tril_indices(n)
        self._lower = i * n + j  # flat index of each kept entry
        full = np.empty((n, n), dtype=np.intp)
        full[i, j] = full[j, i] = np.arange(i.size)
        self._full = full.ravel()  # kept entry of each (i, j)
        self.data = np.empty((T, i.size))

    def put(self, t: int, Y: NDArray[np.float64]) -> None:
        np.take(Y.reshape(-1), self._lower, out=self.data[t])

    def get(self, t: int, out: NDArray[np.float64]) -> NDArray[np.float64]:
        """Matrix ``t`` into ``out`` (C order), from its lower triangle."""
        np.take(self.data[t], self._full, out=out.reshape(-1))
        return out


def sweeps(G, k, lay: Layout, link: Link, S, P0, blocks, rtol, *, causal: bool, smoothing: bool):
    """The causal and full marginals of every step, in scaled units (``None`` if not asked).

    ``G`` are the network blocks in their own units, ``2**-k G`` in the scaled
    ones. Forward: ``Y_1 = F(1) + S + J_0``, ``Y_{t+1} = F(t+1) + S +
    forward(Y_t)`` (the filtered information, the causal bound). Backward:
    ``Z_T = 0``, ``Z_t = backward(F(t+1) + S + Z_{t+1})``, ``J_t = Y_t + Z_t``
    (the full bound). The ``Y_t`` are kept (:class:`PackedSymmetric`) for the
    backward pass only when it runs.
    """
    T, n = G.shape[0], lay.n
    base = np.zeros((n, n))
    add_kron_eye(base, S, lay.N)
    base0 = base.copy()
    add_kron_eye(base0, P0, lay.N)
    marginals = Marginals(blocks, rtol, link.work)
    nb, d = blocks.shape
    out_c = (np.empty((T, nb, d, d)), np.empty((T, nb), dtype=bool)) if causal else None
    kept = PackedSymmetric(T, n) if smoothing else None
    Y = np.empty((2, n, n))
    with np.errstate(under="ignore"):  # 2**-k G: exact but for entries below 2**-1022
        for t in range(T):
            cur = Y[t % 2]
            step_information(G[t], k, base0 if t == 0 else base, lay, cur)
            if t:
                link.forward(Y[(t - 1) % 2], t + 1, cur)
            if causal:
                out_c[0][t], out_c[1][t] = marginals(cur)
            if smoothing:
                kept.put(t, cur)
        if not smoothing:
            return out_c, None
        out_f = (np.empty((T, nb, d, d)), np.empty((T, nb), dtype=bool))
        if causal:  # J_T = Y_T
            out_f[0][-1], out_f[1][-1] = out_c[0][-1], out_c[1][-1]
        else:
            out_f[0][-1], out_f[1][-1] = marginals(Y[(T - 1) % 2])
        Z, M = np.zeros((n, n)), np.empty((n, n))
        for t in range(T - 2, -1, -1):
            step_information(G[t + 1], k, base, lay, M)
            M += Z
            link.backward(M, t + 2, Z)
            out_f[0][t], out_f[1][t] = marginals(kept.get(t, M), Z)
    return out_c, out_f
