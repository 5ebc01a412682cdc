"""BLAS-3 and LAPACK kernels callable from numba, on blocks of C-ordered fronts.

The routines are scipy's (``scipy.linalg.cython_blas`` / ``cython_lapack``),
bound by name as external symbols (``llvmlite.binding.add_symbol``) so that
the numba functions calling them stay cacheable: the cached machine code
refers to the symbol, which is bound again at every import.

A C-ordered ``m x m`` array ``A`` read column-major is ``A^T``; for the
symmetric fronts of the factorization that is ``A`` itself, with the roles of
the triangles swapped. Each kernel below states its effect in the C view
(``A[i, j]``, row ``i``), which is how the callers use it: the *upper*
triangle in C is the *lower* one for LAPACK. ``ld`` is the row length of the
array that holds the block (the front's ``m``), ``off`` the flat offset of
the block's first entry.
"""

from __future__ import annotations

import llvmlite.binding as llvm
import numpy as np
from numba import njit, types
from numba.extending import get_cython_function_address

__all__ = [
    "gemm",
    "lauum_upper",
    "symm_upper",
    "syr2k_upper",
    "syrk_upper",
    "trsm_upper",
    "trtri_upper",
]


def _bind(module: str, name: str, nargs: int):
    """An external numba function for ``module.name`` (every argument a pointer)."""
    symbol = f"crlb_linalg_{name}"
    llvm.add_symbol(symbol, get_cython_function_address(f"scipy.linalg.{module}", name))
    return types.ExternalFunction(symbol, types.void(*([types.voidptr] * nargs)))


_dtrtri = _bind("cython_lapack", "dtrtri", 6)
_dlauum = _bind("cython_lapack", "dlauum", 5)
_dtrsm = _bind("cython_blas", "dtrsm", 11)
_dsyrk = _bind("cython_blas", "dsyrk", 10)
_dsymm = _bind("cython_blas", "dsymm", 12)
_dsyr2k = _bind("cython_blas", "dsyr2k", 12)
_dgemm = _bind("cython_blas", "dgemm", 13)

# Fortran character arguments, as bytes. Each kernel packs its scalar arguments into
# small arrays itself (no shared packing helpers: a numba function per argument count
# cost more compilation than the kernels)
_L, _R, _N, _T, _U = ord("L"), ord("R"), ord("N"), ord("T"), ord("U")


@njit(cache=True)
def trsm_upper(flat, roff, n, boff, nb, ld, trans, unit):
    """``B := R^{-T} B`` (``trans``) or ``B := R^{-1} B``, ``R`` upper ``n x n``, ``B`` ``n x nb``.

    Both blocks live in ``flat`` with row length ``ld``; ``unit``: ``R`` has a
    unit diagonal (not read).
    """
    # column-major: B^T (nb x n) := B^T R^{-1} = B^T L^{-T}  (L = R^T lower), or B^T L^{-1}
    c = np.empty(4, dtype=np.uint8)
    c[0], c[1], c[2], c[3] = _R, _L, _T if trans else _N, _U if unit else _N
    iv = np.empty(3, dtype=np.int32)
    iv[0], iv[1], iv[2] = nb, n, ld
    one = np.empty(1)
    one[0] = 1.0
    _dtrsm(
        c[0:].ctypes, c[1:].ctypes, c[2:].ctypes, c[3:].ctypes, iv[0:].ctypes, iv[1:].ctypes,
        one.ctypes, flat[roff:].ctypes, iv[2:].ctypes, flat[boff:].ctypes, iv[2:].ctypes,
    )  # fmt: skip


@njit(cache=True)
def trtri_upper(flat, off, n, ld):
    """The upper triangle of the block, a unit upper ``U`` (diagonal not read), becomes
    ``U^{-1}`` (its diagonal is left as it was). Returns LAPACK's ``info``."""
    c = np.empty(2, dtype=np.uint8)
    c[0], c[1] = _L, _U
    iv = np.empty(3, dtype=np.int32)
    iv[0], iv[1], iv[2] = n, ld, 0
    _dtrtri(c[0:].ctypes, c[1:].ctypes, iv[0:].ctypes, flat[off:].ctypes, iv[1:].ctypes,
            iv[2:].ctypes)  # fmt: skip
    return iv[2]


@njit(cache=True)
def lauum_upper(flat, off, n, ld):
    """The upper triangle of the block, an upper triangular ``Y``, becomes that of ``Y Y^T``."""
    c = np.empty(1, dtype=np.uint8)
    c[0] = _L
    iv = np.empty(3, dtype=np.int32)
    iv[0], iv[1], iv[2] = n, ld, 0
    _dlauum(c[0:].ctypes, iv[0:].ctypes, flat[off:].ctypes, iv[1:].ctypes, iv[2:].ctypes)
    return iv[2]


