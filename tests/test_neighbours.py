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


def _tree_answer(index, points, k):
    """The tree's own answer, bypassing the points kept between queries."""
    sq, cand = index._tree.query(np.ascontiguousarray(points), k=k, sqr_dists=True)
    return sq.reshape(-1, k), index._order.take(cand.reshape(-1, k))


@pytest.mark.parametrize("d", [7, 10])
def test_successive_queries_are_answered_from_kept_points_to_the_bit(d):
    rng = np.random.default_rng(d)
    data = rng.normal(size=(20_000, d))
    index = NeighbourIndex(d)
    index.add(data)
    x = rng.normal(size=d)
    for _ in range(400):  # one point at a time, each near the last: a control loop
        x = x + rng.normal(scale=0.01, size=d)
        got = index.query(x[None], 40)
        want = _tree_answer(index, x[None], 40)
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert index.rows_reused > 0.8 * index.rows_asked
    index.rows_asked = index.rows_reused = 0
    X, active = rng.normal(size=(120, d)), np.arange(120)
    for _ in range(60):  # a batched loop whose rows drift and leave one by one, the others in order
        X = X + rng.normal(scale=0.01, size=X.shape)
        active = active[rng.random(active.size) > 0.03]
        got = index.query(X[active], 40)
        want = _tree_answer(index, X[active], 40)
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert index.rows_reused > 0.7 * index.rows_asked


def test_unrelated_queries_keep_nothing_and_stay_exact():
    rng = np.random.default_rng(1)
    data = rng.normal(size=(5000, 6))
    index = NeighbourIndex(6)
    index.add(data)
    for n in (1, 1, 50, 50, 1):
        points = rng.normal(size=(n, 6))
        got = index.query(points, 20)
        want = brute_force_kneighbors(points, data, 20)
        np.testing.assert_allclose(got[0], want[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(got[1], want[1])
    assert index.rows_reused == 0 and index._near.kept is None  # far from each other: nothing worth keeping


def test_kept_points_are_forgotten_when_the_tree_is_rebuilt():
    rng = np.random.default_rng(2)
    data = rng.normal(size=(3000, 4))
    index = NeighbourIndex(4, min_tail=10, rebuild_fraction=0.01)
    index.add(data[:2000])
    x = np.zeros(4)
    for step in range(40):
        x = x + 0.005
        if step == 20:  # new points right where the queries are, then a rebuild
            index.add(np.vstack([x + rng.normal(scale=0.01, size=(1000, 4))]))
        stored = index.points
        got = index.query(x[None], 10)
        want = brute_force_kneighbors(x[None], stored, 10)
        np.testing.assert_allclose(got[0], want[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(got[1], want[1])
