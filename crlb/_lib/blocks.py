"""Checks on stacks of symmetric 2 x 2 blocks, shared by the scaling laws and the design tool."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: Per-agent blocks whose smallest eigenvalue is at least this fraction of the largest block
#: eigenvalue count as well conditioned (the scaled eigendecomposition of the law's pencil is
#: then accurate; below it the Cholesky route is taken).
SCALED_MIN_RATIO = 1e-4


def well_conditioned(blocks: NDArray[np.float64], min_ratio: float = SCALED_MIN_RATIO) -> bool:
    """Every (N, 2, 2) block positive definite, within ``min_ratio`` of the largest eigenvalue.

    The eigenvalues come in closed form (mean +- half-difference), so the check is
    vectorized over blocks.

    Examples
    --------
    >>> import numpy as np
    >>> well_conditioned(np.array([np.eye(2), 2 * np.eye(2)]))
    True
    >>> well_conditioned(np.array([np.eye(2), np.diag([1.0, 0.0])]))
    False
    """
    if not np.all(np.isfinite(blocks)) or blocks.shape[0] == 0:
        return False
    a, b, c = blocks[:, 0, 0], 0.5 * (blocks[:, 0, 1] + blocks[:, 1, 0]), blocks[:, 1, 1]
    half = np.hypot(0.5 * (a - c), b)
    lo, hi = 0.5 * (a + c) - half, 0.5 * (a + c) + half
    top = float(hi.max())
    return top > 0 and float(lo.min()) >= min_ratio * top
