import numpy as np
import pytest

from asmm.memory.neighbours import NeighbourIndex, brute_force_kneighbors


@pytest.mark.parametrize("seed", range(3))
def test_index_matches_brute_force_while_growing(seed):
    rng = np.random.default_rng(seed)
    index = NeighbourIndex(5, min_tail=50, rebuild_fraction=0.2)
    data = rng.normal(size=(3000, 5))
    for start in range(0, 3000, 400):
        index.add(data[start : start + 400])
        queries = rng.normal(size=(60, 5))
        k = 17
        sq, idx = index.query(queries, k)
        ref_sq, ref_idx = brute_force_kneighbors(queries, data[: start + 400], k)
        np.testing.assert_allclose(sq, ref_sq, rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(idx, ref_idx)


def test_duplicated_points_give_exact_distances():
    data = np.repeat(np.eye(4), 200, axis=0)  # many exact ties
    index = NeighbourIndex(4)
    index.add(data)
    sq, idx = index.query(np.eye(4)[:2] + 1e-3, 40)
    ref_sq, _ = brute_force_kneighbors(np.eye(4)[:2] + 1e-3, data, 40)
    np.testing.assert_allclose(sq, ref_sq, atol=1e-12)
    assert np.all(idx[0] < 200) and np.all((idx[1] >= 200) & (idx[1] < 400))
