"""asmm: expressive gesture animation with learned sensory-motor models.

An implementation of Gibet & Marteau, *Expressive Gesture Animation Based on
Non Parametric Learning of Sensory-Motor Models*: articulated chains, the
Gradient Sensory-Motor Model (GSMM), the Adaptive Sensory-Motor Model (ASMM)
learned with a General Regression Neural Network (GRNN) over kd-tree
neighbours, and the paper's experiments.
"""

__version__ = "0.1.0"

from .errors import ASMMError, InvalidInputError, ModelFileError  # noqa: E402
from .kinematics import BlackBoxChain, KinematicChain  # noqa: E402
from .character.arm import human_arm  # noqa: E402

__all__ = [
    "__version__",
    "ASMMError",
    "InvalidInputError",
    "ModelFileError",
    "KinematicChain",
    "BlackBoxChain",
    "human_arm",
    "load_urdf",
    "write_urdf",
    "GRNNRegressor",
    "GSMM",
    "ASMM",
    "Character",
    "Scheduler",
]

#: Names loaded on first use, so that ``import asmm`` stays light (scikit-learn is imported only with the GRNN).
_LAZY = {
    "GRNNRegressor": "asmm.memory",
    "load_urdf": "asmm.kinematics.urdf",
    "write_urdf": "asmm.kinematics.urdf",
    "GSMM": "asmm.control",
    "ASMM": "asmm.control",
    "Character": "asmm.character.body",
    "Scheduler": "asmm.gestures",
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'asmm' has no attribute {name!r}")
