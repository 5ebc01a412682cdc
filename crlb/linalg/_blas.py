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

# Fortran character arguments, as bytes
_L, _R, _N, _T, _U = ord("L"), ord("R"), ord("N"), ord("T"), ord("U")


@njit(cache=True)
def _chars(*c):
    out = np.empty(len(c), dtype=np.uint8)
    for i in range(len(c)):
        out[i] = c[i]
    return out


@njit(cache=True)
def _ints(*v):
    out = np.empty(len(v), dtype=np.int32)
    for i in range(len(v)):
        out[i] = v[i]
    return out


@njit(cache=True)
def _dbls(*v):
    out = np.empty(len(v))
    for i in range(len(v)):
        out[i] = v[i]
    return out


@njit(cache=True)
def trsm_upper(flat, roff, n, boff, nb, ld, trans, unit):
    """``B := R^{-T} B`` (``trans``) or ``B := R^{-1} B``, ``R`` upper ``n x n``, ``B`` ``n x nb``.

    Both blocks live in ``flat`` with row length ``ld``; ``unit``: ``R`` has a
    unit diagonal (not read).
    """
    # column-major: B^T (nb x n) := B^T R^{-1} = B^T L^{-T}  (L = R^T lower), or B^T L^{-1}
    c = _chars(_R, _L, _T if trans else _N, _U if unit else _N)
    iv = _ints(nb, n, ld)
    one = _dbls(1.0)
    _dtrsm(
        c[0:].ctypes, c[1:].ctypes, c[2:].ctypes, c[3:].ctypes, iv[0:].ctypes, iv[1:].ctypes,
        one.ctypes, flat[roff:].ctypes, iv[2:].ctypes, flat[boff:].ctypes, iv[2:].ctypes,
    )  # fmt: skip


@njit(cache=True)
def trtri_upper(flat, off, n, ld):
    """The upper triangle of the block, a unit upper ``U`` (diagonal not read), becomes
    ``U^{-1}`` (its diagonal is left as it was). Returns LAPACK's ``info``."""
    c = _chars(_L, _U)
    iv = _ints(n, ld, 0)
    _dtrtri(c[0:].ctypes, c[1:].ctypes, iv[0:].ctypes, flat[off:].ctypes, iv[1:].ctypes,
            iv[2:].ctypes)  # fmt: skip
    return iv[2]


@njit(cache=True)
def lauum_upper(flat, off, n, ld):
    """The upper triangle of the block, an upper triangular ``Y``, becomes that of ``Y Y^T``."""
    c = _chars(_L)
    iv = _ints(n, ld, 0)
    _dlauum(c[0:].ctypes, iv[0:].ctypes, flat[off:].ctypes, iv[1:].ctypes, iv[2:].ctypes)
    return iv[2]


@njit(cache=True)
def syrk_upper(flat, woff, k, n, coff, ld):
    """Upper triangle of ``C := C - W^T W`` (``W``: ``k x n``, ``C``: ``n x n``, rows ``ld``)."""
    c = _chars(_L, _N)
    iv = _ints(n, k, ld)
    ab = _dbls(-1.0, 1.0)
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
    c = _chars(_L, _L)
    iv = _ints(n, k, ld, n, ldc)
    ab = _dbls(-1.0, 0.0)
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
    c = _chars(_L, _T)
    iv = _ints(k, n, ldb, n, ldc)
    ab = _dbls(-0.5, 1.0)
    _dsyr2k(
        c[0:].ctypes, c[1:].ctypes, iv[0:].ctypes, iv[1:].ctypes, ab[0:].ctypes,
        B[boff:].ctypes, iv[2:].ctypes, M.ctypes, iv[3:].ctypes, ab[1:].ctypes,
        C[coff:].ctypes, iv[4:].ctypes,
    )  # fmt: skip
