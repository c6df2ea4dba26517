"""Checks of the arguments of the render functions (motions, output paths, image sizes, times).

Each check returns its argument converted, or raises
:class:`~asmm.errors.InvalidInputError` with a message of the form
``"<name> must be <expected>, got <found>"``, as the checks of
:mod:`asmm.validation` do.
"""

from __future__ import annotations

import numbers
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..motion.motion import Motion
from ..validation import check_int, check_positive

__all__ = ["check_motion", "check_output_path", "check_size", "check_time", "check_fps", "size_rule", "DEFAULT_FPS",
           "MAX_FPS", "MIN_SIZE", "MAX_SIZE"]

#: Video frame rate by default [frames/s] (the GIF is written at half of it).
DEFAULT_FPS = 25
#: Highest video frame rate [frames/s]: above the refresh rate of screens, while the motion is sampled at 50 Hz.
MAX_FPS = 120
#: Smallest image width or height [px]: below, the figure is a few pixels tall (and the GIF, at half the size, fewer).
MIN_SIZE = 32
#: Largest image width or height [px].
MAX_SIZE = 4096


def check_motion(motion, name: str = "motion", min_frames: int = 1) -> Motion:
    """``motion`` if it is a :class:`~asmm.motion.Motion` with at least ``min_frames`` samples.

    Raises
    ------
    InvalidInputError
        Otherwise.
    """
    if not isinstance(motion, Motion):
        raise InvalidInputError(f"{name} must be an asmm.motion.Motion, got {type(motion).__name__}")
    if motion.n_frames < min_frames:
        raise InvalidInputError(f"{name} must have at least {min_frames} samples, got {motion.n_frames}")
    return motion


def check_output_path(path, suffixes) -> Path:
    """``path`` as a :class:`~pathlib.Path`, if it ends in one of ``suffixes`` (e.g. ``(".png",)``; any case).

    Raises
    ------
    InvalidInputError
        If ``path`` is not a path or has another suffix.
    """
    try:
        p = Path(path)
    except TypeError:
        raise InvalidInputError(f"path must be a file path ending in {' or '.join(suffixes)}, got {path!r}") from None
    if p.suffix.lower() not in suffixes:
        raise InvalidInputError(f"path must end in {' or '.join(suffixes)}, got {str(p)!r}")
    return p


def size_rule(even: bool = False) -> str:
    """The rule of :func:`check_size` in words: ``"two even numbers of pixels from 32 to 4096"``."""
    return f"two {'even ' if even else ''}numbers of pixels from {MIN_SIZE} to {MAX_SIZE}"


def check_size(size, even: bool = False) -> tuple:
    """An image size (width, height) [px] as two ints from :data:`MIN_SIZE` to :data:`MAX_SIZE`, from a tuple or
    list of two integers; both even with ``even`` (an MP4: H.264 with yuv420p chroma needs it).

    The one rule of image sizes, of the renderer's functions and of the command line's ``--size``.

    Raises
    ------
    InvalidInputError
        Otherwise.
    """
    if not isinstance(size, (tuple, list)) or len(size) != 2:
        raise InvalidInputError(f"size must be {size_rule(even)} (width, height), got {size!r}")
    why = "a 4K frame; the rendering time and memory grow with the number of pixels"
    checked = (check_int(size[0], "size[0] (width)", minimum=MIN_SIZE, maximum=MAX_SIZE, reason=why),
               check_int(size[1], "size[1] (height)", minimum=MIN_SIZE, maximum=MAX_SIZE, reason=why))
    if even and (checked[0] % 2 or checked[1] % 2):
        raise InvalidInputError(f"size must be even for an MP4 (H.264, yuv420p), got {checked}")
    return checked


def check_fps(fps, name: str = "fps") -> float:
    """``fps`` [frames/s] as a float, if it is > 0 and at most :data:`MAX_FPS`.

    Raises
    ------
    InvalidInputError
        Otherwise, naming the limit and its reason.
    """
    fps = check_positive(fps, name)
    if fps > MAX_FPS:
        raise InvalidInputError(f"{name} must be <= {MAX_FPS} frames/s (more than screens show, and the motion is "
                                f"sampled at 50 Hz: every frame costs rendering time), got {fps:g}")
    return fps


def check_time(time, name: str = "time") -> float:
    """``time`` [s] as a float, if it is a finite real number (not a bool or a string).

    Raises
    ------
    InvalidInputError
        Otherwise.
    """
    if isinstance(time, bool) or not isinstance(time, numbers.Real) or not np.isfinite(time):
        raise InvalidInputError(f"{name} must be a finite number of seconds, got {time!r}")
    return float(time)
