"""Exact k-nearest-neighbour search over a growing set of points (paper section 5.4).

Points are kept in one append-only float64 array.  A kd-tree
(:class:`pykdtree.kdtree.KDTree`, float64, so the answers are the exact
k-NN up to float64 rounding) indexes a prefix of it.  Before each build the
indexed points are copied in the leaf order of a quick sliding-midpoint
:class:`scipy.spatial.cKDTree`, so that points near each other in space are
near each other in memory: the search then reads far fewer cache lines,
and the tree's answers are mapped back to the original row numbers.

The points added since the last build (the *tail*) are searched by brute
force and merged, and the tree is rebuilt only when the tail outgrows a
fraction of the indexed points: O(log N) rebuilds for N insertions instead
of one per sample.
"""

from __future__ import annotations

import numpy as np
from pykdtree.kdtree import KDTree
from scipy.spatial import cKDTree

__all__ = ["NeighbourIndex", "brute_force_kneighbors"]

#: Below this many indexed points a query is answered by brute force.
_MIN_TREE_POINTS = 64


def _sq_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances between rows of a (n, d) and b (m, d): shape (n, m), >= 0."""
    sq = np.einsum("nd,nd->n", a, a)[:, None] + np.einsum("md,md->m", b, b)[None, :] - 2.0 * (a @ b.T)
    return np.maximum(sq, 0.0)


def _sq_distances_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared distances of a (n, d) to its own candidates b (n, c, d): shape (n, c), exact differences."""
    diff = b - a[:, None, :]
    return np.einsum("ncd,ncd->nc", diff, diff)


def brute_force_kneighbors(points: np.ndarray, data: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The exact k nearest rows of ``data`` for each row of ``points``, by exhaustive search.

    Assumes ``1 <= k <= len(data)``.  Ties are broken by row number.

    Returns
    -------
    sq_dist : ndarray of shape (n, k), ascending
    index : ndarray of shape (n, k)
    """
    sq_dist = np.empty((points.shape[0], k))
    index = np.empty((points.shape[0], k), dtype=np.intp)
    chunk = max(1, 2_000_000 // max(1, data.shape[0]))
    for start in range(0, points.shape[0], chunk):
        block = points[start : start + chunk]
        diff_sq = np.stack([_sq_distances_rows(row[None], data[None])[0] for row in block])
        order = np.argsort(diff_sq, axis=1, kind="stable")[:, :k]
        sq_dist[start : start + chunk] = np.take_along_axis(diff_sq, order, axis=1)
        index[start : start + chunk] = order
    return sq_dist, index


class NeighbourIndex:
    """Exact k-NN over points that arrive in batches.

    Parameters
    ----------
    n_features : int
        Dimension of the points.
    leaf_size : int
        Leaf size of the kd-tree.
    rebuild_fraction : float
        Rebuild the tree when the tail holds more than this fraction of the indexed points...
    min_tail : int
        ...and more than this many points.
    """

    def __init__(self, n_features: int, leaf_size: int = 32, rebuild_fraction: float = 0.05, min_tail: int = 256):
        self.n_features = n_features
        self.leaf_size = leaf_size
        self.rebuild_fraction = rebuild_fraction
        self.min_tail = min_tail
        self._data = np.empty((0, n_features))
        self._size = 0
        self._tree = None
        self._order = np.empty(0, dtype=np.intp)
        self._n_indexed = 0

    def __len__(self) -> int:
        return self._size

    @property
    def points(self) -> np.ndarray:
        """The stored points, shape (n, n_features), a read-only view."""
        view = self._data[: self._size]
        view.flags.writeable = False
        return view

    def add(self, points: np.ndarray) -> None:
        """Append points of shape (m, n_features) (assumed finite, float64)."""
        m = points.shape[0]
        if self._size + m > self._data.shape[0]:
            capacity = max(2 * self._data.shape[0], self._size + m, 1024)
            grown = np.empty((capacity, self.n_features))
            grown[: self._size] = self._data[: self._size]
            self._data = grown
        self._data[self._size : self._size + m] = points
        self._size += m
        tail = self._size - self._n_indexed
        if tail > max(self.min_tail, self.rebuild_fraction * self._n_indexed):
            self.rebuild()

    def rebuild(self) -> None:
        """Index every stored point in a new kd-tree, over a copy in spatially local order."""
        points = self._data[: self._size]
        self._order = cKDTree(points, leafsize=self.leaf_size, balanced_tree=False, compact_nodes=False).indices
        self._tree = KDTree(np.ascontiguousarray(points[self._order]), leafsize=self.leaf_size)
        self._n_indexed = self._size

    def _query_tree(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The k nearest indexed points: (squared distances, row numbers), each of shape (n, k)."""
        if self._n_indexed < _MIN_TREE_POINTS:
            return brute_force_kneighbors(points, self._data[: self._n_indexed], k)
        sq, cand = self._tree.query(np.ascontiguousarray(points), k=k, sqr_dists=True)
        return sq.reshape(-1, k), self._order.take(cand.reshape(-1, k))

    def query(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The k nearest stored points of each query point, exactly.

        Assumes ``1 <= k <= len(self)`` and finite float64 points of shape (n, n_features).

        Returns
        -------
        sq_dist : ndarray of shape (n, k)
            Squared Euclidean distances, ascending.
        index : ndarray of shape (n, k)
            Row numbers of the neighbours in :attr:`points`.
        """
        n = points.shape[0]
        tail = self._data[self._n_indexed : self._size]
        if not self._n_indexed:
            return brute_force_kneighbors(points, tail, k)
        sq, ix = self._query_tree(points, min(k, self._n_indexed))
        if not tail.shape[0]:
            return sq, ix
        d2 = _sq_distances(points, tail)
        k_tail = min(k, tail.shape[0])
        if k_tail < tail.shape[0]:
            part = np.argpartition(d2, k_tail - 1, axis=1)[:, :k_tail]
        else:
            part = np.broadcast_to(np.arange(tail.shape[0]), (n, k_tail))
        sq = np.concatenate([sq, np.take_along_axis(d2, part, axis=1)], axis=1)
        ix = np.concatenate([ix, part + self._n_indexed], axis=1)
        order = np.argsort(sq, axis=1, kind="stable")[:, :k]
        return np.take_along_axis(sq, order, axis=1), np.take_along_axis(ix, order, axis=1)
