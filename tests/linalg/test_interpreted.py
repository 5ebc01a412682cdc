"""Small problems run the ordering and symbolic kernels interpreted: same code, same result.

:func:`crlb.linalg._symbolic.kernels` hands out the plain-Python twins of the
numba kernels (:func:`crlb._lib.jit.plain_python`) for problems of at most
``INTERPRET_MAX`` blocks. The two routes run the same integer code, so the
orderings, the symbolic structures and the bounds must agree exactly (no
tolerance): any difference would be a numba-versus-Python semantics bug.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial import cKDTree

import crlb.linalg._symbolic as symbolic
from crlb._lib.jit import numba_kernels, plain_python
from crlb.linalg import _multifrontal, _ordering, _selinv
from crlb.linalg._selinv import _inverse_diagonal_blocks

from .test_selinv import _graph, agent_blocks, fisher_from_links, random_geometric_fisher

MODULES = (_ordering, symbolic, _multifrontal, _selinv)


def _graphs():
    rng = np.random.default_rng(4)
    two_parts = sp.block_diag([np.ones((5, 5)), sp.identity(3), np.ones((40, 40))], format="csr")
    return [
        sp.csr_array((7, 7)),  # no edges
        sp.csr_array(two_parts),  # components, isolated vertices, cliques
        _graph(*random_geometric_fisher(300, 2, rng=2)[:2]),
        _graph(*random_geometric_fisher(200, 3, degree=11.0, rng=rng)[:2]),  # both cuts tried
    ]


@pytest.mark.parametrize("G", _graphs(), ids=["edgeless", "components", "2-D", "3-D"])
def test_interpreted_ordering_and_structure_equal_compiled(G):
    plain, compiled = plain_python(*MODULES), numba_kernels(*MODULES)
    ptr, idx = G.indptr.astype(np.int64), G.indices.astype(np.int64)
    n = G.shape[0]
    order = plain._nested_dissection(n, ptr, idx, 4)
    np.testing.assert_array_equal(order, compiled._nested_dissection(n, ptr, idx, 4))
    args = _ordering._prepare(ptr, idx, order)
    parent = plain._etree(*args)
    np.testing.assert_array_equal(parent, compiled._etree(*args))
    np.testing.assert_array_equal(plain._postorder(parent), compiled._postorder(parent))
    np.testing.assert_array_equal(
        plain._column_counts(*args, parent), compiled._column_counts(*args, parent)
    )


def _both_routes(monkeypatch, F, blocks):
    """(cov, ok) with every kernel interpreted, then with every kernel compiled."""
    out = []
    for limit in (10**9, -1):
        monkeypatch.setattr(symbolic, "INTERPRET_MAX", limit)
        cov, ok, sym = _inverse_diagonal_blocks(F, blocks, method="sparse")
        out.append((cov, ok, sym))
    return out


def test_bounds_equal_on_both_routes(monkeypatch):
    """A singular network (an anchor-free cluster, an isolated agent, a single link):
    symbolic structure, blocks and identifiability bit for bit the same."""
    rng = np.random.default_rng(7)
    P = rng.random((120, 2))
    P[100:] += 3.0  # agents 100.. form a cluster without anchors
    links = cKDTree(P).query_pairs(0.18, output_type="ndarray")
    links = links[(links != 50).all(axis=1)]  # agent 50: no link at all
    anchors = [(int(k), rng.normal(size=2)) for k in range(0, 100, 6) for _ in range(2)]
    F = fisher_from_links(P, links, anchors)
    blocks = agent_blocks(120, 2)
    (c1, ok1, s1), (c2, ok2, s2) = _both_routes(monkeypatch, F, blocks)
    assert s1.kernels is not s2.kernels
    for name in ("dof_order", "sn_fc", "sn_ns", "sn_rows", "sn_parent", "uoff", "loff"):
        np.testing.assert_array_equal(getattr(s1, name), getattr(s2, name))
    np.testing.assert_array_equal(c1, c2)
    np.testing.assert_array_equal(ok1, ok2)
    assert not ok1[100:].any() and not ok1[50] and ok1[:100].sum() > 90  # singular F


def test_small_problems_are_interpreted_large_compiled():
    assert symbolic.kernels(symbolic.INTERPRET_MAX) is plain_python(*MODULES)
    assert symbolic.kernels(symbolic.INTERPRET_MAX + 1) is numba_kernels(*MODULES)
    # the factorization is compiled in both: its twin exists but is never handed out
    assert symbolic.kernels(1)._factorize is not _multifrontal._factorize
