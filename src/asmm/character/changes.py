"""Changes of the body for adaptation experiments: the 7-DOF arm preset, altered.

Each change gives a chain that the controllers drive as the body they now have:

* ``rotation``: the sensed hand displacement is rotated by 30 deg about the
  vertical (the visuomotor rotation of Krakauer et al., J. Neurosci. 20(23),
  2000): the sensed end point is ``c + R (M(q) - c)`` with ``c`` the shoulder
  and ``R`` the turn about ``z``, so every displacement is seen turned by ``R``;
  the arm itself is unchanged (a :class:`~asmm.kinematics.blackbox.BlackBoxChain`,
  no Jacobian);
* ``forearm``: the forearm 20 % longer;
* ``tool``: a 15 cm tool held in the hand along its axis, its tip the end point;
* ``stiff-elbow``: the elbow's range of motion halved about its middle
  (37.5 to 112.5 deg instead of 0 to 150 deg).

The altered chains are built from the preset's own parameters
(:func:`~asmm.character.arm.human_arm`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.blackbox import BlackBoxChain
from ..kinematics.chain import KinematicChain
from .arm import check_arm

__all__ = ["BODY_CHANGES", "changed_arm", "ROTATION_DEG", "FOREARM_GAIN", "TOOL_LENGTH", "ELBOW_RANGE_FACTOR"]

#: The body changes, in the order experiments run them.
BODY_CHANGES = ("rotation", "forearm", "tool", "stiff-elbow")
#: Turn of the sensed hand displacement about the vertical [deg].
ROTATION_DEG = 30.0
#: Forearm length factor of ``forearm``.
FOREARM_GAIN = 1.2
#: Length of the tool of ``tool`` [m].
TOOL_LENGTH = 0.15
#: Factor of the elbow's range of ``stiff-elbow``.
ELBOW_RANGE_FACTOR = 0.5

_ELBOW = 3
_FOREARM_OFFSET = 5


def _turn_z(degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def changed_arm(arm: KinematicChain, change: str):
    """The arm ``arm`` with one body change.

    Parameters
    ----------
    arm : KinematicChain
        A 7-DOF arm of :func:`~asmm.character.arm.human_arm`.
    change : str
        One of :data:`BODY_CHANGES`.

    Returns
    -------
    chain
        A :class:`KinematicChain` (``forearm``, ``tool``, ``stiff-elbow``) or a
        :class:`BlackBoxChain` whose ``forward`` is the sensed end point (``rotation``),
        with the arm's joint names and its name: the changed body is the same arm, altered,
        and the arm's map is meant to drive it (a map is refused on a chain of another name).

    Raises
    ------
    InvalidInputError
        If ``change`` is unknown or ``arm`` is not an arm preset.

    Examples
    --------
    >>> from asmm import human_arm
    >>> arm = human_arm()
    >>> q = np.radians([40.0, 10.0, 0.0, 80.0, 0.0, 0.0, 0.0])
    >>> shoulder = arm.base[:3, 3]
    >>> d0, d1 = arm.forward(q) - shoulder, changed_arm(arm, "rotation").forward(q) - shoulder
    >>> round(float(np.degrees(np.arctan2(d1[1], d1[0]) - np.arctan2(d0[1], d0[0]))), 6)
    30.0
    """
    check_arm(arm)
    if change not in BODY_CHANGES:
        raise InvalidInputError(f"change must be one of {BODY_CHANGES}, got {change!r}")
    name = arm.name
    if change == "rotation":
        centre, turn = arm.base[:3, 3].copy(), _turn_z(ROTATION_DEG)

        def sensed(q):
            return centre + (arm.forward(q) - centre) @ turn.T

        chain = BlackBoxChain(sensed, arm.lower, arm.upper, name=name)
        chain.joint_names = arm.joint_names
        return chain
    if change == "forearm":
        offsets = arm.offsets.copy()
        offsets[_FOREARM_OFFSET] *= FOREARM_GAIN
        return replace(arm, offsets=offsets, name=name)
    if change == "tool":
        tip = arm.tool_offset.copy()
        tip *= (np.linalg.norm(tip) + TOOL_LENGTH) / np.linalg.norm(tip)
        return replace(arm, tool_offset=tip, name=name)
    lower, upper = arm.lower.copy(), arm.upper.copy()
    middle, half = (lower[_ELBOW] + upper[_ELBOW]) / 2, (upper[_ELBOW] - lower[_ELBOW]) / 2 * ELBOW_RANGE_FACTOR
    lower[_ELBOW], upper[_ELBOW] = middle - half, middle + half
    return replace(arm, lower=lower, upper=upper, name=name)
