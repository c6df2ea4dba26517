import numpy as np
import pytest
from sklearn.utils.estimator_checks import check_estimator

from asmm.memory import GRNNRegressor, nadaraya_watson


def brute_force_grnn(X, Y, queries, k, weights, bandwidth):
    """Equations 3-4 written out with plain numpy, for reference."""
    out = []
    for x in queries:
        d2 = ((X - x) ** 2 * weights).sum(axis=1)
        nearest = np.argsort(d2, kind="stable")[:k]
        s = bandwidth**2 * d2[nearest].max()
        kern = np.exp(-d2[nearest] / s)
        out.append((kern[:, None] * Y[nearest]).sum(0) / kern.sum())
    return np.array(out)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("k", [1, 5, 40])
def test_matches_brute_force(seed, k):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, size=(700, 6))
    Y = rng.normal(size=(700, 3))
    w = rng.uniform(0.2, 3.0, size=6)
    model = GRNNRegressor(n_neighbors=k, feature_weights=w, bandwidth=0.7).fit(X, Y)
    Q = rng.uniform(-1, 1, size=(50, 6))
    if k == 1:  # a single neighbour has weight 1
        expected = Y[np.argmin((((X[None] - Q[:, None]) ** 2) * w).sum(-1), axis=1)]
    else:
        expected = brute_force_grnn(X, Y, Q, k, w, 0.7)
    np.testing.assert_allclose(model.predict(Q), expected, rtol=1e-9, atol=1e-12)


def test_partial_fit_equals_fit():
    rng = np.random.default_rng(4)
    X, Y = rng.normal(size=(2000, 4)), rng.normal(size=(2000, 2))
    whole = GRNNRegressor(n_neighbors=30).fit(X, Y)
    grown = GRNNRegressor(n_neighbors=30)
    for start in range(0, 2000, 137):
        grown.partial_fit(X[start : start + 137], Y[start : start + 137])
    Q = rng.normal(size=(100, 4))
    np.testing.assert_allclose(grown.predict(Q), whole.predict(Q), rtol=1e-12)
    assert grown.n_samples_fit_ == 2000


def test_far_queries_stay_finite():
    """Where every plain kernel weight would underflow, the shifted form still answers."""
    rng = np.random.default_rng(0)
    X, y = rng.normal(size=(300, 3)), rng.normal(size=300)
    model = GRNNRegressor(n_neighbors=40, bandwidth=0.01).fit(X, y)
    far = np.full((1, 3), 1e6)
    assert np.exp(-((X - far) ** 2).sum(1).min() / 1e-3) == 0.0  # a fixed scale would underflow
    pred = model.predict(far)
    assert np.isfinite(pred).all()
    assert y.min() <= pred[0] <= y.max()


def test_the_kernel_of_one_point_is_the_kernel_of_a_batch_to_the_bit():
    rng = np.random.default_rng(3)
    sq = np.sort(rng.uniform(0, 2, size=(50, 40)), axis=1)
    y = rng.normal(size=(50, 40, 3))
    for h in (0.5, np.float32(0.7), 2):  # a float32 or int bandwidth is promoted as in a batch
        for d2 in (sq, sq.astype(np.float32)):
            batch = nadaraya_watson(d2, y, h)
            for i in range(50):
                assert np.array_equal(nadaraya_watson(d2[i : i + 1], y[i : i + 1], h), batch[i : i + 1])


def test_kernel_weights_are_bounded():
    d2 = np.array([[1e300, 2e300]])
    out = nadaraya_watson(d2 / 1e10, np.array([[[1.0], [3.0]]]), 0.5)
    assert np.isfinite(out).all() and 1.0 <= out[0, 0] <= 3.0


def test_sklearn_estimator_checks():
    check_estimator(GRNNRegressor())


def test_bad_hyperparameters_and_input():
    X = np.zeros((50, 2))
    with pytest.raises(ValueError, match="n_neighbors must be an integer >= 1"):
        GRNNRegressor(n_neighbors=0).fit(X, np.zeros(50))
    with pytest.raises(ValueError, match=r"feature_weights must have shape \(2,\)"):
        GRNNRegressor(feature_weights=[1, 2, 3]).fit(X, np.zeros(50))
    model = GRNNRegressor().fit(np.random.default_rng(0).normal(size=(50, 2)), np.zeros(50))
    with pytest.raises(ValueError, match="NaN"):
        model.predict([[np.nan, 0.0]])
    with pytest.raises(ValueError, match="features"):
        model.predict([[0.0, 0.0, 0.0]])


