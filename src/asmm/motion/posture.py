"""How natural a motion's arm postures are: limbs inside the body, mirror symmetry, rest.

Each measure reads a :class:`~asmm.motion.Motion` (the skeleton it exports),
never the controllers that made it:

* :func:`intrusion_frames`: the frames in which an upper arm or forearm is
  inside the body's core (:func:`~asmm.character.volumes.limb_intrusions`);
* :func:`elbow_asymmetry`: how far the left elbow is from the mirror image of
  the right one [m] at a time;
* :func:`rest_error`: how far each arm joint is from its rest angle at a time;
* :func:`hands_gap`: how far apart the two hands' capsules are, frame by frame.
"""

from __future__ import annotations

import numpy as np

from ..character.arm import ARM_REST, SIDES, chain_name
from ..character.volumes import CORE_MARGIN, capsule_contact, limb_capsules, limb_intrusions
from ..errors import InvalidInputError
from ..kinematics.mirror import mirror_vectors
from .motion import Motion

__all__ = ["intrusion_frames", "elbow_asymmetry", "rest_error", "hands_gap"]

#: Index of the elbow joint in an arm chain.
_ELBOW = 3


def _check(motion) -> Motion:
    if not isinstance(motion, Motion):
        raise InvalidInputError(f"motion must be an asmm.motion.Motion, got {type(motion).__name__}")
    return motion


def _frame(motion: Motion, time: float) -> int:
    """The sample at or just before ``time`` [s]."""
    if not motion.times[0] - 1e-9 <= time <= motion.times[-1] + 1e-9:
        raise InvalidInputError(f"time must be within the motion ({motion.times[0]:g} to {motion.times[-1]:g} s), got {time!r}")
    return int(np.clip(np.searchsorted(motion.times, time + 1e-9) - 1, 0, motion.n_frames - 1))


def intrusion_frames(motion: Motion, margin: float = CORE_MARGIN) -> np.ndarray:
    """Which frames have an upper arm or forearm inside the body's core.

    Parameters
    ----------
    motion : Motion
    margin : float
        How much smaller than drawn the core is [m].

    Returns
    -------
    ndarray of bool, shape (T,)
    """
    depth = limb_intrusions(_check(motion).character, motion.bone_frames(), margin)
    inside = np.zeros(motion.n_frames, dtype=bool)
    for d in depth.values():
        inside |= d > 0
    return inside


def elbow_asymmetry(motion: Motion, time: float) -> float:
    """Distance [m] between the left elbow and the mirror image of the right elbow at ``time`` [s]."""
    i = _frame(_check(motion), time)
    elbows = [motion.character.arm(side).joint_positions(motion.q[chain_name(side, "arm")][i])[_ELBOW] for side in SIDES]
    return float(np.linalg.norm(elbows[1] - mirror_vectors(elbows[0])))


def rest_error(motion: Motion, time: float) -> dict:
    """Largest distance of a joint of each arm from its rest angle at ``time`` [s]: side -> [rad]."""
    i = _frame(_check(motion), time)
    return {side: float(np.max(np.abs(motion.q[chain_name(side, "arm")][i] - ARM_REST))) for side in SIDES}


def hands_gap(motion: Motion) -> np.ndarray:
    """The gap between the two hands' capsules (wrist centre to the middle finger's knuckle, the radii of
    :func:`~asmm.character.volumes.limb_capsules`), surface to surface, at each frame [m], shape (T,):
    negative where they are inside each other."""
    frames = _check(motion).bone_frames()
    radii = limb_capsules("right")[2].radii(motion.character.height)
    axes = {side: (frames[f"{side}_wrist"][:, :3, 3], frames[f"{side}_middle1"][:, :3, 3]) for side in SIDES}
    (a0, a1), (b0, b1) = axes["right"], axes["left"]
    return np.array([capsule_contact((a0[i], a1[i], *radii), (b0[i], b1[i], *radii))[0] for i in range(motion.n_frames)])
