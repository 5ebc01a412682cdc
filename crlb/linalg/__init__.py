"""The linear algebra of the bounds: selected inversion and block-tridiagonal recursions.

:func:`inverse_diagonal_blocks` gives the per-agent blocks of ``F^{-1}`` of a
sparse Fisher matrix without forming the inverse (nested dissection, a
supernodal LDL^T and Takahashi's selected inversion, compiled with numba);
:func:`filtered_information`, :func:`smoothed_information` and
:func:`marginal_covariances` are the information recursions of a block
tridiagonal ``F`` (the mobile bound). The orderings (:func:`nested_dissection`,
:func:`elimination_tree`, ...) are public for users who study fill.
"""

from typing import TYPE_CHECKING

from crlb._lib.lazy import lazy_attributes

from ._blocktridiag import (
    block_tridiagonal_matrix,
    filtered_information,
    marginal_covariances,
    smoothed_information,
)

if TYPE_CHECKING:
    from ._ordering import (
        cholesky_nnz,
        column_counts,
        elimination_tree,
        nested_dissection,
        postorder,
    )
    from ._selinv import NULL_TOL, inverse_diagonal_blocks

__all__ = [
    "NULL_TOL",
    "block_tridiagonal_matrix",
    "cholesky_nnz",
    "column_counts",
    "elimination_tree",
    "filtered_information",
    "inverse_diagonal_blocks",
    "marginal_covariances",
    "nested_dissection",
    "postorder",
    "smoothed_information",
]

# the numba modules load on first use, so that `import crlb` stays light
_ordering = ("cholesky_nnz", "column_counts", "elimination_tree", "nested_dissection", "postorder")
__getattr__, __dir__ = lazy_attributes(
    __name__,
    {
        **dict.fromkeys(_ordering, "._ordering"),
        "NULL_TOL": "._selinv",
        "inverse_diagonal_blocks": "._selinv",
    },
    globals(),
)
