"""BLAS threads, the panel width and a small product for the supernodal factorization.

The dense work on the fronts is LAPACK / BLAS-3 (:mod:`crlb.linalg._blas`);
most fronts of a planar network are small (a few dozen unknowns), so BLAS
runs on one thread inside the factorization (:class:`single_threaded_blas`),
and the one remaining product (:func:`_mm`, in the null-vector sweep) switches
from loops to BLAS (``dgemm``) only above ``_SMALL`` multiply-adds.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._blas import gemm

#: Loops instead of BLAS below this many multiply-adds per dense product.
_SMALL = 4096

#: Panel width of the blocked dense LDL^T (pivots decided one at a time inside a panel).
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
        return gemm(A, B)
    C = np.zeros((a, b))
    for i in range(a):
        for t in range(k):
            f = A[i, t]
            if f != 0.0:
                for j in range(b):
                    C[i, j] += f * B[t, j]
    return C
