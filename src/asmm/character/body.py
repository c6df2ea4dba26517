"""The hand-arm character (paper section 6.2): a torso, two mirrored 7-DOF arms, two hands.

Twelve chains: ``right_arm``, ``left_arm`` (see
:func:`~asmm.character.arm.human_arm`) and, for each side, the five
fingers ``right_thumb`` ... ``left_little`` of
:mod:`asmm.character.hand`, whose bases ride on the last wrist frame of
their arm.  The torso does not move.

Landmark heights are fractions of the body height H from Drillis & Contini
(1966) in Winter, *Biomechanics and Motor Control of Human Movement*, 2009,
figure 4.1: top of the head 1.000 H, eyes 0.936 H, chin 0.870 H, shoulders
0.818 H, chest (nipples) 0.720 H, waist (elbow height) 0.630 H, hips 0.530 H.

The skeleton is also described as *bones* (one per joint location, several
degrees of freedom at one place make one bone), which is what drawing and
BVH export read: :attr:`Character.bones` and :meth:`Character.bone_frames`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..validation import as_float_array
from ..errors import InvalidInputError
from ..kinematics.chain import KinematicChain
from .hand import FINGER_NAMES, human_finger
from .arm import REFERENCE_HEIGHT, SIDES, WRIST_FRAME, chain_name, check_height, human_arm

__all__ = ["Bone", "Character", "LANDMARK_FRACTIONS", "SIDES"]


#: Heights of body landmarks as fractions of body height (Winter 2009, fig. 4.1).
LANDMARK_FRACTIONS = {
    "head_top": 1.000,
    "head": 0.936,
    "chin": 0.870,
    "shoulder": 0.818,
    "chest": 0.720,
    "waist": 0.630,
    "hips": 0.530,
}

#: Arm joint indices whose frames are bones: shoulder (3 DOF), elbow (flexion and pronation), wrist (2 DOF).
_ARM_BONES = (("shoulder", 2), ("elbow", 4), ("wrist", 6))
#: Finger joint indices whose frames are bones: knuckle (2 DOF), middle joint, distal joint.
_FINGER_BONES = ((1, 1), (2, 2), (3, 3))


@dataclass(frozen=True)
class Bone:
    """One joint location of the skeleton.

    Attributes
    ----------
    name : str
    parent : str or None
        The bone this one hangs from (None for the root).
    chain : str or None
        The chain that moves it (None for the fixed torso).
    joint : int or None
        Index, in that chain, of the joint whose frame is the bone's frame.
    end : ndarray of shape (3,) or None
        For a bone at the end of a limb, the limb tip in the bone's frame [m].
    """

    name: str
    parent: str | None
    chain: str | None = None
    joint: int | None = None
    end: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Character:
    """A torso with two arms and two five-fingered hands.

    Parameters
    ----------
    height : float
        Body height H [m].

    Attributes
    ----------
    chains : dict of str to KinematicChain
        The twelve chains by name, arms first.
    bones : tuple of Bone
        The skeleton, parents before children.

    Examples
    --------
    >>> c = Character()
    >>> len(c.chains), c.chains["left_index"].n_dof
    (12, 4)
    """

    height: float = REFERENCE_HEIGHT
    chains: dict = field(init=False, repr=False)
    bones: tuple = field(init=False, repr=False)

    def __post_init__(self):
        h = check_height(self.height)
        chains = {}
        for side in SIDES:
            chains[chain_name(side, "arm")] = human_arm(h, side)
        for side in SIDES:
            for finger in FINGER_NAMES:
                chains[chain_name(side, finger)] = human_finger(finger, h, side)
        object.__setattr__(self, "chains", chains)
        bones = [
            Bone("hips", None),
            Bone("chest", "hips"),
            Bone("neck", "chest", end=np.array([0.0, 0.0, (1.0 - LANDMARK_FRACTIONS["chin"]) * h])),
        ]
        for side in SIDES:
            arm = chains[chain_name(side, "arm")]
            parent = "chest"
            for label, joint in _ARM_BONES:
                bones.append(Bone(f"{side}_{label}", parent, arm.name, joint))
                parent = f"{side}_{label}"
            for finger in FINGER_NAMES:
                chain = chains[chain_name(side, finger)]
                parent = f"{side}_wrist"
                for number, joint in _FINGER_BONES:
                    end = chain.tool_offset.copy() if joint == chain.n_dof - 1 else None
                    bones.append(Bone(f"{side}_{finger}{number}", parent, chain.name, joint, end))
                    parent = f"{side}_{finger}{number}"
        object.__setattr__(self, "bones", tuple(bones))

    # ------------------------------------------------------------------ chains
    def arm(self, side: str) -> KinematicChain:
        """The arm of ``side`` ("right" or "left")."""
        return self.chains[chain_name(side, "arm")]

    def arm_reach(self, side: str) -> float:
        """Farthest the wrist centre of ``side`` gets from its shoulder [m]: upper arm plus forearm."""
        arm = self.arm(side)
        return float(np.linalg.norm(arm.offsets[3]) + np.linalg.norm(arm.offsets[WRIST_FRAME]))

    def fingers(self, side: str) -> tuple:
        """The five finger chains of ``side``, thumb first."""
        return tuple(self.chains[chain_name(side, f)] for f in FINGER_NAMES)

    def landmark(self, name: str) -> float:
        """Height of a body landmark [m] (a key of :data:`LANDMARK_FRACTIONS`)."""
        if name not in LANDMARK_FRACTIONS:
            raise InvalidInputError(f"landmark must be one of {sorted(LANDMARK_FRACTIONS)}, got {name!r}")
        return LANDMARK_FRACTIONS[name] * self.height

    def rest_pose(self) -> dict:
        """Joint angles of the rest pose (all zero, arms hanging): chain name -> array (n_dof,) [rad]."""
        return {name: np.zeros(chain.n_dof) for name, chain in self.chains.items()}

    def wrist_frames(self, side: str, q_arm) -> np.ndarray:
        """``T_world_wrist``, the frame the fingers of ``side`` ride on.

        Parameters
        ----------
        side : {"right", "left"}
        q_arm : array_like of shape (7,) or (n, 7)  [rad]

        Returns
        -------
        ndarray of shape (4, 4) or (n, 4, 4)
        """
        frames = self.arm(side).frames(q_arm)
        return frames[..., -1, :, :]

    # ------------------------------------------------------------------ bones
    def bone_frames(self, q: Mapping[str, np.ndarray]) -> dict:
        """World frame of every bone for a sequence of poses.

        Parameters
        ----------
        q : mapping of chain name to array of shape (T, n_dof) [rad]
            Every chain of the character, all with the same T.

        Returns
        -------
        dict of bone name to ndarray of shape (T, 4, 4)
            ``T_world_bone``; positions in metres.

        Raises
        ------
        InvalidInputError
            If a chain is missing or shapes disagree.
        """
        missing = [name for name in self.chains if name not in q]
        if missing:
            raise InvalidInputError(f"q must give the angles of every chain, missing {missing}")
        arrays = {}
        n = None
        for name, chain in self.chains.items():
            a = as_float_array(q[name], f"q[{name!r}]", shape=(None, chain.n_dof))
            if n is not None and a.shape[0] != n:
                raise InvalidInputError(f"q[{name!r}] must have {n} rows like the other chains, got {a.shape[0]}")
            n = a.shape[0]
            arrays[name] = a
        h = self.height
        out = {}
        for bone_name, z in (("hips", LANDMARK_FRACTIONS["hips"]), ("chest", LANDMARK_FRACTIONS["shoulder"]),
                             ("neck", LANDMARK_FRACTIONS["chin"])):
            frame = np.eye(4)
            frame[2, 3] = z * h
            out[bone_name] = np.broadcast_to(frame, (n, 4, 4)).copy()
        chain_frames = {}
        for side in SIDES:
            arm_name = chain_name(side, "arm")
            chain_frames[arm_name] = self.chains[arm_name].frames(arrays[arm_name])
            wrist = chain_frames[arm_name][:, -1]
            for finger in FINGER_NAMES:
                name = chain_name(side, finger)
                chain_frames[name] = wrist[:, None] @ self.chains[name].frames(arrays[name])
        for bone in self.bones:
            if bone.chain is not None:
                out[bone.name] = chain_frames[bone.chain][:, bone.joint]
        return out

    def limb_tips(self, frames: dict) -> dict:
        """The tip of every limb-end bone (finger tips, top of the head) from bone frames.

        Parameters
        ----------
        frames : dict of bone name to ndarray of shape (..., 4, 4)
            As returned by :meth:`bone_frames` (or one pose of it).

        Returns
        -------
        dict of bone name to ndarray of shape (..., 3)  [m]
        """
        return {b.name: frames[b.name][..., :3, :3] @ b.end + frames[b.name][..., :3, 3]
                for b in self.bones if b.end is not None}

    def rest_bone_frames(self) -> dict:
        """:meth:`bone_frames` of the rest pose: bone name -> array (4, 4)."""
        rest = {name: angles[None] for name, angles in self.rest_pose().items()}
        return {name: frames[0] for name, frames in self.bone_frames(rest).items()}

