"""Kinematics: serial chains of revolute joints, the human arm preset, black-box chains.

The forward map ``M`` of the paper (section 3) takes a state ``q`` (joint
angles, the *state space*) to the end-point position (the *sensory space*).
"""

from .base import ChainBase
from .blackbox import BlackBoxChain
from .chain import KinematicChain, rotation_matrices
from .presets import ARM_JOINT_NAMES, ARM_RANGES_DEG, human_arm, mirror_chain

__all__ = [
    "ChainBase",
    "BlackBoxChain",
    "KinematicChain",
    "rotation_matrices",
    "human_arm",
    "mirror_chain",
    "ARM_JOINT_NAMES",
    "ARM_RANGES_DEG",
]
