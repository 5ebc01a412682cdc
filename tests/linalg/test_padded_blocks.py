"""Blocks of different widths (``-1`` padding) in the selected and the dense inversion."""

import numpy as np
import pytest
import scipy.sparse as sp

from crlb.errors import InvalidParameterError
from crlb.linalg import dense_inverse_blocks, inverse_diagonal_blocks


def _chain(n: int, rng) -> np.ndarray:
    """A sparse SPD matrix: a banded random Gram matrix plus a diagonal."""
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(i, min(n, i + 3)):
            A[i, j] = A[j, i] = rng.normal()
    return A @ A.T + 0.5 * np.eye(n)


def _padded_blocks(n: int, rng) -> np.ndarray:
    """Blocks of width 1..3 over a permutation of some of the indices, padded with -1."""
    perm = rng.permutation(n)
    rows, i = [], 0
    while i < n - 2:
        w = int(rng.integers(1, 4))
        row = list(perm[i : i + w])
        pad = [-1] * (3 - len(row))
        rows.append(pad + row if rng.random() < 0.3 else row + pad)  # padding on either side
        i += w
    return np.array(rows, dtype=np.int64)


@pytest.mark.parametrize("method", ["sparse", "dense"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_padded_blocks_equal_the_inverse(method, seed):
    rng = np.random.default_rng(seed)
    F = _chain(90, rng)
    b = _padded_blocks(90, rng)
    Finv = np.linalg.inv(F)
    for cov, ok in (
        inverse_diagonal_blocks(sp.csr_array(F), b, method=method),
        dense_inverse_blocks(F, b),
    ):
        assert ok.all()
        for r, row in enumerate(b):
            v = row >= 0
            idx = row[v]
            # round-off of an inverse with condition number ~1e3 (entries O(1))
            np.testing.assert_allclose(cov[r][np.ix_(v, v)], Finv[np.ix_(idx, idx)], atol=1e-10)
            assert np.all(cov[r][~v, :] == 0) and np.all(cov[r][:, ~v] == 0)


def test_padded_singular_block_is_not_identifiable():
    # dofs 0, 1 free of each other; dof 2 has no information: its block is not identifiable
    F = np.diag([2.0, 4.0, 0.0])
    b = np.array([[0, -1], [1, 2]])
    for cov, ok in (inverse_diagonal_blocks(sp.csr_array(F), b), dense_inverse_blocks(F, b)):
        assert ok.tolist() == [True, False]
        assert cov[0, 0, 0] == pytest.approx(0.5, rel=1e-15)  # 1/2 up to one rounding


def test_uniform_blocks_unchanged():
    rng = np.random.default_rng(5)
    F = _chain(40, rng)
    b = np.arange(40).reshape(20, 2)
    cov, _ = inverse_diagonal_blocks(sp.csr_array(F), b, method="sparse")
    Finv = np.linalg.inv(F)
    np.testing.assert_allclose(cov[3], Finv[6:8, 6:8], atol=1e-10)


def test_bad_padding():
    F = sp.eye(3, format="csr")
    with pytest.raises(InvalidParameterError, match="only padding"):
        inverse_diagonal_blocks(F, np.array([[0, 1], [-1, -1]]))
    with pytest.raises(InvalidParameterError, match="outside"):
        inverse_diagonal_blocks(F, np.array([[0, -2]]))
    with pytest.raises(InvalidParameterError, match="more than once"):
        inverse_diagonal_blocks(F, np.array([[0, -1], [0, 1]]))
