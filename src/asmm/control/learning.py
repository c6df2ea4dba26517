"""The naive GRNN learning algorithm of ASMM (paper section 5.3).

Initialisation: a small ``epsilon``, a number of samples ``N``, ``i = 0``.

1. Draw a state ``q`` at random within the joint limits and observe ``a = M(q)``.
2. Draw a small normalised change ``d_i`` (a unit vector in joint space), move
   the chain to ``q + step * d_i`` and observe the normalised change of the
   sensory output ``da = (M(q + step d_i) - a) / |M(q + step d_i) - a|``.
3. Estimate ``d_hat = f(q, da)`` with the current memory (equations 3, 4).
4. If ``|d_hat - d_i| > epsilon``, store ``([q, da], d_i)`` as a new neuron and increment ``i``.
5. Loop to 1 while ``i < N``.

Step 4 compares joint changes, and a redundant chain reaches the same sensory change
``da`` with many joint changes: the estimate is the mean of its neighbours' random
``d_i``, so it misses any single one of them by more than a small ``epsilon`` and every
candidate is stored (on a 7-DOF arm, ``n_candidates == n_samples``).
``LearningSettings(novelty="sensory")`` asks instead what the estimate *does*: the chain
is moved by ``step`` along the estimate and the candidate stored when the observed
sensory change misses ``da`` by more than ``epsilon`` (one more probe of the chain per
candidate; still no Jacobian).

The memory only grows, so the map learned up to any ``n < N`` is the first
``n`` samples of the map learned up to ``N``.

Candidates are processed in batches without changing the algorithm: a batch
is estimated against the memory as it was before the batch, and a candidate
whose k-th neighbour is farther than some earlier candidate *of the same
batch* is estimated again, in order, with the accepted ones among them — so
the result is the same, sample for sample, as one candidate at a time.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InvalidInputError
from ..memory import GRNNRegressor, nadaraya_watson
from ..validation import check_chain, check_rng
from .learned_map import ASMMMap
from .settings import LearningSettings

__all__ = ["learn_asmm_map", "draw_candidates", "joint_sensitivity"]


#: The learning gives up, naming ``epsilon``, after this many candidates per neuron asked for
#: (a 7-joint arm stores about every candidate, a robot with the sensory test about one in two).
MAX_CANDIDATES_PER_SAMPLE = 200


def draw_candidates(chain, n: int, step: float, rng: np.random.Generator):
    """Steps 1 and 2 of the algorithm for ``n`` candidates.

    The sign of a component of ``d_i`` is flipped where ``q + step d_i``
    would leave the joint limits; candidates whose probe does not move the
    end point at all are dropped.

    Returns
    -------
    x : ndarray of shape (m, n_dof + 3)
        ``[q, da]`` [rad, unitless].
    d : ndarray of shape (m, n_dof)
        Unit joint-space changes.
    """
    q = rng.uniform(chain.lower, chain.upper, size=(n, chain.n_dof))
    d = rng.standard_normal((n, chain.n_dof))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    probe = q + step * d
    outside = (probe < chain.lower) | (probe > chain.upper)
    d = np.where(outside, -d, d)
    moved = chain.forward(q + step * d) - chain.forward(q)
    length = np.linalg.norm(moved, axis=1)
    ok = length > 1e-12
    da = moved[ok] / length[ok, None]
    return np.hstack([q[ok], da]), d[ok]


#: Random states probed per joint by :func:`joint_sensitivity`.
SENSITIVITY_PROBES = 1000


def joint_sensitivity(chain, step: float, rng: np.random.Generator) -> np.ndarray:
    """How much each joint moves the end point, relative to the others: shape (n_dof,), mean 1.

    For :data:`SENSITIVITY_PROBES` random states within the limits, each joint alone is moved by
    ``step`` (back from a limit when forward would cross it) and the end point's displacement
    observed: the mean displacement per radian of each joint over the mean of all joints (no
    Jacobian: only ``forward``).  A chain whose joints move nothing gives ones.
    """
    n = chain.n_dof
    q = rng.uniform(chain.lower, chain.upper, size=(SENSITIVITY_PROBES, n))
    a = chain.forward(q)
    moved = np.empty(n)
    for j in range(n):
        probe = q.copy()
        forward = probe[:, j] + step <= chain.upper[j]
        probe[:, j] += np.where(forward, step, -step)
        moved[j] = np.mean(np.linalg.norm(chain.forward(probe) - a, axis=1)) / step
    mean = moved.mean()
    return moved / mean if mean > 0 else np.ones(n)


def learn_asmm_map(chain, settings: LearningSettings | None = None, rng=None, progress=None) -> ASMMMap:
    """Grow an ASMM map with the naive GRNN learning algorithm.

    Parameters
    ----------
    chain : chain
        Any chain with ``n_dof``, ``lower``, ``upper`` and a batched ``forward``;
        no Jacobian is used.
    settings : LearningSettings, optional
    rng : numpy.random.Generator, int or None
    progress : callable, optional
        Called as ``progress(n_stored, n_samples)`` after every batch.

    Returns
    -------
    ASMMMap
    """
    check_chain(chain)
    settings = LearningSettings() if settings is None else settings
    if not isinstance(settings, LearningSettings):
        raise InvalidInputError(f"settings must be a LearningSettings, got {settings!r}")
    rng = check_rng(rng)
    if settings.joint_scale == "sensitivity":
        settings = replace(settings, joint_scale=tuple(joint_sensitivity(chain, settings.step, rng)))
    model = settings.regressor(chain.n_dof)
    sqrt_w = np.sqrt(model.feature_weights)
    k, eps, target = settings.n_neighbors, settings.epsilon, settings.n_samples
    if settings.novelty == "sensory":
        def miss_of(x, d, estimate):
            return _sensory_miss(chain, x, estimate, settings.step)
    else:
        def miss_of(x, d, estimate):
            return np.linalg.norm(estimate - d, axis=1)
    stored_x, stored_d = [], []
    n_stored = n_candidates = 0

    def store(xs, ds):
        nonlocal n_stored
        if n_stored:
            model.partial_fit(xs, ds)
        else:
            model.fit(xs, ds)
        stored_x.append(xs)
        stored_d.append(ds)
        n_stored += xs.shape[0]

    while n_stored < target:
        x, d = draw_candidates(chain, settings.batch_size, settings.step, rng)
        start = 0
        if n_stored < k:  # too few neurons for an estimate: the first ones are kept as they come
            start = min(k - n_stored, x.shape[0], target - n_stored)
            store(x[:start], d[:start])
        if n_stored >= k and n_stored < target and start < x.shape[0]:
            needed = target - n_stored
            keep = _novel(model, x[start:], d[start:], sqrt_w, eps, settings.bandwidth, miss_of)
            accepted = np.flatnonzero(keep)[:needed]
            used = accepted[-1] + 1 if accepted.size == needed else x.shape[0] - start
            n_candidates += int(used)
            if accepted.size:
                store(x[start:][accepted], d[start:][accepted])
        n_candidates += start
        if progress is not None:
            progress(n_stored, target)
        if n_stored < target and n_candidates > MAX_CANDIDATES_PER_SAMPLE * target:
            raise InvalidInputError(
                f"epsilon must let the learning store n_samples={target:,} neurons, got {eps:g}: after "
                f"{n_candidates:,} candidates ({MAX_CANDIDATES_PER_SAMPLE} per neuron asked for) only {n_stored:,} "
                "were new by more than epsilon; lower it")
    return ASMMMap(
        inputs=np.concatenate(stored_x),
        outputs=np.concatenate(stored_d),
        lower=np.asarray(chain.lower, dtype=float),
        upper=np.asarray(chain.upper, dtype=float),
        settings=settings,
        n_candidates=int(n_candidates),
        chain_name=str(getattr(chain, "name", "chain")),
        joint_names=tuple(getattr(chain, "joint_names", ()) or ()),
        chain_source=_source(chain),
    )


def _source(chain) -> dict | None:
    """Where ``chain`` was read from (its ``source``), with the digest of its geometry: what a map records."""
    source = getattr(chain, "source", None)
    if source is None:
        return None
    return {**source, "geometry": chain.geometry_digest()} if hasattr(chain, "geometry_digest") else dict(source)


def _sensory_miss(chain, x: np.ndarray, estimate: np.ndarray, step: float) -> np.ndarray:
    """How far the sensory change of a probe along each estimate is from the candidate's ``da``, shape (m,).

    ``x`` holds ``[q, da]`` (m, n_dof + 3); the chain is moved from ``q`` by ``step`` along the
    unit estimate (within the limits) and the unit end-point change compared with ``da``.
    An estimate that moves nothing misses by 2, the most two unit vectors can.
    """
    n = chain.n_dof
    q, da = x[:, :n], x[:, n:]
    length = np.linalg.norm(estimate, axis=1, keepdims=True)
    unit = estimate / np.where(length > 1e-12, length, 1.0)
    probe = np.clip(q + step * unit, chain.lower, chain.upper)
    moved = chain.forward(probe) - chain.forward(q)
    size = np.linalg.norm(moved, axis=1, keepdims=True)
    seen = moved / np.where(size > 1e-12, size, 1.0)
    miss = np.linalg.norm(seen - da, axis=1)
    return np.where((length[:, 0] > 1e-12) & (size[:, 0] > 1e-12), miss, 2.0)


#: A batch whose first estimates store at least this share of its candidates has its dependent
#: candidates decided all at once first (see ``_decide_at_once``).
_ALL_STORED = 0.9


def _decide_at_once(dependent, near, keep, sq, idx, y, pair, x, d, eps, bandwidth, miss_of) -> int:
    """Decide the ``dependent`` candidates of a batch at once, as if each earlier decision stood as it is (in place).

    Where no decision changes, they are those of one candidate at a time: a redundant arm stores
    every candidate, and one pass decides the batch.  Otherwise the decisions up to the first that
    changed are final (each was made on final ones) and kept.

    Returns
    -------
    int
        How many of ``dependent`` are decided: all, or up to and including the first that changed.
    """
    k = sq.shape[1]
    seen = near[dependent] & keep  # (r, m): the stored earlier candidates among each one's k nearest
    has = seen.any(axis=1)
    if not has.any():
        return dependent.size
    rows, seen = dependent[has], seen[has]
    all_sq = np.concatenate([sq[rows], np.where(seen, pair[rows], np.inf)], axis=1)  # (r, k + m)
    order = np.argsort(all_sq, axis=1, kind="stable")[:, :k]  # the tree's neighbours first among equals
    neighbour_y = np.where((order < k)[..., None], y[np.take_along_axis(idx[rows], np.minimum(order, k - 1), axis=1)],
                           d[np.maximum(order - k, 0)])
    est = nadaraya_watson(np.take_along_axis(all_sq, order, axis=1), neighbour_y, bandwidth)
    decided = miss_of(x[rows], d[rows], est) > eps
    changed = np.flatnonzero(decided != keep[rows])
    if not changed.size:
        keep[rows] = decided
        return dependent.size
    stop = changed[0]
    keep[rows[: stop + 1]] = decided[: stop + 1]
    return int(np.searchsorted(dependent, rows[stop], side="right"))


def _novel(model: GRNNRegressor, x: np.ndarray, d: np.ndarray, sqrt_w: np.ndarray, eps: float, bandwidth: float, miss_of) -> np.ndarray:
    """Steps 3-4 for a batch, as if its candidates came one at a time: which are stored.

    ``miss_of(x, d, estimate)`` is the novelty of each candidate (m,), compared with ``eps``.
    """
    sq, idx = model.kneighbors(x)  # against the memory before the batch
    y = model.stored_y_
    estimate = nadaraya_watson(sq, y[idx], bandwidth)
    keep = miss_of(x, d, estimate) > eps
    xs = x * sqrt_w
    pair = np.einsum("id,id->i", xs, xs)[:, None] + np.einsum("jd,jd->j", xs, xs)[None, :] - 2.0 * xs @ xs.T
    pair = np.maximum(pair, 0.0)
    # candidate j may see an earlier candidate i < j among its k nearest
    near = np.tril(pair < sq[:, -1:], k=-1)
    dependent = np.flatnonzero(near.any(axis=1))
    k = sq.shape[1]
    if keep.mean() >= _ALL_STORED:  # (a redundant arm) try deciding every dependent candidate at once
        first = _decide_at_once(dependent, near, keep, sq, idx, y, pair, x, d, eps, bandwidth, miss_of)
        dependent = dependent[first:]
    for j in dependent:  # in order, so every earlier decision is final
        earlier = np.flatnonzero(near[j] & keep)
        earlier = earlier[earlier < j]
        if not earlier.size:
            continue  # its estimate and decision stand
        all_sq = np.concatenate([sq[j], pair[j, earlier]])
        all_y = np.concatenate([y[idx[j]], d[earlier]])
        order = np.argsort(all_sq, kind="stable")[:k]
        est = nadaraya_watson(all_sq[order][None], all_y[order][None], bandwidth)[0]
        keep[j] = miss_of(x[j:j + 1], d[j:j + 1], est[None])[0] > eps
    return keep
