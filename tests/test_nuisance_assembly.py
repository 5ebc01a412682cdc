"""The sparse joint Fisher matrix (clock columns, priors) against the dense one, entry by entry."""

import numpy as np
import pytest
import scipy.sparse as sp

from crlb import Gaussian
from crlb.network import extract_links
from crlb.nuisance import _add_prior, _prior_entries, links_joint_fisher
from tests.test_nuisance import _mixed_network


def _only(G, keep: str):
    """``G`` with only its clocks (``"clocks"``) or only its priors (``"priors"``)."""
    H = G.copy()
    for _, data in H.nodes(data=True):
        if keep == "clocks":
            data.pop("pos_sigma", None)
            data.pop("prior_sigma", None)
    if keep == "priors":
        for *_, data in H.edges(data=True):
            data.pop("modality", None)
    return H


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("keep", ["both", "clocks", "priors"])
def test_sparse_joint_matrix_equals_the_dense_one(seed, keep):
    G = _mixed_network(seed, n_agents=30, n_anchors=10)
    G = G if keep == "both" else _only(G, keep)
    links = extract_links(G, nuisance=True)
    dense, layout = links_joint_fisher(links, Gaussian(0.2))
    S, layout_s = links_joint_fisher(links, Gaussian(0.2), sparse=True)
    assert isinstance(S, sp.csr_array) and S.shape == dense.shape
    assert S.has_canonical_format  # sorted, no repeated entries: what the selected inversion reads
    # the same terms, summed in another order
    np.testing.assert_allclose(S.toarray(), dense, rtol=1e-14, atol=1e-14 * np.abs(dense).max())
    np.testing.assert_array_equal(layout_s.clock_index, layout.clock_index)


def test_prior_outside_the_pattern_falls_back_to_a_sparse_sum():
    F = sp.csr_array(np.array([[2.0, 0.0], [0.0, 0.0]]))
    F.eliminate_zeros()  # the (1, 1) entry is not stored
    prior = np.array([[[1.0]], [[3.0]]])  # d = 1, two nodes
    out = _add_prior(F, prior)
    np.testing.assert_array_equal(out.toarray(), [[3.0, 0.0], [0.0, 3.0]])
    r, c, v = _prior_entries(prior, 2)
    assert r.tolist() == c.tolist() == [0, 1] and v.tolist() == [1.0, 3.0]
