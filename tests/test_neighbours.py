import numpy as np
import pytest

import asmm.memory.neighbours as neighbours
from asmm.memory.neighbours import NeighbourIndex, brute_force_kneighbors

#: The kept-point search in C where it was built, and its numpy version (which every machine has).
SEARCHES = ["c", "numpy"] if neighbours._kept_knn_c is not None else ["numpy"]


@pytest.fixture(params=SEARCHES)
def search(request, monkeypatch):
    if request.param == "numpy":
        monkeypatch.setattr(neighbours, "_kept_knn_c", None)
    return request.param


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
    return index._tree_knn(np.ascontiguousarray(points), k)


def _query_is_the_trees(index, points, k):
    """Query ``index`` (keeping what it keeps) and check the answer is the tree's own, to the bit."""
    got, want = index.query(points, k), _tree_answer(index, points, k)
    return np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


@pytest.mark.parametrize("d", [7, 10])
def test_successive_queries_are_answered_from_kept_points_to_the_bit(d, search):
    rng = np.random.default_rng(d)
    data = rng.normal(size=(20_000, d))
    index = NeighbourIndex(d)
    index.add(data)
    x = rng.normal(size=d)
    for _ in range(400):  # one point at a time, each near the last: a control loop
        x = x + rng.normal(scale=0.01, size=d)
        assert _query_is_the_trees(index, x[None], 40)
    assert index.rows_reused > 0.8 * index.rows_asked
    index.rows_asked = index.rows_reused = 0
    X, active = rng.normal(size=(120, d)), np.arange(120)
    for _ in range(60):  # a batched loop whose rows drift and leave one by one, the others in order
        X = X + rng.normal(scale=0.01, size=X.shape)
        active = active[rng.random(active.size) > 0.03]
        assert _query_is_the_trees(index, X[active], 40)
    assert index.rows_reused > 0.7 * index.rows_asked


def test_unrelated_and_empty_queries_keep_nothing_and_stay_exact(search):
    rng = np.random.default_rng(1)
    data = rng.normal(size=(5000, 6))
    index = NeighbourIndex(6)
    index.add(data)
    for n in (1, 1, 50, 0, 50, 0, 1):  # an empty query keeps nothing, and the next one is answered
        points = rng.normal(size=(n, 6))
        got = index.query(points, 20)
        assert got[0].shape == got[1].shape == (n, 20)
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


def test_the_c_and_numpy_searches_of_kept_points_agree_to_the_bit():
    if neighbours._kept_knn_c is None:
        pytest.skip("asmm.memory._kept was not built (no C compiler at install): only the numpy search exists here")
    rng = np.random.default_rng(4)
    data = rng.normal(size=(6000, 10))
    index = NeighbourIndex(10)
    index.add(data)
    centres = rng.normal(size=(30, 10))
    index.query(centres, 20)
    index.query(centres + 1e-4, 20)  # now each row keeps 80 points about its centre
    near = index._near
    assert near.kept is not None
    points = np.ascontiguousarray(near.last[::-1] + rng.normal(scale=0.05, size=near.last.shape))
    j = np.ascontiguousarray(rng.integers(0, 30, size=30))
    answers = []
    for compiled in (True, False):
        sq, ix = np.full((30, 20), -1.0), np.full((30, 20), -1, dtype=np.intp)
        hit = neighbours._from_kept(near, j, points, 20, sq, ix, compiled=compiled)
        answers.append((hit, sq[hit], ix[hit]))
    (hit_c, sq_c, ix_c), (hit_np, sq_np, ix_np) = answers
    assert 0 < hit_c.sum() < 30  # some rows answered, some left to the tree
    assert np.array_equal(hit_c, hit_np) and np.array_equal(sq_c, sq_np) and np.array_equal(ix_c, ix_np)
    want = _tree_answer(index, points[hit_c], 20)
    assert np.array_equal(sq_c, want[0]) and np.array_equal(ix_c, want[1])


def test_a_steady_motion_keeps_points_ahead_of_it_and_stays_exact(search):
    rng = np.random.default_rng(5)
    data = rng.normal(size=(20_000, 8))
    index = NeighbourIndex(8)
    index.add(data)
    start, velocity = rng.normal(size=8), rng.normal(size=8) * 0.004
    ahead = 0
    for step in range(300):  # one point, then a batch of rows, moving steadily
        x = start + step * velocity
        points = x[None] if step < 150 else x + np.linspace(-0.5, 0.5, 12)[:, None]
        assert _query_is_the_trees(index, points, 30)
        near = index._near
        ahead += near.kept is not None and bool(np.any(near.centres != near.last))
    assert ahead > 0  # some kept sets were centred ahead of their rows
    assert index.rows_reused > 0.8 * index.rows_asked


