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
other rows keep new points, found by the tree about a centre :data:`_AHEAD`
control steps ahead of the row along its last step (where its next queries
go), or about the row itself when those would not answer it.  The distances
are summed coordinate by coordinate as the tree sums them, so either way the
answer is the same to the bit.  Queries whose rows do not follow the last
ones (the learning's candidates) keep nothing and cost the test that tells them apart.

The search among the kept points runs in C (``_kept.c``) where ``setup.py``
could build it, and in numpy otherwise, with the same answers.
"""

from __future__ import annotations

import numpy as np
from pykdtree.kdtree import KDTree
from scipy.spatial import cKDTree

try:  # the same search in C (setup.py builds it where a C compiler is found)
    from ._kept import kept_knn as _kept_knn_c
except ImportError:
    _kept_knn_c = None

#: Whether the search among kept points runs in C here (``asmm.memory._kept`` was built at install).
C_SEARCH = _kept_knn_c is not None

__all__ = ["NeighbourIndex", "brute_force_kneighbors", "C_SEARCH"]

#: Below this many indexed points a query is answered by brute force.
_MIN_TREE_POINTS = 64
#: Each row of a query keeps this many times ``k`` nearest points for the next queries (see the module docstring).
NEAR_FACTOR = 4
#: Share of ``R`` kept as a margin against rounding in the test that the kept points suffice...
_NEAR_MARGIN = 1e-9
#: ...which holds only above this ``R``: below it, squares are subnormal and round by more (the tree answers).
_NEAR_MIN_RADIUS = 1e-140
#: Points are kept while at least this share of a query's rows is answered from them...
_KEEP_SHARE = 0.5
#: ...and, when none are kept, start to be once this share of the rows come within this share of the
#: previous rows' k-th neighbour distance.
_NEAR_SHIFT = 0.1
#: A row of a query is matched with the nearest row of the previous one within this many places after its own
#: place (the rows of a batched loop keep their order as some leave it).
_MATCH_WIDTH = 16
#: The kept set a single row follows.
_ZERO = np.zeros(1, dtype=np.intp)
#: Points are kept about a centre this many control steps ahead of a row that follows another, along its last
#: step: the way its next queries go.
_AHEAD = 2.0


class _Near:
    """What a query keeps for the next: where each row was, and the m nearest points about a centre.

    Attributes
    ----------
    last : ndarray of shape (p, d)
        The rows of the query that left this.
    centres : ndarray of shape (p, d)
        The centre of each row's kept points (the row itself, or a little ahead of it).
    radius : ndarray of shape (p,)
        Distance from each centre to the farthest kept point (the k-th nearest when nothing is kept).
    kept : ndarray of shape (p, d, m) or None
        The kept points of each row, transposed.
    rows : ndarray of shape (p, m) or None
        Their row numbers, nearest first.
    k : int
        The k asked for.
    """

    __slots__ = ("last", "centres", "radius", "kept", "rows", "k")

    def __init__(self, last, centres, radius, kept, rows, k):
        self.last, self.centres, self.radius, self.kept, self.rows, self.k = last, centres, radius, kept, rows, k

    def match(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each of ``points`` (n, d), the previous row it follows and its distance to it: (n,) ints, (n,).

        Row ``i`` is matched with the nearest of the previous rows ``i`` to ``i + p - n`` (at most
        :data:`_MATCH_WIDTH` of them): rows that leave a batched loop leave the others in order.
        """
        n, p = points.shape[0], self.last.shape[0]
        width = max(1, min(p - n + 1, _MATCH_WIDTH))
        first = np.minimum(np.arange(n), max(p - width, 0))
        band = np.minimum(first[:, None] + np.arange(width), p - 1)  # (n, width)
        diff = self.last[band] - points[:, None, :]
        sq = np.einsum("nwd,nwd->nw", diff, diff)
        pick = np.argmin(sq, axis=1)
        rows = np.arange(n)
        return band[rows, pick], np.sqrt(sq[rows, pick])


def _from_kept(near: _Near, j: np.ndarray, points: np.ndarray, k: int, sq_out: np.ndarray, ix_out: np.ndarray,
               compiled: bool = True) -> np.ndarray:
    """Answer the rows of ``points`` (n, d) that their kept points provably answer; leave the others.

    Row ``i`` follows kept set ``j[i]``.  Where its k nearest kept points are provably its k
    nearest of all (the module docstring), their squared distances and row numbers are written into
    row ``i`` of ``sq_out`` and ``ix_out`` (n, k).  Uses the C version of these steps where it was
    built (``compiled``); both give the same answers.

    Returns
    -------
    hit : ndarray of shape (n,), bool
        The rows answered.
    """
    n, d = points.shape
    if compiled and _kept_knn_c is not None:
        hit = np.empty(n, dtype=bool)
        p, _, m = near.kept.shape
        _kept_knn_c(near.kept, near.rows, near.centres, near.radius, j, points, p, d, m, n, k, _NEAR_MARGIN,
                    _NEAR_MIN_RADIUS, sq_out, ix_out, hit)
        return hit
    # every sum below adds coordinate by coordinate (over the first axis of a C-contiguous array), as the C search does
    if n == 1 == near.kept.shape[0]:  # one row after one: no copies
        shift = (points[0] - near.centres[0])[:, None]
        diff = near.kept[0] - points[0][:, None]  # (d, m)
        sq = (diff * diff).sum(axis=0)
        order = np.argsort(sq, kind="stable")[:k]
        sq_k = sq[order]
        radius = near.radius[0]
        hit = (radius > _NEAR_MIN_RADIUS and float(np.sqrt(sq_k[-1])) + float(np.sqrt((shift * shift).sum(axis=0)[0]))
               < radius * (1.0 - _NEAR_MARGIN))
        if hit:
            sq_out[0], ix_out[0] = sq_k, near.rows[0, order]
        return np.array([hit])
    shift = np.ascontiguousarray((points - near.centres[j]).T)  # (d, n)
    shift = np.sqrt((shift * shift).sum(axis=0))
    diff = near.kept[j] - points[:, :, None]  # (n, d, m)
    sq = (diff * diff).sum(axis=1)
    order = np.argsort(sq, axis=1, kind="stable")[:, :k]
    each = np.arange(n)[:, None]
    sq_k = sq[each, order]
    radius = near.radius[j]
    hit = (radius > _NEAR_MIN_RADIUS) & (np.sqrt(sq_k[:, -1]) + shift < radius * (1.0 - _NEAR_MARGIN))
    sq_out[hit] = sq_k[hit]
    ix_out[hit] = near.rows[j[hit, None], order[hit]]
    return hit


#: The tail's search asks first for this many more candidates than k per row (all of them when these do not suffice).
_TAIL_EXTRA = 8


def _tail_kneighbors(points: np.ndarray, tail: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The k nearest rows of ``tail`` (t, d) for each of ``points`` (n, d), exactly: (squared distances, rows), (n, k).

    The distances of every pair are first estimated at the cost of one matrix product,
    ``|a|^2 + |b|^2 - 2 a.b``, whose rounding error is at most ``bound``.  Every row whose
    estimate is within twice that of the k-th smallest estimate is a candidate, and the true k
    nearest are among them.  The candidates' distances are then computed from their
    differences, summed coordinate by coordinate as the tree sums them.  Assumes ``1 <= k <= t``.
    """
    n, d = points.shape
    t = tail.shape[0]
    a2 = np.einsum("nd,nd->n", points, points)
    b2 = np.einsum("td,td->t", tail, tail)
    estimate = a2[:, None] + b2[None, :] - 2.0 * (points @ tail.T)
    bound = 4.0 * (d + 2) * np.finfo(np.float64).eps * (a2 + b2.max())  # (n,): the estimates' error, generously
    width = min(t, k + _TAIL_EXTRA)
    rows = np.argpartition(estimate, width - 1, axis=1)[:, :width] if width < t else np.broadcast_to(np.arange(t), (n, t))
    chosen = np.take_along_axis(estimate, rows, axis=1)
    threshold = np.partition(chosen, k - 1, axis=1)[:, k - 1] + 2.0 * bound
    if width < t and np.any(chosen.max(axis=1) <= threshold):  # candidates beyond the first asked: take every row
        rows, chosen = np.broadcast_to(np.arange(t), (n, t)), estimate
    order = np.argsort(rows, axis=1)  # in row order, so that equal distances keep it
    rows, chosen = np.take_along_axis(rows, order, axis=1), np.take_along_axis(chosen, order, axis=1)
    diff = np.ascontiguousarray(tail[rows].transpose(2, 0, 1))  # (d, n, width), C order: the sum over axis 0
    diff -= points.T[:, :, None]  # adds coordinate by coordinate
    diff *= diff
    sq = diff.sum(axis=0)
    sq[chosen > threshold[:, None]] = np.inf  # not candidates
    order = np.argsort(sq, axis=1, kind="stable")[:, :k]
    return np.take_along_axis(sq, order, axis=1), np.take_along_axis(rows, order, axis=1)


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
    def n_indexed(self) -> int:
        """How many of the stored points the kd-tree indexes (the first ones); the others are its tail."""
        return self._n_indexed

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
        self.rows_asked += n
        sq_out = np.empty((n, k))
        ix_out = np.empty((n, k), dtype=np.intp)
        if near is None or near.k != k or m <= k:
            return self._ask_tree(points, k, sq_out, ix_out)
        if n == 1 and near.last.shape[0] == 1:
            return self._query_one(points, k, m, near, sq_out, ix_out)
        j, moved = near.match(points)
        hit = np.zeros(n, dtype=bool) if near.kept is None else _from_kept(near, j, points, k, sq_out, ix_out)
        n_hit = int(np.count_nonzero(hit))
        self.rows_reused += n_hit
        if n_hit == n:
            self._near = _Near(points.copy(), near.centres[j], near.radius[j], near.kept[j], near.rows[j], k)
            return sq_out, ix_out
        follow = moved < _NEAR_SHIFT * near.radius[j]
        # keep points while most rows follow the previous ones (answered from them, or near them)
        if np.count_nonzero(hit | follow) < _KEEP_SHARE * n:
            return self._ask_tree(points, k, sq_out, ix_out)
        miss = ~hit
        ahead = points[miss] - near.last[j[miss]]
        ahead *= np.where(follow[miss], _AHEAD, 0.0)[:, None]  # along its last step where it follows a row
        centres, radius, kept, rows = self._keep_about(points[miss], ahead, k, m, sq_out, ix_out, np.flatnonzero(miss))
        if n_hit:
            all_centres, all_radius, all_kept, all_rows = near.centres[j], near.radius[j], near.kept[j], near.rows[j]
            all_centres[miss], all_radius[miss], all_kept[miss], all_rows[miss] = centres, radius, kept, rows
            centres, radius, kept, rows = all_centres, all_radius, all_kept, all_rows
        self._near = _Near(points.copy(), centres, radius, kept, rows, k)
        return sq_out, ix_out

    def _query_one(self, point, k, m, near, sq_out, ix_out):
        """:meth:`_query_tree` of one point (1, d) after one point (a real-time controller): the same answer, fewer steps.

        Unlike a batch's rows, a single point that leaves its kept points always keeps new ones: a
        jump (a new reach) is followed by steps.
        """
        if near.kept is not None:
            if _from_kept(near, _ZERO, point, k, sq_out, ix_out)[0]:
                self.rows_reused += 1
                self._near = _Near(point.copy(), near.centres, near.radius, near.kept, near.rows, k)
                return sq_out, ix_out
        step = point - near.last
        follows = float(np.sqrt(step[0] @ step[0])) < _NEAR_SHIFT * near.radius[0]
        if near.kept is None and not follows:
            return self._ask_tree(point, k, sq_out, ix_out)
        step *= _AHEAD if follows else 0.0
        self._near = _Near(point.copy(), *self._keep_about(point, step, k, m, sq_out, ix_out, _ZERO), k)
        return sq_out, ix_out

    def _tree_knn(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The tree's k nearest of ``points`` (r, d): squared distances and row numbers, each (r, k)."""
        sq, cand = self._tree.query(points, k=k, sqr_dists=True)
        return sq.reshape(-1, k), self._order.take(cand.reshape(-1, k))

    def _ask_tree(self, points, k, sq_out, ix_out):
        """Every row asked of the tree, and only where each was kept (to tell whether the next queries come near)."""
        sq_out[:], ix_out[:] = self._tree_knn(points, k)
        last = points.copy()
        self._near = _Near(last, last, np.sqrt(sq_out[:, -1]), None, None, k)
        return sq_out, ix_out

    def _keep_about(self, x, ahead, k, m, sq_out, ix_out, out_rows):
        """The m nearest points about ``x + ahead`` (r, d), and the answers for ``x`` written into ``out_rows``.

        A centre ahead of its row is used only where its kept points answer the row itself
        exactly; for the others the m nearest of the row are asked again, about the row.

        Returns
        -------
        centres (r, d), radius (r,), kept (r, d, m), rows (r, m)
        """
        centres = x + ahead
        sq, rows = self._tree_knn(centres, m)
        radius = np.sqrt(sq[:, -1])
        kept = np.ascontiguousarray(self._data[rows].transpose(0, 2, 1))  # (r, d, m)
        here = ~ahead.any(axis=1)  # centred on the row: the tree's first k are its answer
        sq_out[out_rows[here]], ix_out[out_rows[here]] = sq[here, :k], rows[here, :k]
        if not here.all():
            away = np.flatnonzero(~here)
            near = _Near(x[away], centres[away], radius[away], kept[away], rows[away], k)
            sq_k, ix_k = np.empty((away.size, k)), np.empty((away.size, k), dtype=np.intp)
            hit = _from_kept(near, np.arange(away.size), x[away], k, sq_k, ix_k)
            sq_out[out_rows[away[hit]]], ix_out[out_rows[away[hit]]] = sq_k[hit], ix_k[hit]
            redo = away[~hit]
            if redo.size:
                sq, again = self._tree_knn(x[redo], m)
                centres[redo], radius[redo], rows[redo] = x[redo], np.sqrt(sq[:, -1]), again
                kept[redo] = self._data[again].transpose(0, 2, 1)
                sq_out[out_rows[redo]], ix_out[out_rows[redo]] = sq[:, :k], again[:, :k]
        return centres, radius, kept, rows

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
        if not n:  # nothing asked: nothing kept either
            return np.empty((0, k)), np.empty((0, k), dtype=np.intp)
        points = np.ascontiguousarray(points)
        tail = self._data[self._n_indexed : self._size]
        if not self._n_indexed:
            return brute_force_kneighbors(points, tail, k)
        sq, ix = self._query_tree(points, min(k, self._n_indexed))
        if not tail.shape[0]:
            return sq, ix
        tail_sq, tail_ix = _tail_kneighbors(points, tail, min(k, tail.shape[0]))
        sq = np.concatenate([sq, tail_sq], axis=1)
        ix = np.concatenate([ix, tail_ix + self._n_indexed], axis=1)
        order = np.argsort(sq, axis=1, kind="stable")[:, :k]
        return np.take_along_axis(sq, order, axis=1), np.take_along_axis(ix, order, axis=1)
