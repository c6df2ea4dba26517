"""What the loop steps: rows of state (joint angles, the second-order filter, the GO signal's clock) and their parameters.

:class:`LoopState` holds ``n`` independent rows of a :class:`~asmm.control.loop.SensoryMotorLoop`
(the trials of a batch, or the one row of a real-time controller); :class:`RowParameters` the loop
parameters of rows stepped together that differ only in their time scale
(:func:`~asmm.control.loop.advance_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from .settings import LoopParameters

__all__ = ["LoopState", "RowParameters"]


@dataclass
class LoopState:
    """The state of ``n`` independent rows of a loop: joint angles and the second-order filter.

    Attributes
    ----------
    q : ndarray of shape (n, n_dof)
        Joint angles (the coordinates the loop moves) [rad].
    w : ndarray of shape (n, n_dof)
        First stage of the filter [rad/s].
    v : ndarray of shape (n, n_dof)
        Joint velocity, the second stage [rad/s].
    steps : ndarray of int, shape (n,)
        Control steps since each row's target was given: the GO signal's clock.
    closing_rate : ndarray of shape (n,)
        Observed decrease of the distance per radian of the loop's own joint motion [m/rad]
        (NaN before the first observation); used when ``sensitivity > 0``.
    seen : ndarray of shape (n, 2)
        The distance seen at the previous step [m] and the length of that step [rad]
        (NaN when there is none: a new target breaks the series).
    """

    q: np.ndarray
    w: np.ndarray
    v: np.ndarray
    steps: np.ndarray
    closing_rate: np.ndarray = None
    seen: np.ndarray = None

    def __post_init__(self):
        n = self.q.shape[0]
        if self.closing_rate is None:
            self.closing_rate = np.full(n, np.nan)
        if self.seen is None:
            self.seen = np.full((n, 2), np.nan)

    @classmethod
    def at_rest(cls, q) -> "LoopState":
        """Rows at rest at joint angles ``q`` of shape (n, n_dof), their targets just given."""
        q = np.array(q, dtype=np.float64, ndmin=2)
        return cls(q, np.zeros_like(q), np.zeros_like(q), np.zeros(q.shape[0], dtype=np.int64))

    def __len__(self) -> int:
        return self.q.shape[0]

    def rows(self, index) -> "LoopState":
        """Some rows, selected by an integer or boolean index array (a copy)."""
        return LoopState(self.q[index], self.w[index], self.v[index], self.steps[index], self.closing_rate[index],
                         self.seen[index])

    def set_rows(self, index, other: "LoopState") -> None:
        """Write ``other`` into rows ``index``."""
        self.q[index], self.w[index], self.v[index], self.steps[index] = other.q, other.w, other.v, other.steps
        self.closing_rate[index], self.seen[index] = other.closing_rate, other.seen

    def new_target(self) -> None:
        """A new target in every row: the distances seen so far do not compare with the next, the closing rate starts again."""
        self.seen[:] = np.nan
        self.closing_rate[:] = np.nan

    def stop(self, joints) -> None:
        """Zero the filter (velocity and first stage) of some joints in every row."""
        self.w[:, joints] = 0.0
        self.v[:, joints] = 0.0

    def copy(self) -> "LoopState":
        """An independent copy."""
        return LoopState(self.q.copy(), self.w.copy(), self.v.copy(), self.steps.copy(), self.closing_rate.copy(),
                         self.seen.copy())


@dataclass(frozen=True)
class RowParameters:
    """The loop parameters of ``n`` rows stepped together, which differ only in their time scale.

    What an :class:`~asmm.gestures.program.Expressivity` and the synchronisation change
    (:meth:`LoopParameters.time_scaled`) is held per row; the rest is shared.  :func:`~asmm.control.loop.advance_rows`
    and :func:`~asmm.control.loop.gain` take it where they take a :class:`LoopParameters`.

    Attributes
    ----------
    dt, go_exponent, limit_margin, limit_avoidance, sensitivity : float
        Shared by every row (see :class:`LoopParameters`).
    max_speed, stiffness, onset : ndarray of shape (n,)
        Per row [rad/s], [rad/s per unit of error], [s].
    alpha : ndarray of shape (n, 1)
        Per row, the filter's smoothing factor ``1 - exp(-dt / tau)``.
    """

    dt: float
    go_exponent: float
    limit_margin: float
    limit_avoidance: float
    sensitivity: float
    max_speed: np.ndarray
    stiffness: np.ndarray
    onset: np.ndarray
    alpha: np.ndarray

    #: The fields every row must share.
    SHARED = ("dt", "go_exponent", "limit_margin", "limit_avoidance", "sensitivity")

    @classmethod
    def stack(cls, params) -> "RowParameters":
        """The parameters of each row, from a sequence of :class:`LoopParameters`.

        Raises
        ------
        InvalidInputError
            If the rows do not share the fields of :attr:`SHARED`.
        """
        params = list(params)
        first = params[0]
        for name in cls.SHARED:
            values = {getattr(p, name) for p in params}
            if len(values) > 1:
                raise InvalidInputError(f"rows stepped together must share {name}, got {sorted(values)}")
        return cls(**{name: getattr(first, name) for name in cls.SHARED},
                   max_speed=np.array([p.max_speed for p in params]),
                   stiffness=np.array([p.stiffness for p in params]),
                   onset=np.array([p.onset for p in params]),
                   alpha=np.array([[p.alpha] for p in params]))

    @classmethod
    def key(cls, params: LoopParameters) -> tuple:
        """What rows must have in common to be stepped together."""
        return tuple(getattr(params, name) for name in cls.SHARED)
