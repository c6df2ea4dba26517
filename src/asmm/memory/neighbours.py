"""Exact k-nearest-neighbour search over a growing set of points (paper section 5.4).

Points are kept in one append-only float64 array.  A kd-tree
(:class:`pykdtree.kdtree.KDTree`, built on a float32 copy, which halves the
memory traffic of the search) indexes a prefix of it and proposes a few more
candidates than asked; their distances are then recomputed in float64 and
re-ranked.  A rounding bound certifies that no point outside the candidates
can be nearer than the k-th; the rare query that the bound cannot certify
(ties, duplicated points) is answered by brute force.  Every answer is
therefore the exact float64 k-NN.

The points added since the last build (the *tail*) are searched by brute
force and merged, and the tree is rebuilt only when the tail outgrows a
fraction of the indexed points: O(log N) rebuilds for N insertions instead
of one per sample.
"""

from __future__ import annotations

import numpy as np
from pykdtree.kdtree import KDTree

__all__ = ["NeighbourIndex", "brute_force_kneighbors"]

#: Extra candidates asked of the float32 tree before the float64 re-ranking.
_EXTRA_CANDIDATES = 4
#: Bound on the relative rounding error of a float32 squared distance
#: (about 13 units of 2**-24 for 10 features, taken with a wide margin).
_ROUNDING = 1e-5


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

    def __init__(self, n_features: int, leaf_size: int = 16, rebuild_fraction: float = 0.05, min_tail: int = 256):
        self.n_features = n_features
        self.leaf_size = leaf_size
        self.rebuild_fraction = rebuild_fraction
        self.min_tail = min_tail
        self._data = np.empty((0, n_features))
        self._size = 0
        self._tree = None
        self._n_indexed = 0
        self._max_sq_norm = 0.0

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
        if m:
            self._max_sq_norm = max(self._max_sq_norm, float(np.einsum("md,md->m", points, points).max()))
        tail = self._size - self._n_indexed
        if tail > max(self.min_tail, self.rebuild_fraction * self._n_indexed):
            self.rebuild()

    def rebuild(self) -> None:
        """Index every stored point in a new kd-tree."""
        self._data32 = np.ascontiguousarray(self._data[: self._size], dtype=np.float32)
        self._tree = KDTree(self._data32, leafsize=self.leaf_size)
        self._n_indexed = self._size

    def _query_tree(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Exact k-NN among the indexed points (see the module docstring)."""
        data = self._data[: self._n_indexed]
        n_cand = min(k + _EXTRA_CANDIDATES, self._n_indexed)
        if n_cand <= k or self._n_indexed <= 2 * n_cand:
            return brute_force_kneighbors(points, data, k)
        q32 = np.ascontiguousarray(points, dtype=np.float32)
        sq32, cand = self._tree.query(q32, k=n_cand, sqr_dists=True)
        cand = cand.astype(np.intp, copy=False)
        sq = _sq_distances_rows(points, data[cand])  # exact float64 distances of the candidates
        order = np.argsort(sq, axis=1, kind="stable")[:, :k]
        rows = np.arange(points.shape[0])[:, None]
        sq_k, idx_k = sq[rows, order], cand[rows, order]
        # No point outside the candidates has a float32 distance below sq32[:, -1]; its float64
        # distance is then at least sq32[:, -1] - tol.  The answer is exact when that exceeds
        # the k-th float64 distance found, with the same tolerance on that side.
        last = sq32[:, -1].astype(np.float64)
        tol = _ROUNDING * (1.0 + self._max_sq_norm + np.einsum("nd,nd->n", points, points) + last)
        doubtful = sq_k[:, -1] + 2.0 * tol >= last
        if doubtful.any():
            bad = np.flatnonzero(doubtful)
            sq_k[bad], idx_k[bad] = brute_force_kneighbors(points[bad], data, k)
        return sq_k, idx_k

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
