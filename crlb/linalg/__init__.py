"""The linear algebra of the bounds: one singularity rule, selected inversion, recursions.

:func:`dense_inverse_blocks` and :func:`inverse_diagonal_blocks` give the
per-agent blocks of ``F^{-1}`` of a dense or sparse Fisher matrix without
forming the inverse (the sparse one by nested dissection, a supernodal
``LDL^T`` and Takahashi's selected inversion, compiled with numba);
:func:`filtered_information`, :func:`smoothed_information` and
:func:`marginal_covariances` are the information recursions of a block
tridiagonal ``F`` (the mobile bound). The orderings (:func:`nested_dissection`,
:func:`elimination_tree`, ...) are public for users who study fill.

One rule decides, in every path, what a possibly singular ``F`` localizes
(:mod:`crlb.linalg._singular`): after scaling ``F`` to unit diagonal,
coordinate ``k`` is identifiable iff ``F_kk [F^{-1}]_kk <= 1/rtol`` (its
information once the other coordinates are eliminated is at least ``rtol``
times its own diagonal), ``rtol`` in ``(0, 1)``, default
:data:`DEFAULT_RTOL` = 1e-10; a coordinate moved by a null vector of ``F``
never is. :func:`identifiable`, :func:`uncertain_pivots` and
:func:`check_rtol` are that rule's parts, for the compiled kernels of
:mod:`crlb.scaling` and :mod:`crlb.design` that apply it themselves.
"""

from typing import TYPE_CHECKING

from crlb._lib.jit import announce_compilation
from crlb._lib.lazy import lazy_attributes

from ._blocktridiag import (
    as_coupling,
    as_information_blocks,
    block_tridiagonal_matrix,
    check_psd_blocks,
    filtered_information,
    information_eigh,
    marginal_covariances,
    smoothed_information,
)
from ._singular import (
    CERT,
    DEFAULT_RTOL,
    EPS,
    NOISE_C,
    NULL_TOL,
    check_rtol,
    dense_inverse,
    dense_inverse_blocks,
    identifiable,
    nullity,
    uncertain_pivots,
)

if TYPE_CHECKING:
    from ._ordering import (
        cholesky_nnz,
        column_counts,
        elimination_tree,
        nested_dissection,
        postorder,
    )
    from ._selinv import inverse_diagonal_blocks

__all__ = [
    "CERT",
    "DEFAULT_RTOL",
    "EPS",
    "NOISE_C",
    "NULL_TOL",
    "as_coupling",
    "as_information_blocks",
    "block_tridiagonal_matrix",
    "check_psd_blocks",
    "check_rtol",
    "cholesky_nnz",
    "column_counts",
    "dense_inverse",
    "dense_inverse_blocks",
    "elimination_tree",
    "filtered_information",
    "identifiable",
    "information_eigh",
    "inverse_diagonal_blocks",
    "marginal_covariances",
    "nested_dissection",
    "nullity",
    "postorder",
    "smoothed_information",
    "uncertain_pivots",
]

# the numba modules load on first use, so that `import crlb` stays light
_ORDERING = ("cholesky_nnz", "column_counts", "elimination_tree", "nested_dissection", "postorder")
__getattr__, __dir__ = lazy_attributes(
    __name__,
    {**dict.fromkeys(_ORDERING, "._ordering"), "inverse_diagonal_blocks": "._selinv"},
    globals(),
    on_load=lambda _: announce_compilation(
        __name__, "the sparse kernels", seconds="10 s, 20 s above 500 agents"
    ),
)
