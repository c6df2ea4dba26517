"""Kinematics: serial chains of revolute and prismatic joints, URDF robots, black-box chains.

The forward map ``M`` of the paper (section 3) takes a state ``q`` (joint
angles, the *state space*) to the end-point position (the *sensory space*).
Any chain is made here; the human arm and hand of the character are in
:mod:`asmm.character`.
"""

from .base import ChainBase
from .blackbox import BlackBoxChain
from .chain import KinematicChain, rotation_matrices
from .mirror import mirror_chain, mirror_vectors

__all__ = [
    "ChainBase",
    "BlackBoxChain",
    "KinematicChain",
    "rotation_matrices",
    "mirror_chain",
    "mirror_vectors",
]
