"""Dense kernels of the supernodal factorization: small products, partial LDL^T, inverses.

Most fronts of a planar network are small (a few dozen unknowns), so every
product switches from loops to BLAS (``np.dot``) only above ``_SMALL``
multiply-adds, and BLAS runs on one thread inside the factorization
(:class:`single_threaded_blas`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._singular import EPS, NEG_FACTOR, NOISE_C

#: Loops instead of BLAS below this many multiply-adds per dense product.
_SMALL = 4096

#: Panel width of the blocked dense LDL^T and triangular inverse.
_NB = 64


# --------------------------------------------------------------------------- #
# BLAS threads
# --------------------------------------------------------------------------- #
def _openblas_thread_api():
    """(get, set) of the OpenBLAS that scipy (hence numba's ``np.dot``) uses, or None."""
    import ctypes
    import glob
    import os

    import scipy

    libdir = os.path.join(os.path.dirname(os.path.dirname(scipy.__file__)), "scipy.libs")
    for path in sorted(glob.glob(os.path.join(libdir, "libscipy_openblas*.so*"))):
        try:
            lib = ctypes.CDLL(path)
            get = lib.scipy_openblas_get_num_threads
            put = lib.scipy_openblas_set_num_threads
        except (OSError, AttributeError):
            continue
        get.restype = ctypes.c_int
        put.argtypes = [ctypes.c_int]
        return get, put
    return None


_BLAS_API = _openblas_thread_api()


class single_threaded_blas:
    """Run BLAS on one thread inside the block (restores the previous count).

    Most fronts are small: multithreaded OpenBLAS on them costs far more in
    synchronisation than it gains (5-20x slower on a loaded 2-core machine).
    """

    def __enter__(self):
        self.prev = None
        if _BLAS_API is not None:
            self.prev = _BLAS_API[0]()
            _BLAS_API[1](1)
        return self

    def __exit__(self, *exc):
        if self.prev is not None:
            _BLAS_API[1](self.prev)
        return False


# --------------------------------------------------------------------------- #
# small dense kernels (loops when small, BLAS through np.dot otherwise)
# --------------------------------------------------------------------------- #
@njit(cache=True)
def _mm(A, B):
    """A @ B for C-contiguous A (a x k) and B (k x b)."""
    a, k = A.shape
    b = B.shape[1]
    if a * k * b > _SMALL:
        return np.dot(A, B)
    C = np.zeros((a, b))
    for i in range(a):
        for t in range(k):
            f = A[i, t]
            if f != 0.0:
                for j in range(b):
                    C[i, j] += f * B[t, j]
    return C


@njit(cache=True)
def _mm_nt(A, B):
    """A @ B.T for C-contiguous A (a x k) and B (b x k)."""
    if A.shape[0] * A.shape[1] * B.shape[0] > _SMALL:
        return np.dot(A, B.T)
    return _mm(A, np.ascontiguousarray(B.T))


@njit(cache=True)
def _mm_tn(A, B):
    """A.T @ B for C-contiguous A (k x a) and B (k x b)."""
    if A.shape[0] * A.shape[1] * B.shape[1] > _SMALL:
        return np.dot(A.T, B)
    return _mm(np.ascontiguousarray(A.T), B)


@njit(cache=True)
def _partial_ldl(A, ns, fdiag, trusted, D, neg, uncertain, kappa):
    """Eliminate the first ``ns`` rows/columns of the symmetric front ``A`` in place.

    On return ``A[:ns, :]`` holds ``U = L^T`` (unit upper: strictly upper
    part of ``A[:ns, :ns]`` and all of ``A[:ns, ns:]``) and ``D[:ns]`` the
    pivots. ``kappa`` is the largest ``F_kk / d_k`` over the nonzero pivots
    eliminated so far below this front (its descendants), and
    ``tol_j = NOISE_C eps kappa F_jj`` the round-off of pivot ``j``. A pivot
    ``d_j <= 0`` is set to 0 with its row of ``U`` and recorded in ``neg[j]``
    when below ``-NEG_FACTOR tol_j`` (suspected indefinite input, verified
    later). A positive pivot ``<= tol_j`` that is not ``trusted[j]`` (already
    certified genuine) is set to 0 too, provisionally, and its value recorded
    in ``uncertain[j]`` for the certificate of :mod:`crlb.linalg._singular`;
    it does not raise ``kappa``. Returns the updated ``kappa``.
    ``A[ns:, ns:]`` is not touched (see :func:`_schur`).
    """
    m = A.shape[0]
    for k0 in range(0, ns, _NB):
        k1 = min(k0 + _NB, ns)
        for j in range(k0, k1):
            for p in range(k0, j):
                w = A[p, j] * D[p]
                if w != 0.0:
                    for c in range(j, m):
                        A[j, c] -= w * A[p, c]
            dj = A[j, j]
            tol = NOISE_C * EPS * kappa * fdiag[j]
            if dj <= 0.0 or (dj <= tol and not trusted[j]):
                if dj < -NEG_FACTOR * tol:
                    neg[j] = dj
                elif dj > 0.0:
                    uncertain[j] = dj
                D[j] = 0.0
                for c in range(j + 1, m):
                    A[j, c] = 0.0
            else:
                kappa = max(kappa, fdiag[j] / dj)
                D[j] = dj
                inv = 1.0 / dj
                for c in range(j + 1, m):
                    A[j, c] *= inv
            A[j, j] = 1.0
        if k1 < ns:
            # trailing update of the fully summed rows k1..ns-1 (columns k1..m-1)
            P = A[k0:k1, k1:m].copy()
            W = P.copy()
            for t in range(k1 - k0):
                W[t, :] *= D[k0 + t]
            T = _mm_tn(np.ascontiguousarray(P[:, : ns - k1]), W)
            for i in range(ns - k1):
                for c in range(i, m - k1):
                    A[k1 + i, k1 + c] -= T[i, c]
    return kappa


@njit(cache=True)
def _schur(A, ns, D):
    """Contribution block ``A22 - U12^T D U12`` after :func:`_partial_ldl`."""
    m = A.shape[0]
    U12 = A[:ns, ns:].copy()
    W = U12.copy()
    for t in range(ns):
        W[t, :] *= D[t]
    CB = A[ns:, ns:].copy()
    T = _mm_tn(U12, W)
    for i in range(m - ns):
        for c in range(m - ns):
            CB[i, c] -= T[i, c]
    return U12, CB


@njit(cache=True)
def _unit_upper_inverse(A, ns):
    """Inverse of the unit upper triangle stored in ``A[:ns, :ns]``."""
    X = np.zeros((ns, ns))
    i1 = ns
    while i1 > 0:
        i0 = max(0, i1 - _NB)
        # diagonal block by back substitution on rows
        for i in range(i1 - 1, i0 - 1, -1):
            X[i, i] = 1.0
            for k in range(i + 1, i1):
                u = A[i, k]
                if u != 0.0:
                    for j in range(k, i1):
                        X[i, j] -= u * X[k, j]
        if i1 < ns:
            # X[i0:i1, i1:] = -X_ii @ (U[i0:i1, i1:] @ X[i1:, i1:])
            T = _mm(A[i0:i1, i1:ns].copy(), X[i1:, i1:].copy())
            S = _mm(X[i0:i1, i0:i1].copy(), T)
            for i in range(i1 - i0):
                for j in range(ns - i1):
                    X[i0 + i, i1 + j] = -S[i, j]
        i1 = i0
    return X
