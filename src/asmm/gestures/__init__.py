"""Gestures (paper section 7): targets, motor programs, the gesture file format and the scheduler."""

from .gesture_file import load_gesture_file, parse_gesture_text
from .program import EXPRESSIVITY_PRESETS, Expressivity, Gesture, HandTarget, MotorProgram
from .scheduler import Scheduler
from .targets import HAND_SHAPES, PALM_ORIENTATIONS, hand_shape, palm_direction, place_position

__all__ = [
    "Expressivity",
    "EXPRESSIVITY_PRESETS",
    "Gesture",
    "HandTarget",
    "MotorProgram",
    "Scheduler",
    "load_gesture_file",
    "parse_gesture_text",
    "HAND_SHAPES",
    "PALM_ORIENTATIONS",
    "hand_shape",
    "palm_direction",
    "place_position",
]
