"""Control: direction models, the sensory-motor loop, GSMM, ASMM and the learning of ASMM maps.

The paper's engine, for any chain; the character's controllers and tasks (the palm, the posture, the
body kept out of the way) are in :mod:`asmm.character`.
"""

from .asmm import ASMM
from .direction import (
    AngleGradient,
    DirectionModel,
    FiniteDifferenceGradient,
    JacobianGradient,
    LearnedDirection,
    gradient_model,
)
from .gsmm import GSMM
from .learned_map import ASMMMap
from .learning import learn_asmm_map
from .loop import BatchReachResult, ReachResult, SensoryMotorLoop, gain
from .loop_state import LoopState
from .online import OnlineDirection, OnlineLearning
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
    "AngleGradient",
    "gradient_model",
]
