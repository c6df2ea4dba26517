"""The motion: what the controllers produce and what rendering and export read."""

from .motion import Caption, Motion, TargetMark

__all__ = ["Motion", "TargetMark", "Caption"]
