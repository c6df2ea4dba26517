"""Motor programs (paper section 7, figure 10): gestures as sequences of timed targets.

A :class:`MotorProgram` is a sequence of :class:`Gesture` played one after the
other.  A gesture holds :class:`HandTarget` s, each handed to the controllers
of one hand (its arm and its five fingers) at a time ``at`` counted from the
start of the gesture:

* **co-articulation**: a target is taken up at its time whether or not the
  previous target of the same hand has been reached, so a target given early
  bends the path towards it while the hand is still moving;
* **synchronisation**: the arm and the fingers of one target always arrive
  together, and targets that share a ``sync`` label (typically the two hands)
  arrive together too: the scheduler slows the faster chains down;
* **moving targets**: a target may be a ``path`` of timed positions, tracked
  as it moves.

:class:`Expressivity` (speed, tension, fluidity) changes how the loops move,
not where they go; see :meth:`Expressivity.apply`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validation import check_nonnegative, check_positive
from ..control.loop import LoopParameters
from ..errors import InvalidInputError

__all__ = ["Expressivity", "EXPRESSIVITY_PRESETS", "HandTarget", "Gesture", "MotorProgram"]


@dataclass(frozen=True)
class Expressivity:
    """How a gesture is played.

    Parameters
    ----------
    speed : float
        Time scale, > 0: 2 plays the same movement in about half the time.
    tension : float
        In [0, 1]: a tense movement starts more abruptly and stops more sharply.
    fluidity : float
        In [0, 1]: a fluid movement is smoothed more by the filter (and lags more).

    Notes
    -----
    The mapping onto :class:`~asmm.control.loop.LoopParameters` (``s`` speed,
    ``k = 2 ** (2 * (tension - 0.5))``, ``f = 3 ** (2 * (fluidity - 0.5))``)::

        max_speed * s          stiffness * s * k / f
        onset / (s * k)        tau * f / s

    Speed scales every rate of the loop, so the path is the same and only
    time is scaled.  Tension scales the GO signal: how fast it rises and how
    stiff the final approach is.  Fluidity lengthens the filter's time
    constant and lowers the stiffness by the same factor, which keeps the
    product ``stiffness * tau`` (what decides whether the approach overshoots)
    unchanged.
    """

    speed: float = 1.0
    tension: float = 0.5
    fluidity: float = 0.5

    def __post_init__(self):
        check_positive(self.speed, "speed")
        for name in ("tension", "fluidity"):
            value = getattr(self, name)
            check_nonnegative(value, name)
            if value > 1:
                raise InvalidInputError(f"{name} must be between 0 and 1, got {value!r}")

    def apply(self, params: LoopParameters) -> LoopParameters:
        """The loop parameters of this expressivity, from neutral ones."""
        s = self.speed
        k = 2.0 ** (2.0 * (self.tension - 0.5))
        f = 3.0 ** (2.0 * (self.fluidity - 0.5))
        return params.replace(
            max_speed=params.max_speed * s,
            stiffness=params.stiffness * s * k / f,
            onset=params.onset / (s * k),
            tau=params.tau * f / s,
        )


#: Named expressivities.
EXPRESSIVITY_PRESETS = {
    "neutral": Expressivity(),
    "calm": Expressivity(speed=0.7, tension=0.3, fluidity=0.7),
    "energetic": Expressivity(speed=1.5, tension=0.75, fluidity=0.3),
}


@dataclass(frozen=True, eq=False)
class HandTarget:
    """A target for one hand: any of a wrist position, a palm orientation and a hand shape.

    Attributes
    ----------
    side : {"right", "left"}
    at : float
        When the target is handed over, from the start of its gesture [s].
    position : ndarray of shape (3,) or None
        Wrist position in the world frame [m].
    path : ndarray of shape (m, 4) or None
        A moving target instead of ``position``: rows ``(t, x, y, z)``, ``t``
        increasing from 0 [s] relative to ``at``, positions [m]; the target
        moves linearly between rows and stays at the last one.
    palm : ndarray of shape (3,) or None
        Unit palm normal in the world frame.
    shape : dict of finger name to ndarray (4,), or None
        Finger joint angles [rad].
    label : str
        A description for captions and reports (the place or shape names).
    sync : str or None
        Targets with the same label, handed over at the same time, arrive together.
    """

    side: str
    at: float = 0.0
    position: np.ndarray | None = None
    path: np.ndarray | None = None
    palm: np.ndarray | None = None
    shape: dict | None = None
    label: str = ""
    sync: str | None = None

    def __post_init__(self):
        if self.side not in ("right", "left"):
            raise InvalidInputError(f"side must be 'right' or 'left', got {self.side!r}")
        check_nonnegative(self.at, "at")
        if self.position is not None and self.path is not None:
            raise InvalidInputError("a target has either a position or a path, not both")
        if self.path is not None:
            path = np.asarray(self.path, dtype=float)
            if path.ndim != 2 or path.shape[1] != 4 or path.shape[0] < 1 or not np.all(np.isfinite(path)):
                raise InvalidInputError(f"path must be finite rows (t, x, y, z), got shape {path.shape}")
            if path[0, 0] != 0 or np.any(np.diff(path[:, 0]) <= 0):
                raise InvalidInputError("path times must start at 0 and increase")
            object.__setattr__(self, "path", path)
        if all(v is None for v in (self.position, self.path, self.palm, self.shape)):
            raise InvalidInputError("a target needs at least one of position, path, palm, shape")

    def position_at(self, elapsed: float) -> np.ndarray | None:
        """Target wrist position [m] ``elapsed`` seconds after the target was handed over."""
        if self.path is None:
            return self.position
        t = self.path[:, 0]
        return np.array([np.interp(elapsed, t, self.path[:, i]) for i in (1, 2, 3)])

    @property
    def moving(self) -> bool:
        return self.path is not None and self.path.shape[0] > 1


@dataclass(frozen=True, eq=False)
class Gesture:
    """Targets played together, with one expressivity.

    Attributes
    ----------
    name : str
    targets : tuple of HandTarget
    expressivity : Expressivity
    hold : float
        Time kept after the last chain arrives, before the next gesture [s].
    timeout : float
        Longest time a target is pursued before the gesture goes on anyway [s].
    """

    name: str
    targets: tuple
    expressivity: Expressivity = field(default_factory=Expressivity)
    hold: float = 0.4
    timeout: float = 6.0

    def __post_init__(self):
        object.__setattr__(self, "targets", tuple(sorted(self.targets, key=lambda t: t.at)))
        if not self.targets:
            raise InvalidInputError(f"gesture {self.name!r} has no targets")
        check_nonnegative(self.hold, "hold")
        check_positive(self.timeout, "timeout")


@dataclass(frozen=True, eq=False)
class MotorProgram:
    """Gestures played one after the other."""

    gestures: tuple
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "gestures", tuple(self.gestures))
        if not self.gestures:
            raise InvalidInputError("a motor program needs at least one gesture")
