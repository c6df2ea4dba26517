"""The tracking of a planned wrist trajectory with no Jacobian: what the steps observe, paths joined, the way out of rest.

The wrist of an :class:`~asmm.character.arm_controller.ArmController` follows a planned trajectory
(:mod:`asmm.control.trajectory`).  Its loop sees only the wrist's position: :class:`StepObserver`
keeps what the last steps showed (the wrist's displacement per radian of the position joints, and the
miss of the direction asked of the map), :func:`tracking_gain` is the gain of its feedback,
:func:`joined_path` joins a path from where the wrist is, and :func:`way_out_of_rest` finds the
joint-space way out of the rest posture on a copy of the arm.
"""

from __future__ import annotations

import numpy as np

from ..control.settings import LoopParameters
from ..control.trajectory import ArcTimedPath, minimum_jerk
from .arm import POSITION_JOINTS
from .parameters import (ARM_PARAMETERS, CORRECTION_ALIGNMENT, CORRECTION_LEAK, DIRECTION_CORRECTION, GAIN_RANGE,
                         LEAVE_BLEND, SENSITIVITY_RANGE, SENSITIVITY_SMOOTHING, TRACKING_GAIN)

__all__ = ["StepObserver", "tracking_gain", "joined_path", "way_out_of_rest"]


def tracking_gain(params: LoopParameters, neutral: LoopParameters) -> float:
    """The gain of the tracking [1/s] for the position loop's ``params``: :data:`~asmm.character.parameters.TRACKING_GAIN`
    scaled by the expressivity's stiffness (theirs over the ``neutral`` one, within
    :data:`~asmm.character.parameters.GAIN_RANGE`), at most 0.5 / dt."""
    factor = params.stiffness / neutral.stiffness
    return min(TRACKING_GAIN * min(max(factor, GAIN_RANGE[0]), GAIN_RANGE[1]), 0.5 / params.dt)


class StepObserver:
    """What the tracking has seen of its own steps: the wrist's sensitivity and the direction's miss.

    Attributes
    ----------
    sensitivity : float
        The observed wrist displacement per radian of the position joints [m/rad], within
        :data:`~asmm.character.parameters.SENSITIVITY_RANGE` (the tracking's step size).
    correction : ndarray of shape (3,)
        Added to the unit direction asked of the map: its observed error, integrated
        (:data:`~asmm.character.parameters.DIRECTION_CORRECTION`).
    asked : ndarray of shape (3,) or None
        The unit wrist direction asked at the last step (None when none was: the last millimetres, a
        joint-space way).
    """

    def __init__(self):
        self.asked = None
        self.new_movement()

    def new_movement(self) -> None:
        """Forget what the last movement's end saw (it says little of a new one)."""
        self.sensitivity = ARM_PARAMETERS.sensitivity
        self.correction = np.zeros(3)

    def observe(self, shift: np.ndarray, moved: float) -> None:
        """After a step that moved the position joints by ``moved`` [rad]: the wrist moved by ``shift`` [m], shape (3,).

        The sensitivity follows the observed displacement per radian; the correction the miss of the
        direction asked, unless the observed direction is further than
        :data:`~asmm.character.parameters.CORRECTION_ALIGNMENT` from it (a direction the arm cannot
        take, near a singular posture, a stop or the body, is no bias of the map).
        """
        length = float(np.sqrt(shift @ shift))
        lo, hi = SENSITIVITY_RANGE
        self.sensitivity = min(max(self.sensitivity + SENSITIVITY_SMOOTHING * (length / moved - self.sensitivity), lo), hi)
        if length > 1e-5 and self.asked is not None:
            seen_direction = shift / length
            gain = DIRECTION_CORRECTION if float(self.asked @ seen_direction) > CORRECTION_ALIGNMENT else 0.0
            self.correction = np.clip((1.0 - CORRECTION_LEAK) * self.correction
                                      + gain * (self.asked - seen_direction), -0.5, 0.5)


def joined_path(path, offset: np.ndarray, duration: float, elapsed: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The point [m] and velocity [m/s] of a path joined from the wrist, ``elapsed`` seconds after it was given.

    Parameters
    ----------
    path : callable
        ``elapsed [s] -> position [m]``, shape (3,).
    offset : ndarray of shape (3,)
        The wrist's offset from the path's start when it was given [m]: faded out as minimum jerk over ``duration``.
    duration : float
        How long the joining takes [s].
    elapsed : float
        Time since the path was given [s].
    dt : float
        The control period [s] (the path's velocity is a central difference over it).
    """
    h = 0.5 * dt
    ahead = np.asarray(path(elapsed + h), dtype=np.float64)
    behind = np.asarray(path(max(elapsed - h, 0.0)), dtype=np.float64)
    point = np.asarray(path(elapsed), dtype=np.float64)
    velocity = (ahead - behind) / (elapsed + h - max(elapsed - h, 0.0))
    s, ds, _ = minimum_jerk(elapsed / duration)
    return point + (1.0 - s) * offset, velocity - (ds / duration) * offset


def way_out_of_rest(twin, target: np.ndarray, params: LoopParameters, duration: float, clock: float):
    """The way out of the rest posture to ``target``, found on ``twin``, or None if the twin does not get there.

    From the rest posture the straight line is a way the map gives poorly (the hanging arm can
    only swing forward at first: its first steps go well away from the direction asked), so
    the loop runs ahead on a copy of the arm (the internal model, as the synchronisation's dry
    run), and the arm follows a smooth way in joint space to the posture the copy ends in, through
    a middle drawn half-way from the copy's own (:data:`~asmm.character.parameters.LEAVE_BLEND`), the
    wrist's speed along it timed as minimum jerk over the plan's duration
    (:class:`~asmm.control.trajectory.ArcTimedPath`).

    Parameters
    ----------
    twin : ArmController
        A copy of the arm (:meth:`~asmm.character.arm_controller.ArmController.copy`), run ahead here.
    target : ndarray of shape (3,)
        The wrist's target [m].
    params : LoopParameters
        The position loop's parameters for the reach.
    duration : float
        The plan's duration [s].
    clock : float
        The arm's control time now [s], where the way starts.

    Returns
    -------
    ArcTimedPath or None
        Over the position joints.
    """
    twin.leave_rest = False
    twin.set_position(target, params)
    angles = [twin.q[POSITION_JOINTS].copy()]
    for _ in range(int(np.ceil((duration + 1.0) / params.dt))):
        twin.step()
        angles.append(twin.q[POSITION_JOINTS].copy())
        if twin.position_reached():
            break
    if not twin.position_distance() < params.tolerance:
        return None
    angles = np.array(angles)
    start, goal = angles[0], angles[-1]
    # the middle of the copy's way, drawn towards the middle of the joint-space line (its wobbles smoothed out)
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(twin.wrist.forward(angles), axis=0), axis=1))]
    middle = angles[int(np.searchsorted(arc, 0.5 * arc[-1]))]
    way = np.stack([start, LEAVE_BLEND * middle + (1.0 - LEAVE_BLEND) * 0.5 * (start + goal), goal])
    return ArcTimedPath(way, twin.wrist.forward, clock, duration)
