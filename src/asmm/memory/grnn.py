"""The GRNN memory: a General Regression Neural Network over kd-tree neighbours.

Paper sections 5.2 and 5.4.  Each stored sample is a *neuron* ``(x_i, y_i)``;
the estimate at ``x`` is the kernel-weighted mean of the outputs of the
``k`` nearest neurons under the diagonal metric ``W`` (equations 3 and 4, see
:mod:`asmm.memory.kernel`).  Neighbours are found exactly with a kd-tree
(:mod:`asmm.memory.neighbours`), and new neurons are inserted without
rebuilding the tree for every sample.
"""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from .kernel import nadaraya_watson
from .neighbours import NeighbourIndex

__all__ = ["GRNNRegressor", "DEFAULT_N_NEIGHBORS", "FORGET_BUFFER"]

#: Default number ``k`` of neighbours in each estimate (the paper: "at least 40 neighbors").
DEFAULT_N_NEIGHBORS = 40
#: Forgotten neurons kept masked before the memory is compacted and its tree rebuilt.
FORGET_BUFFER = 64


class GRNNRegressor(RegressorMixin, BaseEstimator):
    """Nadaraya-Watson regression over the k nearest stored samples.

    Parameters
    ----------
    n_neighbors : int, default=40
        Number ``k`` of nearest samples in each estimate (the paper uses at least 40).
        While fewer samples are stored, every stored sample is used.
    feature_weights : array_like of shape (n_features,), optional
        Diagonal of the metric ``W`` of equation 4 (all ones by default).
        Weights must be >= 0 and not all zero.
    bandwidth : float, default=0.5
        Relative bandwidth ``h``: the local scale is ``s(x) = h**2 * D_k(x)``
        with ``D_k(x)`` the squared weighted distance to the k-th neighbour, so
        ``s`` grows where samples are sparse.  A general-purpose default; the
        ASMM maps are learned with their own measured choice
        (:class:`asmm.control.LearningSettings`, whose memory is built with it).
    leaf_size : int, default=32
        Leaf size of the kd-tree.
    rebuild_fraction : float, default=0.05
        After :meth:`partial_fit`, samples not yet in the tree are searched by
        brute force until they exceed this fraction of the indexed ones; then
        the tree is rebuilt.

    Attributes
    ----------
    n_features_in_ : int
    n_samples_fit_ : int
        Number of stored samples (neurons).
    feature_weights_ : ndarray of shape (n_features,)
        The diagonal of ``W`` in use.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> X = rng.uniform(-1, 1, size=(500, 2))
    >>> y = X[:, 0] + 2 * X[:, 1]
    >>> model = GRNNRegressor(n_neighbors=10).fit(X, y)
    >>> bool(abs(model.predict([[0.2, 0.1]])[0] - 0.4) < 0.1)
    True
    """

    def __init__(self, n_neighbors=DEFAULT_N_NEIGHBORS, feature_weights=None, bandwidth=0.5, leaf_size=32,
                 rebuild_fraction=0.05):
        self.n_neighbors = n_neighbors
        self.feature_weights = feature_weights
        self.bandwidth = bandwidth
        self.leaf_size = leaf_size
        self.rebuild_fraction = rebuild_fraction

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags

    # ------------------------------------------------------------------ checks
    def _check_params(self, n_features):
        k = self.n_neighbors
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1:
            raise ValueError(f"n_neighbors must be an integer >= 1, got {k!r}")
        h = self.bandwidth
        if isinstance(h, bool) or not isinstance(h, numbers.Real) or not np.isfinite(h) or h <= 0:
            raise ValueError(f"bandwidth must be a finite number > 0, got {h!r}")
        leaf = self.leaf_size
        if isinstance(leaf, bool) or not isinstance(leaf, numbers.Integral) or leaf < 1:
            raise ValueError(f"leaf_size must be an integer >= 1, got {leaf!r}")
        frac = self.rebuild_fraction
        if isinstance(frac, bool) or not isinstance(frac, numbers.Real) or not (0 <= frac < np.inf):
            raise ValueError(f"rebuild_fraction must be a finite number >= 0, got {frac!r}")
        if self.feature_weights is None:
            weights = np.ones(n_features)
        else:
            try:
                weights = np.asarray(self.feature_weights, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"feature_weights must be an array of numbers, got {self.feature_weights!r}") from None
            if weights.shape != (n_features,):
                raise ValueError(f"feature_weights must have shape ({n_features},), got {weights.shape}")
            if not np.all(np.isfinite(weights)) or np.any(weights < 0) or not np.any(weights > 0):
                raise ValueError("feature_weights must be finite, >= 0 and not all zero")
        return weights

    # ------------------------------------------------------------------ fitting
    def fit(self, X, y):
        """Forget every stored sample and store ``(X, y)``.

        Parameters
        ----------
        X : array_like of shape (n_samples, n_features)
        y : array_like of shape (n_samples,) or (n_samples, n_outputs)

        Returns
        -------
        self

        Raises
        ------
        ValueError
            On non-finite or mis-shaped input or bad hyperparameters.
        """
        for attr in ("n_features_in_", "n_samples_fit_", "feature_weights_", "_index", "_y", "_y_1d", "_sqrt_w", "_X",
                     "_alive", "_n_dead"):
            self.__dict__.pop(attr, None)
        return self._add(X, y, reset=True)

    def partial_fit(self, X, y):
        """Store more samples, keeping those already stored (incremental learning).

        Parameters
        ----------
        X : array_like of shape (n_samples, n_features)
        y : array_like of shape (n_samples,) or (n_samples, n_outputs)

        Returns
        -------
        self
        """
        return self._add(X, y, reset=not hasattr(self, "_index"))

    def _add(self, X, y, reset):
        if reset or not self._fast_rows(X, y):  # clean float64 rows (online learning's, one at a time) skip the checks
            X, y = validate_data(self, X, y, reset=reset, multi_output=True, y_numeric=True, dtype=np.float64)
        y_1d = y.ndim == 1
        y2 = y.reshape(-1, 1) if y_1d else y
        if reset:
            weights = self._check_params(X.shape[1])
            self.feature_weights_ = weights
            self._sqrt_w = np.sqrt(weights)
            self._index = NeighbourIndex(X.shape[1], leaf_size=self.leaf_size, rebuild_fraction=self.rebuild_fraction)
            self._y_buf = np.empty((0, y2.shape[1]))
            self._X_buf = np.empty((0, X.shape[1]))
            self._alive_buf = np.empty(0, dtype=bool)
            self._n_dead = 0
            self._y_1d = y_1d
        elif y2.shape[1] != self._y_buf.shape[1]:
            raise ValueError(f"y must have {self._y_buf.shape[1]} output(s) like the stored samples, got {y2.shape[1]}")
        self._index.add(X * self._sqrt_w)
        size = len(self._index)
        old = size - X.shape[0]
        if size > self._y_buf.shape[0]:  # amortised growth: one sample at a time stays O(1)
            capacity = max(size, 2 * self._y_buf.shape[0])
            for name, width, dtype in (("_y_buf", y2.shape[1], float), ("_X_buf", X.shape[1], float), ("_alive_buf", None, bool)):
                grown = np.empty((capacity,) if width is None else (capacity, width), dtype=dtype)
                grown[:old] = getattr(self, name)[:old]
                setattr(self, name, grown)
        self._y_buf[old:size] = y2
        self._X_buf[old:size] = X
        self._alive_buf[old:size] = True
        self._set_views(size)
        return self

    def _fast_rows(self, X, y) -> bool:
        """Whether ``(X, y)`` are already finite float64 arrays of the stored samples' shapes."""
        return (self._fast_X(X) and type(y) is np.ndarray and y.dtype == np.float64
                and ((y.ndim == 1 and self._y_1d) or (y.ndim == 2 and not self._y_1d)) and y.shape[0] == X.shape[0]
                and bool(np.isfinite(y).all()))

    def _fast_X(self, X) -> bool:
        """Whether ``X`` is already a finite, non-empty float64 ndarray of the stored samples' width
        (and the samples were given without feature names): what the checks would return unchanged."""
        return (type(X) is np.ndarray and X.dtype == np.float64 and X.ndim == 2 and X.shape[1] == self.n_features_in_
                and X.shape[0] > 0 and not hasattr(self, "feature_names_in_") and bool(np.isfinite(X).all()))

    def _set_views(self, size):
        self._y = self._y_buf[:size]
        self._X = self._X_buf[:size]
        self._alive = self._alive_buf[:size]
        self.n_samples_fit_ = size - self._n_dead

    # ------------------------------------------------------------------ forgetting
    def remove(self, index):
        """Forget stored samples (neurons).

        Parameters
        ----------
        index : array_like of int
            Row numbers of the samples, as :meth:`kneighbors` gives them (repeats and rows
            already forgotten are ignored).  Rows are renumbered when the memory is compacted,
            which only happens inside this call: numbers from an earlier query are stale after it.

        Returns
        -------
        int
            How many samples were forgotten.

        Raises
        ------
        ValueError
            If a row number is out of range, or the memory would be left empty.
        """
        check_is_fitted(self, "_index")
        rows = np.unique(np.asarray(index, dtype=np.intp).ravel())
        if rows.size and (rows[0] < 0 or rows[-1] >= self._alive.shape[0]):
            raise ValueError(f"index must hold row numbers in [0, {self._alive.shape[0]}), got {rows.min()}..{rows.max()}")
        rows = rows[self._alive[rows]]
        if rows.size >= self.n_samples_fit_:
            raise ValueError(f"remove would forget all {self.n_samples_fit_} stored samples; at least one must stay")
        self._alive[rows] = False
        self._n_dead += int(rows.size)
        self.n_samples_fit_ -= int(rows.size)
        if self._n_dead > FORGET_BUFFER:
            self._compact()
        return int(rows.size)

    def _compact(self):
        """Drop the forgotten rows for good and rebuild the tree over the others."""
        keep = np.flatnonzero(self._alive)
        points = self._index.points[keep]
        self._index = NeighbourIndex(points.shape[1], leaf_size=self.leaf_size, rebuild_fraction=self.rebuild_fraction)
        self._index.add(points)
        if self._index.n_indexed < len(self._index):  # (add builds the tree itself once there are enough points)
            self._index.rebuild()
        n = keep.size
        self._y_buf = self._y_buf[keep].copy()
        self._X_buf = self._X_buf[keep].copy()
        self._alive_buf = np.ones(n, dtype=bool)
        self._n_dead = 0
        self._set_views(n)

    def stored_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """The samples in memory now (forgotten ones left out), in the order they were stored.

        Returns
        -------
        X : ndarray of shape (n_samples_fit_, n_features)
        y : ndarray of shape (n_samples_fit_,) or (n_samples_fit_, n_outputs)
        """
        check_is_fitted(self, "_index")
        keep = self._alive
        y = self._y[keep]
        return self._X[keep].copy(), (y[:, 0] if self._y_1d else y)

    # ------------------------------------------------------------------ queries
    def _check_X(self, X) -> np.ndarray:
        """Fast path for float64 ndarrays; anything else goes through scikit-learn's checks."""
        if "_index" not in self.__dict__:
            check_is_fitted(self, "_index")
        if self._fast_X(X):
            return X
        return validate_data(self, X, reset=False, dtype=np.float64)

    def kneighbors(self, X):
        """The ``n_neighbors`` nearest stored samples under the metric ``W``.

        Parameters
        ----------
        X : array_like of shape (n_queries, n_features)

        Returns
        -------
        sq_dist : ndarray of shape (n_queries, min(n_neighbors, n_samples_fit_))
            Squared weighted distances ``(x - x_i) W (x - x_i)^T``, ascending.
        index : ndarray of shape (n_queries, min(n_neighbors, n_samples_fit_))
            Row numbers of the samples in the order they were stored.
        """
        X = self._check_X(X)
        k = min(self.n_neighbors, self.n_samples_fit_)
        if not self._n_dead:
            return self._index.query(X * self._sqrt_w, k)
        # as many as can be forgotten before a compaction: the same number from one query to the next, so that
        # the index answers successive queries from the points it kept (asmm.memory.neighbours)
        sq, idx = self._index.query(X * self._sqrt_w, min(k + FORGET_BUFFER, len(self._index)))
        first = np.argsort(~self._alive[idx], axis=1, kind="stable")[:, :k]  # the living ones, nearest first
        return np.take_along_axis(sq, first, axis=1), np.take_along_axis(idx, first, axis=1)

    def predict(self, X):
        """Kernel estimate at each query point (equations 3 and 4).

        Parameters
        ----------
        X : array_like of shape (n_queries, n_features)

        Returns
        -------
        ndarray of shape (n_queries,) or (n_queries, n_outputs)
            Always finite for finite input.
        """
        sq, idx = self.kneighbors(X)
        out = nadaraya_watson(sq, self._y.take(idx, axis=0), self.bandwidth)
        return out[:, 0] if self._y_1d else out

    @property
    def stored_y_(self) -> np.ndarray:
        """The stored outputs by row number, shape (n_rows, n_outputs) (forgotten rows included until a compaction)."""
        check_is_fitted(self, "_index")
        return self._y
