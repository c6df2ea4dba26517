"""The GRNN kernel estimate (paper section 5.2, equations 3 and 4).

Given the squared weighted distances ``D_i = (x - x_i) W (x - x_i)^T`` to the
``k`` nearest stored samples and their outputs ``d_i``, the estimate is the
Nadaraya-Watson average

    d_hat(x) = sum_i K_i d_i / sum_i K_i,      K_i = exp(-D_i / s(x))     (3), (4)

with the local scale ``s(x) = h^2 * D_k(x)``: ``h`` is the relative bandwidth
and ``D_k(x)`` the squared distance to the k-th neighbour, so ``s`` grows where
samples are sparse and shrinks where they are dense, as section 5.2 asks.
The weights are computed shifted, ``K_i = exp(-(D_i - D_1) / s)``, which leaves
the ratio unchanged and gives the nearest neighbour the weight 1: no weight
underflows to an all-zero sum, whatever the distances.
"""

from __future__ import annotations

import numpy as np

__all__ = ["nadaraya_watson"]

_TINY = np.finfo(np.float64).tiny


def nadaraya_watson(sq_dist: np.ndarray, neighbour_y: np.ndarray, bandwidth: float) -> np.ndarray:
    """Kernel-weighted average of the neighbours' outputs (equations 3-4).

    Assumes checked input: distances sorted ascending along the last axis,
    finite, non-negative; ``bandwidth > 0``.

    Parameters
    ----------
    sq_dist : ndarray of shape (n, k)
        Squared weighted distances to the k nearest samples, ascending.
    neighbour_y : ndarray of shape (n, k, m)
        Outputs of those samples.
    bandwidth : float
        Relative bandwidth ``h``; the local scale is ``h**2 * sq_dist[:, -1]``.

    Returns
    -------
    ndarray of shape (n, m)

    Examples
    --------
    >>> d2 = np.array([[0.0, 1.0]])
    >>> y = np.array([[[1.0], [3.0]]])
    >>> nadaraya_watson(d2, y, 1.0).round(4).tolist()
    [[1.5379]]
    """
    if sq_dist.shape[0] == 1:  # one point (a real-time controller's query): the same arithmetic in fewer steps
        d = sq_dist[0]
        scale = np.maximum(bandwidth * bandwidth * d[-1:], _TINY)  # arrays, as below: the same types whatever h's
        weights = np.exp((d[:1] - d) / scale)
        weights /= weights.sum()
        return (weights @ neighbour_y[0])[None]
    scale = np.maximum(bandwidth * bandwidth * sq_dist[:, -1:], _TINY)  # (n, 1)
    weights = np.exp((sq_dist[:, :1] - sq_dist) / scale)  # (n, k), in [exp(-1/h^2), 1]
    weights /= weights.sum(axis=1, keepdims=True)
    return np.matmul(weights[:, None, :], neighbour_y)[:, 0, :]