def test_rows_that_skip_the_checks_are_the_rows_the_checks_would_pass_unchanged():
    rng = np.random.default_rng(5)
    model = GRNNRegressor(n_neighbors=3).fit(rng.normal(size=(20, 2)), rng.normal(size=20))
    x, y = rng.normal(size=(1, 2)), rng.normal(size=1)
    assert model._check_X(x) is x and model._fast_rows(x, y)
    for bad in (x.astype(np.float32), x[0], x[:0], np.zeros((1, 3)), np.array([[np.inf, 0.0]]), x.tolist()):
        assert not model._fast_rows(bad, y)  # queries of these go through scikit-learn's checks as well
    converted = model._check_X(x.astype(np.float32))
    assert converted.dtype == np.float64 and np.array_equal(converted, x.astype(np.float32))
    assert not model._fast_rows(x, y[:, None]) and not model._fast_rows(x, np.array([np.nan]))
    assert not model._fast_rows(x, np.zeros(2)) and not model._fast_rows(x, y.astype(np.float32))
    with pytest.raises(TypeError, match="at least 1 dimension"):  # scikit-learn's message, not an IndexError
        model.partial_fit(x, np.array(3.0))
    with pytest.raises(ValueError, match="inconsistent numbers of samples"):
        model.partial_fit(x, np.zeros(2))
    with pytest.raises(ValueError, match="infinity"):
        model.partial_fit(np.array([[np.inf, 0.0]]), y)
    assert model.partial_fit(x, y).n_samples_fit_ == 21


def test_public_as_asmm_grnnregressor():
    import asmm

    assert asmm.GRNNRegressor is GRNNRegressor
    assert {"GRNNRegressor", "Character", "Scheduler"} <= set(asmm.__all__)


def test_remove_forgets_samples_like_a_fit_without_them():
    rng = np.random.default_rng(7)
    X, Y = rng.normal(size=(1500, 5)), rng.normal(size=(1500, 2))
    Q = rng.normal(size=(60, 5))
    for n_gone in (10, 200):  # masked only, then compacted (more than FORGET_BUFFER)
        model = GRNNRegressor(n_neighbors=25).fit(X, Y)
        gone = rng.choice(1500, size=n_gone, replace=False)
        assert model.remove(gone) == n_gone
        keep = np.setdiff1d(np.arange(1500), gone)
        reference = GRNNRegressor(n_neighbors=25).fit(X[keep], Y[keep])
        assert model.n_samples_fit_ == keep.size
        np.testing.assert_allclose(model.predict(Q), reference.predict(Q), rtol=1e-10)
        Xs, Ys = model.stored_samples()
        np.testing.assert_array_equal(Xs, X[keep])
        np.testing.assert_array_equal(Ys, Y[keep])


def test_remove_then_partial_fit_and_bad_rows():
    rng = np.random.default_rng(8)
    X, y = rng.normal(size=(300, 3)), rng.normal(size=300)
    model = GRNNRegressor(n_neighbors=10).fit(X, y)
    model.remove([0, 0, 1])
    assert model.remove([1]) == 0  # already forgotten
    model.partial_fit(X[:2] + 10.0, y[:2])
    assert model.n_samples_fit_ == 300
    assert model.stored_samples()[1].shape == (300,)
    with pytest.raises(ValueError, match="index"):
        model.remove([10_000])
    with pytest.raises(ValueError, match="at least one"):
        model.remove(np.arange(302))


def test_successive_queries_reuse_kept_neighbours_while_samples_are_forgotten():
    rng = np.random.default_rng(4)
    X, y = rng.normal(size=(5000, 5)), rng.normal(size=(5000, 2))
    model = GRNNRegressor(n_neighbors=20).fit(X, y)
    x = np.zeros(5)
    for step in range(60):
        x = x + 0.002
        if step % 2:
            model.remove([step])  # one forgotten at every other query
        sq, idx = model.kneighbors(x[None])
        alive = np.flatnonzero(model._alive)
        want = np.sort(np.sum((X[alive] - x) ** 2, axis=1))[:20]
        np.testing.assert_allclose(sq[0], want, rtol=1e-10, atol=1e-12)
        assert model._alive[idx].all()
    assert model._index.rows_reused > 0.8 * model._index.rows_asked
