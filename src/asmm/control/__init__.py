"""Control: the sensory-motor loop, GSMM, ASMM and the learning of ASMM maps."""

from .asmm import ASMM
from .gsmm import GSMM
from .learned_map import ASMMMap
from .learning import LearningSettings, learn_asmm_map
from .loop import BatchReachResult, LoopParameters, ReachResult, SensoryMotorLoop, gain

__all__ = [
    "ASMM",
    "GSMM",
    "ASMMMap",
    "LearningSettings",
    "learn_asmm_map",
    "LoopParameters",
    "ReachResult",
    "BatchReachResult",
    "SensoryMotorLoop",
    "gain",
]
