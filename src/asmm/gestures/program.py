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

import numbers
from dataclasses import dataclass, field

import numpy as np

from ..character.arm import check_side, other_side
from ..character.hand import FINGER_NAMES
from ..control.settings import LoopParameters
from ..control.trajectory import SmoothPath
from ..errors import InvalidInputError
from ..kinematics.mirror import mirror_vectors
from ..validation import as_float_array, check_nonnegative, check_positive
from .targets import hand_shape, mirror_label, palm_direction

__all__ = ["Expressivity", "EXPRESSIVITY_PRESETS", "HandTarget", "Gesture", "MotorProgram", "MAX_SECONDS"]

#: Longest time [s] a target's ``at``, a path, a ``hold`` or a ``timeout`` may span.
MAX_SECONDS = 600.0


def _check_items(items, kind, name: str, empty: str) -> tuple:
    """``items`` as a non-empty tuple of ``kind`` objects; ``empty`` is the message when there are none."""
    items = tuple(items)
    bad = [item for item in items if not isinstance(item, kind)]
    if bad:
        raise InvalidInputError(f"{name} must be {kind.__name__} objects, got {bad[0]!r}")
    if not items:
        raise InvalidInputError(empty)
    return items


def _check_path(path) -> np.ndarray:
    """A moving target's rows ``(t, x, y, z)``; the message names the row at fault (``path[2, 0]``)."""
    path = as_float_array(path, "path", shape=(None, 4))
    if path.shape[0] < 1:
        raise InvalidInputError("path must have at least one row (t, x, y, z), got none")
    times = [float(t) for t in path[:, 0]]
    if times[0] != 0:
        raise InvalidInputError(f"path[0, 0] must be equal to 0 (a path starts at t = 0), got {times[0]!r}")
    for k in range(1, len(times)):
        if times[k] <= times[k - 1]:
            raise InvalidInputError(
                f"path[{k}, 0] must be greater than the previous time ({times[k - 1]:g} s), got {times[k]!r}")
    _check_seconds(times[-1], f"path[{len(times) - 1}, 0]")
    return path


