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

A control loop asks for the neighbours of the same rows again and again,
each query near the last (one point at a time in a real-time controller; a
batch whose rows leave one by one in a batched reach).  Each row of a query
therefore keeps the ``m`` nearest indexed points of a *centre*
(:data:`NEAR_FACTOR` times ``k``, found by the tree), and the next query's
rows are answered from the kept points of the row they follow by brute
force, while that is exact: every point within ``D_k`` of the query ``x``
(``D_k`` its distance to the k-th nearest of the kept points) lies within
``D_k + |x - centre|`` of the centre, so when that is less than the distance
``R`` of the m-th kept point, the kept points hold the true k nearest.  The
other rows are asked of the tree again, about themselves.  The distances are
summed coordinate by coordinate as the tree sums them, so either way the
answer is the same to the bit.  Queries whose rows do not follow the last
ones (the learning's candidates) keep nothing and cost the test that tells them apart.
"""

from __future__ import annotations

import numpy as np
from pykdtree.kdtree import KDTree
from scipy.spatial import cKDTree

__all__ = ["NeighbourIndex", "brute_force_kneighbors"]

#: Below this many indexed points a query is answered by brute force.
_MIN_TREE_POINTS = 64
#: Each row of a query keeps this many times ``k`` nearest points for the next queries (see the module docstring).
NEAR_FACTOR = 4
#: Share of ``R`` kept as a margin against rounding in the test that the kept points suffice.
_NEAR_MARGIN = 1e-9
#: Points are kept while at least this share of a query's rows is answered from them...
_KEEP_SHARE = 0.5
#: ...and, when none are kept, start to be once this share of the rows come within this share of the
#: previous rows' k-th neighbour distance.
_NEAR_SHIFT = 0.1
#: A row of a query is matched with the nearest row of the previous one within this many places after its own
#: place (the rows of a batched loop keep their order as some leave it).
_MATCH_WIDTH = 16


class _Near:
    """What a query keeps for the next: the centre of each row, and the m nearest points about it.

    Attributes
    ----------
    centres : ndarray of shape (p, d)
    radius : ndarray of shape (p,)
        Distance from each centre to the farthest kept point (the k-th nearest when nothing is kept).
    kept : ndarray of shape (p, d, m) or None
        The kept points of each row, transposed.
    rows : ndarray of shape (p, m) or None
        Their row numbers, nearest first.
    k : int
        The k asked for.
    """

    __slots__ = ("centres", "radius", "kept", "rows", "k")

    def __init__(self, centres, radius, kept, rows, k):
        self.centres, self.radius, self.kept, self.rows, self.k = centres, radius, kept, rows, k

    def match(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each of ``points`` (n, d), the previous row to start from and its distance: (n,) ints, (n,).

        Row ``i`` is matched with the nearest of the previous rows ``i`` to ``i + p - n`` (at most
        :data:`_MATCH_WIDTH` of them): rows that leave a batched loop leave the others in order.
        """
        n, p = points.shape[0], self.centres.shape[0]
        width = max(1, min(p - n + 1, _MATCH_WIDTH))
        first = np.minimum(np.arange(n), max(p - width, 0))
        band = np.minimum(first[:, None] + np.arange(width), p - 1)  # (n, width)
        diff = self.centres[band] - points[:, None, :]
        sq = np.einsum("nwd,nwd->nw", diff, diff)
        pick = np.argmin(sq, axis=1)
        rows = np.arange(n)
        return band[rows, pick], np.sqrt(sq[rows, pick])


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
        self._near = None
        #: Rows asked of the tree's points, and how many of them were answered from the points kept by the previous query.
        self.rows_asked = self.rows_reused = 0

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
        self._near = None  # the kept points leave out the newly indexed ones: start again

    def _query_tree(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The k nearest indexed points: (squared distances, row numbers), each of shape (n, k).

        Rows near the rows of the previous query are answered from the points kept about those
        when that is exact (the module docstring); the others by the tree.
        """
        if self._n_indexed < _MIN_TREE_POINTS:
            return brute_force_kneighbors(points, self._data[: self._n_indexed], k)
        n = points.shape[0]
        m = min(NEAR_FACTOR * k, self._n_indexed)
        near = self._near  # replaced whole, never changed: safe to read while another thread queries
        if n == 1 and (near is None or near.centres.shape[0] == 1):
            return self._query_one(points, k, m, near)
        hit = np.zeros(n, dtype=bool)
        keep = False
        if near is not None and near.k == k and m > k:
            j, shift = near.match(points)
            if near.kept is not None:
                kept, kept_rows = near.kept[j], near.rows[j]  # (n, d, m), (n, m): copies
                diff = kept - points[:, :, None]  # C-contiguous: the sum over axis 1 adds coordinate by coordinate
                sq = (diff * diff).sum(axis=1)
                order = np.argsort(sq, axis=1, kind="stable")[:, :k]
                sq_k = np.take_along_axis(sq, order, axis=1)
                hit = np.sqrt(sq_k[:, -1]) + shift < near.radius[j] * (1.0 - _NEAR_MARGIN)
            # keep points while most rows follow the previous ones (answered from them, or near them)
            keep = np.mean(hit | (shift < _NEAR_SHIFT * near.radius[j])) >= _KEEP_SHARE
        sq_out = np.empty((n, k))
        ix_out = np.empty((n, k), dtype=np.intp)
        self.rows_asked += n
        if hit.any():
            self.rows_reused += int(hit.sum())
            sq_out[hit] = sq_k[hit]
            ix_out[hit] = np.take_along_axis(kept_rows[hit], order[hit], axis=1)
        miss = ~hit
        if not miss.any():
            self._near = _Near(near.centres[j], near.radius[j], kept, kept_rows, k)
            return sq_out, ix_out
        width = m if keep else k
        sq, cand = self._tree.query(np.ascontiguousarray(points[miss]), k=width, sqr_dists=True)
        sq, rows = sq.reshape(-1, width), self._order.take(cand.reshape(-1, width))
        sq_out[miss], ix_out[miss] = sq[:, :k], rows[:, :k]
        if not keep:  # remember where these were, to tell whether the next queries come near
            self._near = _Near(points.copy(), np.sqrt(sq_out[:, -1]), None, None, k)
            return sq_out, ix_out
        new_kept = np.ascontiguousarray(self._data[rows].transpose(0, 2, 1))  # (misses, d, m)
        if hit.any():
            centres, radius = near.centres[j], near.radius[j]
            centres[miss], radius[miss] = points[miss], np.sqrt(sq[:, -1])
            kept[miss], kept_rows[miss] = new_kept, rows
        else:
            centres, radius, kept, kept_rows = points.copy(), np.sqrt(sq[:, -1]), new_kept, rows
        self._near = _Near(centres, radius, kept, kept_rows, k)
        return sq_out, ix_out

    def _query_one(self, point: np.ndarray, k: int, m: int, near) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_query_tree` for one point (1, d) after a query of one point (or none): the same answer, fewer steps."""
        self.rows_asked += 1
        x = point[0]
        keep = False
        if near is not None and near.k == k and m > k:
            shift = x - near.centres[0]
            shift = float(np.sqrt(shift @ shift))
            if near.kept is not None:
                diff = near.kept[0] - x[:, None]  # C-contiguous (d, m): the sum over axis 0 adds coordinate by coordinate
                sq = (diff * diff).sum(axis=0)
                order = np.argsort(sq, kind="stable")[:k]
                sq_k = sq[order]
                if float(np.sqrt(sq_k[-1])) + shift < near.radius[0] * (1.0 - _NEAR_MARGIN):
                    self.rows_reused += 1
                    return sq_k[None], near.rows[0, order][None]
            keep = near.kept is not None or shift < _NEAR_SHIFT * near.radius[0]
        width = m if keep else k
        sq, cand = self._tree.query(point, k=width, sqr_dists=True)
        sq, rows = sq.reshape(1, width), self._order.take(cand.reshape(1, width))
        if keep:
            self._near = _Near(point.copy(), np.sqrt(sq[:, -1]), np.ascontiguousarray(self._data[rows].transpose(0, 2, 1)),
                               rows, k)
        else:
            self._near = _Near(point.copy(), np.sqrt(sq[:, -1]), None, None, k)
        return sq[:, :k], rows[:, :k]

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
