r"""The law on one base deployment: per-agent blocks of ``(F_G + M D)^{-1}`` by the cheaper route.

Both laws of :func:`crlb.design.design` need, for every M the search and the
curve ask for, the trace of each agent's 2 x 2 block of ``(F_G + M D)^{-1}``
(``D = blockdiag(Phi_k)`` for the law that holds in the field, ``D = rho/2 I``
for Theorem 2). Two exact routes give it:

**the pencil** (:func:`crlb.scaling.law_spectrum`, or ``eigh(F_G)`` for
``D = c I``): one dense eigendecomposition, ``~ 3.5e-10 s (2N)^3``, then every
M costs ``~ 7e-10 s * 2 N^2``; best when N is small or many M are asked;

**selected inversion** (:func:`crlb.linalg.inverse_diagonal_blocks` on the
sparse ``F_G + M D``): nothing up front, ``~ 0.6 ms + 200 ns * nnz`` per M
(``nnz`` of ``F_G``, about ``4 N (1 + degree)``); best for large N.

:class:`LawRoute` starts on the route that the cost model below says is
cheaper for a short search and moves to the pencil once the selected
inversions spent would have paid for it (so it never costs more than about
twice the better of the two, however many M are asked). The costs are a
formula of the problem's size, not timings, so which route runs never
depends on the machine; both agree to round-off (about 1e-13 relative), which
``tests/design/test_lawroute.py`` checks.

``F_G`` is built sparse here (:func:`sparse_geometry`, a k-d tree over the
agents), never as a dense ``2N x 2N`` array unless the pencil runs.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from crlb._lib.blocks import well_conditioned
from crlb._lib.torus import min_image
from crlb.errors import InvalidParameterError

__all__ = [
    "LawRoute",
    "expected_nnz",
    "law_costs",
    "law_estimate",
    "pencil_bytes",
    "sparse_geometry",
]

# One core of the development machine (OPENBLAS_NUM_THREADS=1, loaded), N = 100-1000 at link
# densities of 10-90 nonzeros per row: law_spectrum 2.8-8.8e-10 s per (2N)^3 (the larger at
# small N), eigh 1.6-3.5e-10, one pencil evaluation 4.9-22e-10 s per 2 N^2, one selected
# inversion 0.97-13 ms (120-300 ns per nonzero of F_G).
PENCIL_SECONDS = 3.5e-10  # per (2N)^3: law_spectrum (Cholesky, two triangular solves, eigh)
EIGH_SECONDS = 2.0e-10  # per (2N)^3: eigh(F_G), Theorem 2's pencil
EVAL_SECONDS = 7.0e-10  # per 2 N^2: one M on the pencil
SPARSE_CALL_SECONDS = 6e-4  # per M by selected inversion ...
SPARSE_NNZ_SECONDS = 2e-7  # ... plus this per nonzero of F_G
#: A route starts on the pencil when it costs at most this many selected inversions (the
#: secant search asks for about 4-6 M per target) and its share of SPARSE_LOAD_SECONDS: for
#: 16 base deployments at the README example's density, from N of about 250 on, selected
#: inversion.
START_PENCIL_CALLS = 8
#: The one-off CPU cost of the compiled sparse kernels in a fresh process (numba's cache
#: loaded on the first selected inversion), shared by the routes of one law.
SPARSE_LOAD_SECONDS = 0.3


#: Evaluations of M per base deployment that :func:`law_estimate` assumes: secant searches
#: (about 4-10 per target) and the thinned plot grid (at least 8).
LAW_CALLS = 30


def expected_nnz(n_agents: int, rho: float) -> float:
    """Expected nonzeros of ``F_G`` (2N x 2N): ``4 N (1 + (N - 1) rho)`` for link probability rho.

    Examples
    --------
    >>> expected_nnz(1000, 0.0)   # the diagonal blocks only
    4000.0
    """
    return 4.0 * n_agents * (1.0 + (n_agents - 1) * min(max(rho, 0.0), 1.0))


def pencil_bytes(n_agents: int) -> float:
    """Peak bytes of one pencil: F_G, D, S and the eigenvectors, dense (2N x 2N) each."""
    return 8.0 * 5 * (2 * n_agents) ** 2


def law_estimate(n_agents: int, rho: float, n_base: int, memory: float) -> tuple[float, float, str]:
    """``(seconds, bytes, route)`` of the field's law on ``n_base`` base deployments.

    The cheaper route for :data:`LAW_CALLS` evaluations of M: the pencil's
    one-off eigendecomposition (only if ``n_base`` of them fit ``memory``) or
    that many selected inversions, which hold about ``64 nnz log2(2N)``
    bytes (the fill of nested dissection). Theorem 2's law, beside it in
    :func:`crlb.design.design`, costs about as much again.

    Examples
    --------
    >>> s, b, route = law_estimate(1000, 0.005, 16, 2.0**30)
    >>> route, round(s, 1), b < 2**30
    ('sparse', 2.6, True)
    """
    nnz = expected_nnz(n_agents, rho)
    pencil, _, sparse = law_costs(n_agents, nnz)
    dense_bytes = n_base * pencil_bytes(n_agents)
    if dense_bytes <= memory and pencil <= LAW_CALLS * sparse:
        return n_base * pencil, dense_bytes, "pencil"
    return n_base * LAW_CALLS * sparse, 64.0 * nnz * max(1.0, math.log2(2 * n_agents)), "sparse"


def law_costs(n_agents: int, nnz: float, *, paper: bool = False) -> tuple[float, float, float]:
    """``(pencil, per_m_pencil, per_m_sparse)``: estimated seconds of one core.

    Parameters
    ----------
    n_agents : int
        N.
    nnz : float
        Nonzeros of ``F_G`` (2N x 2N), actual or expected.
    paper : bool
        Theorem 2's pencil (``eigh(F_G)``) instead of :func:`crlb.scaling.law_spectrum`.

    Examples
    --------
    >>> pencil, per_m, sparse = law_costs(1000, 20_000)
    >>> round(pencil, 2), round(1e3 * per_m, 2), round(1e3 * sparse, 1)
    (2.8, 1.4, 4.6)
    """
    n = 2 * n_agents
    pencil = (EIGH_SECONDS if paper else PENCIL_SECONDS) * n**3
    # nested dissection on a planar graph: O(n^1.5) beyond the measured N <= 1000
    grow = max(1.0, math.sqrt(n_agents / 1000.0))
    sparse = SPARSE_CALL_SECONDS + SPARSE_NNZ_SECONDS * nnz * grow
    return pencil, EVAL_SECONDS * n * n_agents, sparse


def sparse_geometry(
    agents: NDArray[np.float64],
    anchors: NDArray[np.float64],
    radius: float,
    torus: float | None = None,
) -> sp.csr_array:
    """``F_G`` of one deployment as a sparse (2N, 2N) CSR array, paper ordering.

    Equal (to round-off in the diagonal sums) to
    :func:`crlb.scaling.geometry_matrices`: pairs at distance ``<= radius`` are
    linked, on the torus by the minimum image.

    Parameters
    ----------
    agents : ndarray, shape (N, 2)
        Agent positions [m].
    anchors : ndarray, shape (M, 2)
        Anchor positions [m] (M may be 0).
    radius : float
        R [m].
    torus : float, optional
        Side L [m] of a square torus.

    Raises
    ------
    InvalidParameterError
        Two linked nodes at the same position (the range gradient is undefined).

    Examples
    --------
    >>> F = sparse_geometry(np.array([[1.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 2.0]]), 5.0)
    >>> F.toarray()   # anchors along x and along y
    array([[1., 0.],
           [0., 1.]])
    """
    from scipy.spatial import cKDTree

    P = np.asarray(agents, dtype=float).reshape(-1, 2)
    Q = np.asarray(anchors, dtype=float).reshape(-1, 2)
    N = P.shape[0]
    R = float(radius)
    reach = R * (1.0 + 1e-9) if math.isfinite(R) else np.inf  # candidates; exact test below
    box = None if torus is None else float(torus)

    def wrap(X):
        if box is None:
            return X
        W = X - box * np.floor(X / box)
        return np.where(W >= box, 0.0, W)  # floor round-off: keep inside [0, L)

    tree = cKDTree(wrap(P), boxsize=box)
    ij = tree.query_pairs(reach, output_type="ndarray")
    i, j = ij[:, 0], ij[:, 1]
    ex, ey, ok = _units(P[i] - P[j], R, box, "agents", i, j)
    i, j = i[ok], j[ok]
    if Q.shape[0]:
        pairs = tree.sparse_distance_matrix(
            cKDTree(wrap(Q), boxsize=box), reach, output_type="ndarray"
        )
        ka, a = pairs["i"].astype(np.intp), pairs["j"].astype(np.intp)
        ax, ay, oka = _units(P[ka] - Q[a], R, box, "agent and anchor", ka, a)
        ka, ax, ay = ka[oka], ax[oka], ay[oka]
    else:
        ka, ax, ay = (np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0))
    xx, xy, yy = ex * ex, ex * ey, ey * ey
    both = np.concatenate([i, j])

    def diag(v, w):
        return np.bincount(both, np.tile(v, 2), N) + np.bincount(ka, w, N)

    dxx, dxy, dyy = diag(xx, ax * ax), diag(xy, ax * ay), diag(yy, ay * ay)
    k = np.arange(N)
    rows = np.concatenate([i, j, i, j + N, i + N, j, i + N, j + N, k, k, k + N, k + N])
    cols = np.concatenate([j, i, j + N, i, j, i + N, j + N, i + N, k, k + N, k, k + N])
    vals = np.concatenate([-xx, -xx, -xy, -xy, -xy, -xy, -yy, -yy, dxx, dxy, dxy, dyy])
    return sp.csr_array((vals, (rows, cols)), shape=(2 * N, 2 * N))


def _units(d, R, box, what, i, j):
    """Unit vectors ``(ex, ey)`` of the differences ``d`` and the mask of those within R."""
    d = min_image(d, box)
    r2 = d[:, 0] ** 2 + d[:, 1] ** 2
    ok = r2 <= R * R
    same = ok & (r2 == 0)
    if np.any(same):
        n = int(np.argmax(same))
        raise InvalidParameterError(
            f"{what} ({int(i[n])}, {int(j[n])}) are linked but at the same position, so the "
            "range gradient is undefined"
        )
    inv = 1.0 / np.sqrt(np.where(ok, r2, 1.0))
    return d[:, 0] * inv, d[:, 1] * inv, ok


class LawRoute:
    """Per-agent MSE at g = 1 of one base deployment, ``tr [(F_G + M D)^{-1}]_kk``, at any M > 0.

    Parameters
    ----------
    F : scipy.sparse.csr_array, shape (2N, 2N)
        ``F_G`` (:func:`sparse_geometry`).
    increment : ndarray, shape (N, 2, 2), or float
        ``Phi_k`` of every agent (the field's law), or ``c`` for ``D = c I``
        (Theorem 2, ``c = rho / 2``).
    pencil : bool
        Whether the dense pencil may be built (False when it would not fit
        the memory budget): then every M is a selected inversion.
    share : int
        Routes that share the one-off :data:`SPARSE_LOAD_SECONDS` (the base
        deployments of one law).
    components : list of int arrays, optional
        :func:`agent_components` of ``F``, if already computed.

    Examples
    --------
    >>> F = sparse_geometry(np.array([[0.0, 0.0], [1.0, 0.0]]), np.zeros((0, 2)), 2.0)
    >>> r = LawRoute(F, 0.5)
    >>> r.mse(2).round(6).tolist()   # x: ([[1, -1], [-1, 1]] + I)^-1 has 2/3; y: 1 / 1
    [1.666667, 1.666667]
    >>> r.route   # N = 2: the pencil costs less than a few selected inversions
    'pencil'
    """

    def __init__(
        self,
        F: sp.csr_array,
        increment: NDArray[np.float64] | float,
        *,
        pencil: bool = True,
        share: int = 1,
        components: list[NDArray[np.intp]] | None = None,
    ) -> None:
        self.F = F
        self.allow_pencil = pencil
        self.N = F.shape[0] // 2
        self.paper = np.ndim(increment) == 0
        N = self.N
        if self.paper:
            self.c = float(increment)
            self.D = sp.eye_array(2 * N, format="csr") * self.c
            self.alone = np.full(N, 2.0 / self.c) if self.c > 0 else np.full(N, np.inf)
        else:
            B = np.asarray(increment, dtype=float)
            self.blocks = B
            det = B[:, 0, 0] * B[:, 1, 1] - B[:, 0, 1] * B[:, 1, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                alone = (B[:, 0, 0] + B[:, 1, 1]) / det
            self.alone = np.where(det > 0, alone, np.inf)  # tr D_k^{-1}: the anchors alone
            k = np.arange(N)
            rows = np.concatenate([k, k, k + N, k + N])
            cols = np.concatenate([k, k + N, k, k + N])
            vals = np.concatenate([B[:, 0, 0], B[:, 0, 1], B[:, 1, 0], B[:, 1, 1]])
            self.D = sp.csr_array((vals, (rows, cols)), shape=(2 * N, 2 * N))
        self.pencil_cost, self.eval_cost, self.sparse_cost = law_costs(N, F.nnz, paper=self.paper)
        self.components = agent_components(F) if components is None else components
        # the pencil splits along the components of the agents' graph: sum of cubes, not N^3
        sizes = np.array([c.size for c in self.components], dtype=float)
        share = float(np.sum(sizes**3)) / max(N, 1) ** 3
        self.pencil_cost *= share
        self._pattern = None  # F_G + m D's layout, made on the first selected inversion
        self.spent = 0.0  # estimated seconds of selected inversions so far
        self._pencil = None
        sparse = START_PENCIL_CALLS * self.sparse_cost + SPARSE_LOAD_SECONDS / share
        if pencil and self.pencil_cost <= sparse:
            self._build_pencil()

    @property
    def route(self) -> str:
        """``"pencil"`` or ``"sparse"``: the route the next M takes (unless it switches)."""
        return "pencil" if self._pencil is not None else "sparse"

    def next_cost(self) -> float:
        """Estimated seconds of one core of one more M on the current route."""
        return self.eval_cost if self._pencil is not None else self.sparse_cost

    def mse(self, m: int) -> NDArray[np.float64]:
        """(N,) each agent's ``tr [(F_G + m D)^{-1}]_kk``, m > 0 (inf: not identifiable)."""
        switch = self.allow_pencil and self.spent + self.sparse_cost > self.pencil_cost
        if self._pencil is None and switch:
            self._build_pencil()  # the selected inversions so far would have paid for it
        if self._pencil is not None:
            return self._pencil(float(m))
        return self.sparse_mse(m)

    def sparse_mse(self, m: float) -> NDArray[np.float64]:
        """:meth:`mse` by selected inversion of ``F_G + m D``, whatever the route."""
        from crlb.linalg import inverse_diagonal_blocks

        self.spent += self.sparse_cost
        N = self.N
        idx = np.stack([np.arange(N), np.arange(N) + N], axis=1)
        if self._pattern is None:
            self._pattern, self._F_data, self._D_data = self._aligned()
        A = self._pattern.copy()
        A.data = self._F_data + float(m) * self._D_data  # F_G + m D, no sparse addition
        cov, ok = inverse_diagonal_blocks(A, idx)
        return np.where(ok, cov[:, 0, 0] + cov[:, 1, 1], np.inf)

    def _aligned(self):
        """``(pattern, f, d)`` with ``F + m D`` = ``f + m d`` on ``pattern``: F_G's own CSR
        layout when it holds every entry of D (:func:`sparse_geometry` stores every agent's
        2 x 2 diagonal block), else the union of both layouts."""
        F, N = sp.csr_array(self.F), self.N
        F.sum_duplicates()
        rows = np.repeat(np.arange(2 * N), np.diff(F.indptr))
        cols = F.indices
        own = rows % N == cols % N  # agent k's own 2 x 2 block
        if self.paper:
            on = rows == cols
            d = np.where(on, self.c, 0.0)
            full = int(on.sum()) == 2 * N
        else:
            k = rows % N
            d = np.where(own, self.blocks[k, rows // N, cols // N], 0.0)
            full = int(own.sum()) == 4 * N
        if full:
            return F, F.data.copy(), d
        return _aligned(F, self.D)

    def _build_pencil(self) -> None:
        if self.paper:
            self._pencil = _ComponentPencil(self.F, self.components, self.c)
        elif well_conditioned(self.blocks):
            self._pencil = _ComponentPencil(self.F, self.components, self.blocks)
        else:  # a block of D (nearly) singular: the general pencil on the whole F_G
            from crlb.scaling import law_spectrum

            spectrum = law_spectrum(self.F.toarray(), self.blocks)
            self._pencil = lambda m: spectrum.agent_mse([m])[0]


def _aligned(F: sp.csr_array, D: sp.csr_array):
    """``(pattern, f, d)``: a CSR array on the union of both patterns, and F's and D's values
    on it (explicit zeros kept), so that ``F + m D`` is ``f + m d`` on that pattern."""
    Fc, Dc = F.tocoo(), D.tocoo()
    rows, cols = np.concatenate([Fc.row, Dc.row]), np.concatenate([Fc.col, Dc.col])
    zf, zd = np.zeros(Fc.nnz), np.zeros(Dc.nnz)
    A = sp.csr_array((np.concatenate([Fc.data, zd]), (rows, cols)), shape=F.shape)
    B = sp.csr_array((np.concatenate([zf, Dc.data]), (rows, cols)), shape=F.shape)
    A.sum_duplicates()
    B.sum_duplicates()
    if not (np.array_equal(A.indptr, B.indptr) and np.array_equal(A.indices, B.indices)):
        raise AssertionError("F and D were not laid out on the same pattern")  # pragma: no cover
    return A, A.data.copy(), B.data.copy()


def agent_components(F: sp.csr_array) -> list[NDArray[np.intp]]:
    """The agents of each connected component of the graph of ``F`` (2N x 2N, paper ordering).

    Examples
    --------
    >>> F = sparse_geometry(np.array([[0.0, 0.0], [1.0, 0.0], [9.0, 0.0]]), np.zeros((0, 2)), 2.0)
    >>> [c.tolist() for c in agent_components(F)]
    [[0, 1], [2]]
    """
    from scipy.sparse.csgraph import connected_components

    N = F.shape[0] // 2
    C = sp.coo_array(F)
    links = C.data != 0
    agents = sp.csr_array(
        (np.ones(int(links.sum())), (C.row[links] % N, C.col[links] % N)), shape=(N, N)
    )
    _, label = connected_components(agents, directed=False)
    order = np.argsort(label, kind="stable")
    return np.split(order, np.cumsum(np.bincount(label))[:-1])


class _ComponentPencil:
    r"""``tr [(F_G + m D)^{-1}]_kk`` for every m from one ``eigh`` per component of the graph.

    ``F_G + m D`` is block diagonal over the connected components of the agents' graph (``D``
    is block diagonal per agent), so its pencil is: ``X_c = D_c^{-1/2} F_c D_c^{-1/2} = Q
    diag(lambda) Q^T`` per component gives agent k ``sum_i w_ki / (lambda_i + m)`` with
    ``w_ki = q_ki^T D_k^{-1} q_ki`` (the scaled pencil of :func:`crlb.scaling.law_spectrum`);
    for Theorem 2's ``D = c I``, ``X_c = F_c`` and ``sum_i w_ki / (lambda_i + c m)``.
    Components of one size are diagonalized as one stack; the weights of all components
    are one (N, 2N) matrix (zero across components), so each m is one product. The
    field's law applies the identifiability rule of :mod:`crlb.linalg` as ``law_spectrum``
    does: ``max(A_xx, A_yy) tr [A^{-1}]_kk <= 1 / rtol`` for ``A = F_G + m D``.
    """

    def __init__(self, F: sp.csr_array, components, increment) -> None:
        from crlb.linalg import DEFAULT_RTOL

        N = F.shape[0] // 2
        self.paper = np.ndim(increment) == 0
        self.c = float(increment) if self.paper else 1.0
        self.rtol = DEFAULT_RTOL
        Fd = F.toarray()
        sizes = np.array([c.size for c in components])
        self.lam = np.empty(2 * N)
        self.W = np.zeros((N, 2 * N))
        start = 0
        for n in np.unique(sizes):
            agents = np.stack([components[c] for c in np.flatnonzero(sizes == n)])  # (k, n)
            idx = np.concatenate([agents, agents + N], axis=1)  # (k, 2n)
            Fc = Fd[idx[:, :, None], idx[:, None, :]]
            lam, w = self._diagonalize(Fc, None if self.paper else increment[agents])
            pos = start + np.arange(agents.size * 2).reshape(agents.shape[0], 2 * n)
            self.lam[pos] = lam
            self.W[agents[:, :, None], pos[:, None, :]] = w
            start += agents.size * 2
        if not self.paper:
            d = F.diagonal()
            self.dF = np.stack([d[:N], d[N:]])
            self.dD = np.stack([increment[:, 0, 0], increment[:, 1, 1]])

    @staticmethod
    def _diagonalize(Fc, blocks):
        """``(lambda, w)`` of a stack of k components of n agents: (k, 2n) and (k, n, 2n)."""
        n = Fc.shape[-1] // 2
        if blocks is None:
            lam, V = np.linalg.eigh(Fc)
            return np.maximum(lam, 0.0), V[:, :n] ** 2 + V[:, n:] ** 2
        sym = 0.5 * (blocks + np.swapaxes(blocks, -1, -2))
        w, U = np.linalg.eigh(sym)  # (k, n, 2), (k, n, 2, 2)
        T = (U / np.sqrt(w)[..., None, :]) @ np.swapaxes(U, -1, -2)  # D_k^{-1/2}
        Dinv = (U / w[..., None, :]) @ np.swapaxes(U, -1, -2)
        k = np.arange(n)
        Tn = np.zeros(Fc.shape)  # blockdiag(D_k^{-1/2}) in paper ordering
        for a in range(2):
            for b in range(2):
                Tn[:, a * n + k, b * n + k] = T[:, :, a, b]
        X = Tn @ Fc @ Tn
        lam, Q = np.linalg.eigh(0.5 * (X + np.swapaxes(X, -1, -2)))
        Qk = Q.reshape(-1, 2, n, 2 * n).transpose(0, 2, 1, 3)  # (k, n, 2, 2n): q_ki
        u = np.sum(Qk * (Dinv @ Qk), axis=2)
        return np.maximum(lam, 0.0), u  # X is PSD: round-off below 0 on F's null space

    def __call__(self, m: float) -> NDArray[np.float64]:
        mse = self.W @ (1.0 / (self.lam + self.c * m))
        if self.paper:
            return mse
        worst = np.max(self.dF + m * self.dD, axis=0) * mse
        return np.where(worst * self.rtol <= 1.0, mse, np.inf)