def _check_seconds(value, name: str, strict: bool = False) -> float:
    value = check_positive(value, name) if strict else check_nonnegative(value, name)
    if value > MAX_SECONDS:
        raise InvalidInputError(f"{name} must be at most {MAX_SECONDS:g} s, got {value!r}")
    return float(value)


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
    The mapping onto :class:`~asmm.control.settings.LoopParameters` (``s`` speed,
    ``k = 2 ** (2 * (tension - 0.5))``, ``f = 3 ** (2 * (fluidity - 0.5))``)::

        max_speed * s          stiffness * s * k / f
        onset / (s * k)        tau * f / s

    Speed scales every rate of the loop, so the path is the same and only
    time is scaled.  Tension scales the GO signal: how fast it rises and how
    stiff the final approach is.  Fluidity lengthens the filter's time
    constant and lowers the stiffness by the same factor, which keeps the
    product ``stiffness * tau`` (what decides whether the approach overshoots)
    unchanged.  A planned arm movement lasts its neutral duration divided by
    ``s * k / sqrt(f)``, the geometric mean of the GO signal's and the
    stiffness's factors (:meth:`~asmm.character.arm_controller.ArmController.time_scale`):
    a fluid movement is more sustained, a tense one quicker.
    """

    speed: float = 1.0
    tension: float = 0.5
    fluidity: float = 0.5

    def __post_init__(self):
        check_positive(self.speed, "speed")
        for name in ("tension", "fluidity"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 <= value <= 1:
                raise InvalidInputError(f"{name} must be between 0 and 1, got {value!r}")

    def apply(self, params: LoopParameters) -> LoopParameters:
        """The loop parameters of this expressivity, from neutral ones.

        Parameters
        ----------
        params : LoopParameters
            The neutral parameters of a sub-loop.

        Returns
        -------
        LoopParameters
            ``params`` with ``max_speed``, ``stiffness``, ``onset`` and
            ``tau`` changed as in the Notes of the class; the other fields
            are kept.  The neutral expressivity returns them unchanged.
        """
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
        moves along a smooth curve through the rows, passing each at its time
        (:class:`~asmm.control.trajectory.SmoothPath`: a cubic spline in time,
        at rest at the first and last row) and stays at the last one.
    palm : ndarray of shape (3,) or None
        Unit palm normal in the world frame.
    shape : dict of finger name to ndarray (4,), or None
        Finger joint angles [rad].
    label : str
        A description for captions and reports (the place or shape names).
    sync : str or None
        Targets with the same label, handed over at the same time, arrive together.
    rest : bool
        Back to the rest posture: the arm hanging as at the start, joint by
        joint, and the fingers relaxed unless ``shape`` says otherwise; no
        position, path or palm with it.
    expressivity : Expressivity or None
        How this target is reached, in place of its gesture's expressivity (None: the gesture's).
    """

    side: str
    at: float = 0.0
    position: np.ndarray | None = None
    path: np.ndarray | None = None
    palm: np.ndarray | None = None
    shape: dict | None = None
    label: str = ""
    sync: str | None = None
    rest: bool = False
    expressivity: Expressivity | None = None

    def __post_init__(self):
        check_side(self.side)
        if not isinstance(self.rest, bool):
            raise InvalidInputError(f"rest must be True or False, got {self.rest!r}")
        if self.rest:
            if any(v is not None for v in (self.position, self.path, self.palm)):
                raise InvalidInputError("a rest target has no position, path or palm")
            if self.shape is None:
                object.__setattr__(self, "shape", hand_shape("relaxed"))
            if not self.label:
                object.__setattr__(self, "label", "rest")
        object.__setattr__(self, "at", _check_seconds(self.at, "at"))
        if self.position is not None and self.path is not None:
            raise InvalidInputError("a target has either a position or a path, not both")
        if self.position is not None:
            object.__setattr__(self, "position", as_float_array(self.position, "position", shape=(3,)))
        if self.path is not None:
            object.__setattr__(self, "path", _check_path(self.path))
            object.__setattr__(self, "_curve", SmoothPath(self.path))
        if self.palm is not None:
            object.__setattr__(self, "palm", palm_direction(self.palm, self.side))
        if self.shape is not None:
            if not isinstance(self.shape, dict) or set(self.shape) != set(FINGER_NAMES):
                raise InvalidInputError(
                    f"shape must map each of {FINGER_NAMES} to 4 angles [rad] (see hand_shape), got {self.shape!r}"
                )
            object.__setattr__(self, "shape", {
                f: as_float_array(self.shape[f], f"shape[{f!r}]", shape=(4,)) for f in FINGER_NAMES})
        if self.sync is not None and not isinstance(self.sync, str):
            raise InvalidInputError(f"sync must be a string label or None, got {self.sync!r}")
        if self.expressivity is not None and not isinstance(self.expressivity, Expressivity):
            raise InvalidInputError(f"expressivity must be an Expressivity or None, got {self.expressivity!r}")
        if all(v is None for v in (self.position, self.path, self.palm, self.shape)):
            raise InvalidInputError("a target needs at least one of position, path, palm, shape")

    def position_at(self, elapsed: float) -> np.ndarray | None:
        """Target wrist position [m] ``elapsed`` seconds after the target was handed over."""
        if self.path is None:
            return self.position
        return self._curve.point(elapsed)[0]

    @property
    def path_end(self) -> float:
        """When a moving target stops moving, from its hand-over [s] (0 for a fixed one)."""
        return 0.0 if self.path is None else float(self.path[-1, 0])

    @property
    def final_position(self) -> np.ndarray | None:
        """Where the wrist should end [m]: the position, or the last point of the path."""
        return self.position if self.path is None else self.path[-1, 1:]

    @property
    def moving(self) -> bool:
        return self.path is not None and self.path.shape[0] > 1

    def mirrored(self) -> "HandTarget":
        """The same target for the other hand: its mirror image through the body's midline.

        The side is swapped (:func:`~asmm.character.arm.other_side`); the
        position, the points of the path and the palm normal are reflected
        with :func:`~asmm.kinematics.mirror.mirror_vectors`; the time, the
        hand shape, the sync label and the expressivity are kept; the label is adapted with
        :func:`~asmm.gestures.targets.mirror_label` (``chest right far``
        becomes ``chest left far``).

        Returns
        -------
        HandTarget

        Examples
        --------
        >>> right = HandTarget("right", position=[0.2, 0.3, 1.3], palm=[-1.0, 0.0, 0.0], label="chest right near")
        >>> left = right.mirrored()
        >>> left.side, left.position.tolist(), left.palm.tolist(), left.label
        ('left', [-0.2, 0.3, 1.3], [1.0, 0.0, 0.0], 'chest left near')
        """
        path = None
        if self.path is not None:
            path = self.path.copy()
            path[:, 1:] = mirror_vectors(self.path[:, 1:])
        return HandTarget(
            other_side(self.side),
            self.at,
            position=None if self.position is None else mirror_vectors(self.position),
            path=path,
            palm=None if self.palm is None else mirror_vectors(self.palm),
            shape=None if self.shape is None else {finger: angles.copy() for finger, angles in self.shape.items()},
            label=mirror_label(self.label),
            sync=self.sync,
            rest=self.rest,
            expressivity=self.expressivity,
        )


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
        targets = _check_items(self.targets, HandTarget, "targets", f"gesture {self.name!r} has no targets")
        if not isinstance(self.expressivity, Expressivity):
            raise InvalidInputError(f"expressivity must be an Expressivity, got {self.expressivity!r}")
        object.__setattr__(self, "targets", tuple(sorted(targets, key=lambda t: t.at)))
        object.__setattr__(self, "hold", _check_seconds(self.hold, "hold"))
        object.__setattr__(self, "timeout", _check_seconds(self.timeout, "timeout", strict=True))


@dataclass(frozen=True, eq=False)
class MotorProgram:
    """Gestures played one after the other."""

    gestures: tuple
    name: str = ""

    def __post_init__(self):
        gestures = _check_items(self.gestures, Gesture, "gestures", "a motor program needs at least one gesture")
        object.__setattr__(self, "gestures", gestures)
