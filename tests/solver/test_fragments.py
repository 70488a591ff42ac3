"""Fragments (solver/fragments.py): the bonded components against scipy's, and by hand."""

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from solver.fragments import bonded_components


def same_partition(a, b) -> bool:
    pairs = set(zip(a.tolist(), b.tolist(), strict=True))
    return len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


def test_a_chain_holds_until_a_link_fails():
    x = np.array([0.0, 0.9, 1.8, 2.7, 10.0])  # links of 0.9 < 1: one chain, one far away
    y = np.zeros(5)
    intact = np.ones(5, dtype=bool)
    assert bonded_components(x, y, intact, 1.0).tolist() == [0, 0, 0, 0, 1]
    intact[2] = False  # the middle link failed: it bonds to nothing
    assert bonded_components(x, y, intact, 1.0).tolist() == [0, 0, 1, 2, 3]


def test_components_agree_with_scipy_on_random_sets():
    rng = np.random.default_rng(7)
    for trial in range(12):
        n = int(rng.integers(2, 2000))
        x = rng.uniform(0.0, rng.choice([0.05, 0.2, 1.0]), n)
        y = rng.uniform(0.0, 0.1, n)
        if trial % 3 == 0:
            x[:5] += 1e3  # far outside any box: hashed cells, no grid over the extent
        intact = rng.uniform(size=n) > 0.2
        radius = 0.01
        label = bonded_components(x, y, intact, radius)
        pairs = cKDTree(np.column_stack((x, y))).query_pairs(radius, output_type="ndarray")
        pairs = pairs[intact[pairs[:, 0]] & intact[pairs[:, 1]]]
        links = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        _, ref = connected_components(links, directed=False)
        assert same_partition(label, ref), trial
        assert label.min() == 0 and label.max() == len(set(ref.tolist())) - 1
