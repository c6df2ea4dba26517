"""What every chain offers, whether its equations are known or not.

A chain has ``n_dof`` joints with limits ``lower`` and ``upper`` [rad] and a
batched forward map ``forward(q) -> end points``.  Only chains whose
equations are known also have ``jacobian(q)`` (``has_jacobian`` is True).
"""

from __future__ import annotations

import numpy as np

from ..validation import as_points, check_int, check_rng

__all__ = ["ChainBase"]


class ChainBase:
    """Shared helpers for chains; subclasses define ``n_dof``, ``lower``, ``upper``, ``forward``."""

    n_dof: int
    lower: np.ndarray
    upper: np.ndarray

    def _q(self, q) -> tuple[np.ndarray, bool]:
        return as_points(q, "q", self.n_dof)

    def workspace_radius(self, n: int = 2000) -> float:
        """The radius of the chain's workspace [m]: the largest distance of the end point from its centre.

        Estimated from ``n`` states drawn uniformly within the limits with a fixed seed (the same
        number every call): the end points' centroid, then the largest distance from it.  Computed
        once per chain and ``n`` (a loop with a relative tolerance asks at every new target).
        """
        n = check_int(n, "n", minimum=1)
        known = self.__dict__.setdefault("_workspace_radii", {})  # chains are immutable (KinematicChain is frozen)
        if n not in known:
            q = np.random.default_rng(0).uniform(self.lower, self.upper, size=(n, self.n_dof))
            ends = np.asarray(self.forward(q), dtype=np.float64)
            known[n] = float(np.max(np.linalg.norm(ends - ends.mean(axis=0), axis=1)))
        return known[n]

    def clip(self, q) -> np.ndarray:
        """``q`` clipped to the joint limits.

        Parameters
        ----------
        q : array_like of shape (n_dof,) or (n, n_dof)
            Joint angles [rad].

        Returns
        -------
        ndarray of the same shape [rad]
        """
        qa, single = self._q(q)
        out = np.clip(qa, self.lower, self.upper)
        return out[0] if single else out

    def random_configurations(self, n: int, rng=None) -> np.ndarray:
        """Configurations drawn uniformly within the joint limits.

        Parameters
        ----------
        n : int
            How many.
        rng : numpy.random.Generator, int or None
            Source of randomness.

        Returns
        -------
        ndarray of shape (n, n_dof) [rad]
        """
        n = check_int(n, "n", minimum=0)
        return check_rng(rng).uniform(self.lower, self.upper, size=(n, self.n_dof))
