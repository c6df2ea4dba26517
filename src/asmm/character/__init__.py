"""The character (paper sections 6.2 and 7): a torso, two mirrored 7-DOF human arms and two five-fingered hands.

What the body is:

* :mod:`~asmm.character.arm`: the human arm preset (anthropometric segment lengths, clinical ranges of
  motion), the sides of the body, its height, the arm's swivel;
* :mod:`~asmm.character.hand`: the five fingers;
* :mod:`~asmm.character.body`: the character's twelve chains and its skeleton of bones;
* :mod:`~asmm.character.volumes`: the fixed body as ellipsoids, the limbs as capsules;
* :mod:`~asmm.character.changes`: an arm altered, for adaptation experiments.

How it moves, on the engine of :mod:`asmm.control`:

* :mod:`~asmm.character.arm_controller`, :mod:`~asmm.character.fingers` and
  :mod:`~asmm.character.stepping`: the real-time controllers of the arms and fingers, with their
  sub-loops (:mod:`~asmm.character.subloop`), the tracking of planned wrist trajectories
  (:mod:`~asmm.character.tracking`) and the arms kept apart (:mod:`~asmm.character.contacts`);
* :mod:`~asmm.character.palm`, :mod:`~asmm.character.swivel` and
  :mod:`~asmm.character.body_avoidance`: the direction models of the palm, of the natural posture and
  of the body kept out of the way;
* :mod:`~asmm.character.parameters`: the loop parameters and named constants of the controllers;
* :mod:`~asmm.character.cache`: the learned wrist maps of both arms, cached on disk.

The body's main names are imported here; the controllers (which need the GRNN, and so scikit-learn)
are imported from their modules.
"""

from .arm import ARM_JOINT_NAMES, ARM_RANGES_DEG, ARM_REST, REFERENCE_HEIGHT, SIDES, arm_wrist_chain, human_arm
from .body import Bone, Character
from .hand import FINGER_NAMES, PALM_NORMALS, human_finger

__all__ = [
    "human_arm",
    "arm_wrist_chain",
    "human_finger",
    "Character",
    "Bone",
    "ARM_JOINT_NAMES",
    "ARM_RANGES_DEG",
    "ARM_REST",
    "REFERENCE_HEIGHT",
    "SIDES",
    "FINGER_NAMES",
    "PALM_NORMALS",
]
