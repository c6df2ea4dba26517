"""Control: direction models, the sensory-motor loop, GSMM, ASMM and the learning of ASMM maps."""

from .asmm import ASMM
from .direction import (
    AngleGradient,
    DirectionModel,
    FiniteDifferenceGradient,
    JacobianGradient,
    LearnedDirection,
    PalmNormalGradient,
    gradient_model,
)
from .gsmm import GSMM
from .learned_map import ASMMMap
from .learning import learn_asmm_map
from .online import OnlineDirection, OnlineLearning
from .loop import BatchReachResult, LoopState, ReachResult, SensoryMotorLoop, gain
from .settings import ROBOT_LEARNING, ROBOT_LOOP, LearningSettings, LoopParameters

__all__ = [
    "ASMM",
    "GSMM",
    "ASMMMap",
    "LearningSettings",
    "learn_asmm_map",
    "LoopParameters",
    "OnlineLearning",
    "OnlineDirection",
    "ROBOT_LEARNING",
    "ROBOT_LOOP",
    "LoopState",
    "ReachResult",
    "BatchReachResult",
    "SensoryMotorLoop",
    "gain",
    "DirectionModel",
    "JacobianGradient",
    "FiniteDifferenceGradient",
    "LearnedDirection",
    "PalmNormalGradient",
    "AngleGradient",
    "gradient_model",
]