@njit(cache=True)
def syrk_upper(flat, woff, k, n, coff, ld):
    """Upper triangle of ``C := C - W^T W`` (``W``: ``k x n``, ``C``: ``n x n``, rows ``ld``)."""
    c = np.empty(2, dtype=np.uint8)
    c[0], c[1] = _L, _N
    iv = np.empty(3, dtype=np.int32)
    iv[0], iv[1], iv[2] = n, k, ld
    ab = np.empty(2)
    ab[0], ab[1] = -1.0, 1.0
    _dsyrk(
        c[0:].ctypes, c[1:].ctypes, iv[0:].ctypes, iv[1:].ctypes, ab[0:].ctypes,
        flat[woff:].ctypes, iv[2:].ctypes, ab[1:].ctypes, flat[coff:].ctypes, iv[2:].ctypes,
    )  # fmt: skip


@njit(cache=True)
def symm_upper(S, soff, n, ld, M, k, C, coff, ldc):
    """``C := -M S`` with ``S`` symmetric ``n x n`` (upper triangle read), ``M`` ``k x n``.

    ``S`` and ``C`` are blocks of flat arrays (row lengths ``ld``, ``ldc``);
    ``M`` is a C-contiguous ``(k, n)`` array.
    """
    # column-major: C^T (n x k) := -S M^T, S "lower", M^T is M read column-major
    c = np.empty(2, dtype=np.uint8)
    c[0], c[1] = _L, _L
    iv = np.empty(5, dtype=np.int32)
    iv[0], iv[1], iv[2], iv[3], iv[4] = n, k, ld, n, ldc
    ab = np.empty(2)
    ab[0], ab[1] = -1.0, 0.0
    _dsymm(
        c[0:].ctypes, c[1:].ctypes, iv[0:].ctypes, iv[1:].ctypes, ab[0:].ctypes,
        S[soff:].ctypes, iv[2:].ctypes, M.ctypes, iv[3:].ctypes, ab[1:].ctypes,
        C[coff:].ctypes, iv[4:].ctypes,
    )  # fmt: skip


@njit(cache=True)
def syr2k_upper(M, k, n, B, boff, ldb, C, coff, ldc):
    """Upper triangle of ``C := C - (M B^T + B M^T) / 2``, for ``M B^T`` symmetric.

    ``M`` is a C-contiguous ``(k, n)`` array, ``B`` a ``k x n`` block and ``C``
    a ``k x k`` block of flat arrays (row lengths ``ldb``, ``ldc``): the
    triangle of ``C - M B^T`` at the cost of the triangle only.
    """
    # column-major: C^T (k x k) lower := C^T - (B M^T + M B^T) / 2 with B^T, M^T read as
    # column-major (n x k): trans = "T"
    c = np.empty(2, dtype=np.uint8)
    c[0], c[1] = _L, _T
    iv = np.empty(5, dtype=np.int32)
    iv[0], iv[1], iv[2], iv[3], iv[4] = k, n, ldb, n, ldc
    ab = np.empty(2)
    ab[0], ab[1] = -0.5, 1.0
    _dsyr2k(
        c[0:].ctypes, c[1:].ctypes, iv[0:].ctypes, iv[1:].ctypes, ab[0:].ctypes,
        B[boff:].ctypes, iv[2:].ctypes, M.ctypes, iv[3:].ctypes, ab[1:].ctypes,
        C[coff:].ctypes, iv[4:].ctypes,
    )  # fmt: skip


@njit(cache=True)
def gemm(A, B):
    """``A @ B`` for C-contiguous ``A`` (``a x k``) and ``B`` (``k x b``), ``k >= 1``."""
    # column-major: C^T (b x a) := B^T A^T, both read as stored
    a, k = A.shape
    b = B.shape[1]
    C = np.empty((a, b))
    c = np.empty(1, dtype=np.uint8)
    c[0] = _N
    iv = np.empty(3, dtype=np.int32)
    iv[0], iv[1], iv[2] = b, a, k
    ab = np.empty(2)
    ab[0], ab[1] = 1.0, 0.0
    _dgemm(
        c.ctypes, c.ctypes, iv[0:].ctypes, iv[1:].ctypes, iv[2:].ctypes, ab[0:].ctypes,
        B.ctypes, iv[0:].ctypes, A.ctypes, iv[2:].ctypes, ab[1:].ctypes, C.ctypes, iv[0:].ctypes,
    )  # fmt: skip
    return C