def test_the_c_search_refuses_buffers_of_the_wrong_size():
    if neighbours._kept_knn_c is None:
        pytest.skip("asmm.memory._kept was not built (no C compiler at install): only the numpy search exists here")
    p, d, m, n, k = 2, 3, 8, 4, 5
    good = dict(kept=np.zeros((p, d, m)), rows=np.zeros((p, m), dtype=np.intp), centres=np.zeros((p, d)),
                radius=np.ones(p), j=np.zeros(n, dtype=np.intp), points=np.zeros((n, d)))
    out = dict(out_sq=np.empty((n, k)), out_ix=np.empty((n, k), dtype=np.intp), hit=np.empty(n, dtype=bool))

    def call(**change):
        a = {**good, **out, **change}
        return neighbours._kept_knn_c(a["kept"], a["rows"], a["centres"], a["radius"], a["j"], a["points"], p, d, m, n,
                                      k, 0.0, 0.0, a["out_sq"], a["out_ix"], a["hit"])

    assert call() == n  # every row at its centre, radius 1: all answered
    for name, bad in (("kept", np.zeros((p, d, m - 1))), ("rows", np.zeros((p, m), dtype=np.int32)),
                      ("points", np.zeros((n + 1, d))), ("out_sq", np.empty((n, k - 1)))):
        with pytest.raises(ValueError, match=name):
            call(**{name: bad})
    with pytest.raises(ValueError, match="contiguous"):
        call(out_sq=np.empty((n, k))[::-1])
    with pytest.raises(BufferError, match="not writable"):
        call(hit=np.empty(n, dtype=bool).tobytes())
    with pytest.raises(ValueError, match="1 <= k <= m"):
        neighbours._kept_knn_c(*good.values(), p, d, m, n, m + 1, 0.0, 0.0, *out.values())
    with pytest.raises(ValueError, match="rows must be an array of intp"):
        call(rows=np.zeros((p, m)))  # float64 of the right size in bytes
    with pytest.raises(ValueError, match="kept must be an array of float64"):
        call(kept=np.zeros((p, d, m), dtype=np.int64))
    empty = np.zeros(0)  # sizes whose products overflow: refused, never read
    with pytest.raises(ValueError, match="kept must hold"):
        neighbours._kept_knn_c(empty, np.zeros(0, np.intp), empty, empty, np.array([10**6], np.intp), np.zeros((1, 1)),
                               2**61, 1, 2, 1, 1, 0.0, 0.0, np.empty((1, 1)), np.empty((1, 1), np.intp), np.empty(1, bool))


def test_points_a_subnormal_distance_apart_are_asked_of_the_tree(search):
    rng = np.random.default_rng(2)
    scale = 1e-161  # squared distances about 1e-322: subnormal, rounded by more than any relative margin
    index = NeighbourIndex(2)
    index.add(rng.integers(-2, 3, size=(200, 2)).astype(float) * scale)
    index.rebuild()
    x, v = rng.normal(size=2) * scale, rng.normal(size=2) * scale * 0.05
    for step in range(6):
        point = (x + step * v)[None]
        assert _query_is_the_trees(index, point, 1)


def test_points_not_yet_in_the_tree_are_found_exactly_far_from_the_origin():
    rng = np.random.default_rng(0)
    data = 1e8 + rng.normal(size=(1100, 3)) * 1e-3  # |a|^2 + |b|^2 - 2 a.b alone would cancel every digit
    index = NeighbourIndex(3)
    index.add(data[:1000])
    index.rebuild()
    index.add(data[1000:])  # a tail, searched by brute force
    assert index._n_indexed == 1000 and len(index) == 1100
    points = data[1000:1010] + 1e-5
    sq, ix = index.query(points, 3)
    want_sq, want_ix = brute_force_kneighbors(points, data, 3)
    np.testing.assert_array_equal(ix, want_ix)
    np.testing.assert_allclose(sq, want_sq, rtol=1e-12)
    index.rebuild()  # and the same distances, to the bit, once the tree holds them
    assert np.array_equal(index.query(points, 3)[0], sq)
