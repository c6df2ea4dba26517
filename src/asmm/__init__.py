"""asmm: expressive gesture animation with learned sensory-motor models.

An implementation of Gibet & Marteau, *Expressive Gesture Animation Based on
Non Parametric Learning of Sensory-Motor Models*: articulated chains, the
Gradient Sensory-Motor Model (GSMM), the Adaptive Sensory-Motor Model (ASMM)
learned with a General Regression Neural Network (GRNN) over kd-tree
neighbours, and the paper's experiments.
"""

__version__ = "0.1.0"

from .errors import ASMMError, InvalidInputError, ModelFileError  # noqa: E402
from .kinematics import BlackBoxChain, KinematicChain, human_arm  # noqa: E402

__all__ = [
    "__version__",
    "ASMMError",
    "InvalidInputError",
    "ModelFileError",
    "KinematicChain",
    "BlackBoxChain",
    "human_arm",
]
