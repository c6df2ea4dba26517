"""A chain known only by its observed behaviour (no equations, no Jacobian).

ASMM needs nothing more than this: a batched callable that positions the
chain and returns what the sensors see, and the joint limits.
"""

from __future__ import annotations

import numpy as np

from ..validation import as_float_array
from ..errors import InvalidInputError
from .base import ChainBase

__all__ = ["BlackBoxChain"]


def _one_turn(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Infinite limits bounded to one turn: [-pi, pi] for two, a turn from the finite one for one."""
    lower, upper = lower.copy(), upper.copy()
    both = np.isinf(lower) & np.isinf(upper)
    lower[both], upper[both] = -np.pi, np.pi
    low = np.isinf(lower)
    lower[low] = upper[low] - 2 * np.pi
    high = np.isinf(upper)
    upper[high] = lower[high] + 2 * np.pi
    return lower, upper


class BlackBoxChain(ChainBase):
    """Wrap a forward callable ``forward(q) -> end points`` as a chain.

    Parameters
    ----------
    forward : callable
        Maps joint angles of shape (n, n_dof) [rad] to end points of shape (n, 3) (the contract:
        batched); with ``batched=False``, one configuration (n_dof,) to one end point (3,),
        called row by row.
    lower, upper : array_like of shape (n_dof,)
        Joint limits [rad]; or ``lower`` of shape (n_dof, 2), ``[lower, upper]`` per joint, and no
        ``upper``.  An infinite limit (a continuous joint) is bounded to one turn: ``[-pi, pi]``
        when both are infinite, a turn from the finite one otherwise.
    name : str
        A name for the chain.
    batched : bool
        Whether ``forward`` takes a batch of configurations (True, fast) or one (False).

    Raises
    ------
    InvalidInputError
        If ``forward`` is not callable, the limits are inconsistent, or a
        probe call does not return finite points of shape (n, 3).

    Examples
    --------
    >>> import numpy as np
    >>> def planar(q):
    ...     c = np.cumsum(q, axis=1)
    ...     return np.stack([np.cos(c).sum(1), np.sin(c).sum(1), 0 * c[:, 0]], axis=1)
    >>> chain = BlackBoxChain(planar, lower=[-2, -2, -2], upper=[2, 2, 2])
    >>> chain.forward([0.0, 0.0, 0.0]).tolist()
    [3.0, 0.0, 0.0]
    """

    has_jacobian = False

    def __init__(self, forward, lower, upper=None, name: str = "black-box chain", batched: bool = True):
        if not callable(forward):
            raise InvalidInputError(f"forward must be callable, got {forward!r}")
        if not isinstance(batched, (bool, np.bool_)):
            raise InvalidInputError(f"batched must be True or False, got {batched!r}")
        self.batched = bool(batched)
        if upper is None:
            pairs = np.asarray(lower, dtype=object)
            if pairs.ndim != 2 or pairs.shape[1] != 2:
                raise InvalidInputError(f"lower must have shape (n_dof, 2) when upper is not given, got shape {pairs.shape}")
            lower, upper = pairs[:, 0], pairs[:, 1]
        lower = as_float_array(lower, "lower", ndim=1, finite=False)
        upper = as_float_array(upper, "upper", shape=lower.shape, finite=False)
        if np.isnan(lower).any() or np.isnan(upper).any():
            raise InvalidInputError("lower and upper must be numbers or infinities, got NaN")
        lower, upper = _one_turn(lower, upper)
        if lower.size < 1:
            raise InvalidInputError("lower must have at least one joint, got an empty array")
        if np.any(lower >= upper):
            bad = int(np.argmax(lower >= upper))
            raise InvalidInputError(
                f"lower must be < upper for every joint, got lower={lower[bad]} >= upper={upper[bad]} at joint {bad}"
            )
        self._forward = forward
        self.lower = lower
        self.upper = upper
        self.n_dof = lower.size
        self.name = name
        probe = np.stack([lower, upper, 0.5 * (lower + upper)])
        try:
            self._call(probe)
        except InvalidInputError:
            raise
        except Exception as error:  # the user's own code failed on the probe
            hint = " (it must take a batch of shape (n, n_dof), or pass batched=False)" if self.batched else ""
            raise InvalidInputError(f"forward failed on a probe of shape {probe.shape}{hint}: "
                                    f"{type(error).__name__}: {error}") from error

    def _call(self, q: np.ndarray) -> np.ndarray:
        if self.batched:
            out = np.asarray(self._forward(q), dtype=np.float64)
        else:
            out = np.array([np.asarray(self._forward(row), dtype=np.float64) for row in q])
        if out.shape != (q.shape[0], 3):
            hint = ("; a forward that takes one configuration needs batched=False" if self.batched
                    else f" (a point of shape (3,) per configuration of shape ({self.n_dof},))")
            raise InvalidInputError(
                f"forward must return an array of shape (n, 3) for q of shape (n, {self.n_dof}), "
                f"got {out.shape} for n={q.shape[0]}{hint}"
            )
        if not np.all(np.isfinite(out)):
            raise InvalidInputError("forward must return finite end points, got NaN or infinity")
        return out

    def forward(self, q) -> np.ndarray:
        """End points of the chain.

        Parameters
        ----------
        q : array_like of shape (n_dof,) or (n, n_dof)
            Joint angles [rad].

        Returns
        -------
        ndarray of shape (3,) or (n, 3)
        """
        qa, single = self._q(q)
        out = self._call(qa)
        return out[0] if single else out
