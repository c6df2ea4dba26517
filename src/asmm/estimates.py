"""What a command's work costs, estimated before it runs, and the limits above which it asks for ``--yes``.

* Rendering: :func:`render_estimate` (time, files and memory of a video and its stills), and
  :data:`RENDER_CONFIRM`, :data:`RENDER_NOTICE`.
* Learning: :func:`learning_estimate` (time and file size of a map of N samples), and
  :data:`BIG_SAMPLES`; a sweep's learning in all, :data:`BIG_SWEEP_SAMPLES`, and its reaches,
  :data:`BIG_SWEEP_REACHES` (its counts are :func:`asmm.experiments.sweep.sweep_cost`'s).
* Reaching: :func:`reaching_seconds`, and the adaptation experiment's limit
  :data:`BIG_ADAPT_REACHES` (its count is :attr:`asmm.experiments.adaptation.AdaptSettings.n_reaches`).

The constants are averages measured on the project's machine (two shared cores); another machine
or motion takes more or less, in proportion.

Examples
--------
>>> learning_estimate(20_000).seconds
8.0
>>> format_bytes(2_600_000)
'2.6 MB'
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError
from .render.camera import DEFAULT_SIZE
from .render.checks import DEFAULT_FPS, check_fps, check_size
from .validation import check_int

__all__ = ["BIG_ADAPT_REACHES", "BIG_SAMPLES", "BIG_SWEEP_REACHES", "BIG_SWEEP_SAMPLES", "BYTES_PER_SAMPLE", "FILE_BYTES",
           "FILE_BYTES_EXPONENT", "LearningEstimate", "RENDER_CONFIRM", "RENDER_NOTICE", "RENDER_SECONDS",
           "RenderEstimate", "SECONDS_PER_REACH", "SECONDS_PER_SAMPLE", "format_bytes", "format_duration",
           "learning_estimate", "machine_memory", "reaching_seconds", "render_estimate"]

# ---------------------------------------------------------------------- learning and reaching
#: Maps with more samples than this are learned only with ``--yes``: minutes of learning and a large file.
BIG_SAMPLES = 200_000
#: About how long the learning takes per sample of a 7-joint arm [s] (measured: 20,000 in 7 s on one core).
SECONDS_PER_SAMPLE = 4e-4
#: About how many bytes a map takes on disk per sample of a 7-joint arm.
BYTES_PER_SAMPLE = 130
#: A sweep that learns more samples than this in all (its points times the largest N) runs only with ``--yes``.
BIG_SWEEP_SAMPLES = 10_000_000
#: A sweep that evaluates more reaches than this in all (points x sizes x targets) runs only with ``--yes``: 50
#: times the default protocol of ``asmm reproduce`` (5 runs x 16 sizes x 250 targets).
BIG_SWEEP_REACHES = 1_000_000
#: An adaptation experiment that simulates more reaches than this (every controller, change and run) runs only
#: with ``--yes``.
BIG_ADAPT_REACHES = 100_000
#: About how long one simulated reach of the adaptation experiment takes, learning included [s] (measured: one
#: change of the default experiment, 3,600 reaches, in 35-52 s on 2 workers).
SECONDS_PER_REACH = 0.03


@dataclass(frozen=True)
class LearningEstimate:
    """About how long learning a map of a 7-joint arm takes, and how large its file is.

    Attributes
    ----------
    n_samples : int
    seconds : float
        Learning time on one core [s].
    bytes : int
        Size of the map file [bytes].
    """

    n_samples: int
    seconds: float
    bytes: int

    @property
    def big(self) -> bool:
        """Whether the map has more than :data:`BIG_SAMPLES` samples (learned only with ``--yes``)."""
        return self.n_samples > BIG_SAMPLES


def learning_estimate(n_samples: int) -> LearningEstimate:
    """About how long learning ``n_samples`` samples takes on one core, and how large the map is.

    Parameters
    ----------
    n_samples : int
        Samples learned, >= 0 (a map's, or all the maps' of a sweep).

    Returns
    -------
    LearningEstimate
        ``n_samples * SECONDS_PER_SAMPLE`` seconds and ``n_samples * BYTES_PER_SAMPLE`` bytes.
    """
    n_samples = check_int(n_samples, "n_samples", minimum=0)
    return LearningEstimate(n_samples, n_samples * SECONDS_PER_SAMPLE, n_samples * BYTES_PER_SAMPLE)


def reaching_seconds(n_reaches: int) -> float:
    """About how long ``n_reaches`` reaches of the adaptation experiment take on one core [s]."""
    return check_int(n_reaches, "n_reaches", minimum=0) * SECONDS_PER_REACH


def machine_memory() -> int | None:
    """This machine's memory [bytes], when the system says (None otherwise)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


# ---------------------------------------------------------------------- rendering
#: Renders estimated to take longer than this [s] run only with ``--yes``.
RENDER_CONFIRM = 600.0
#: Renders estimated to take longer than this [s] have their estimate printed.
RENDER_NOTICE = 60.0
#: Rendering time of one frame of the MP4 (and its share of the GIF) [s]: ``c0 + c1 * MP + c2 * MP**2`` for
#: a frame of MP megapixels, fitted to the frames/s measured on 2 shared cores with the frame workers
#: (``python benchmarks/bench_render_estimate.py``: 78, 43, 15, 2.7 and 0.6 frames/s at 270x360, 540x720,
#: 1080x1440, 2160x2880 and 4096x4096 px; see docs/reliability.md).
RENDER_SECONDS = (0.01, 0.033, 0.0044)
#: Bytes per frame of one megapixel of the MP4, the GIF (per frame of the MP4) and a PNG still; a frame
#: of MP megapixels takes ``MP ** FILE_BYTES_EXPONENT`` times as many (measured as above).
FILE_BYTES = {"mp4": 2_000, "gif": 9_500, "png": 240_000}
FILE_BYTES_EXPONENT = 0.65


@dataclass(frozen=True)
class RenderEstimate:
    """About how long the video and stills of a motion take to render, and how large they are.

    Attributes
    ----------
    duration : float
        Seconds of motion.
    fps : float
    size : (int, int)
        Frame size (width, height) [px].
    frames : int
        Frames of the MP4.
    seconds : float
        Rendering time on a machine like the one of the calibration (see :data:`RENDER_SECONDS`);
        a faster machine takes less.
    bytes : int
        Size of the files written (MP4, GIF, stills).
    memory : int
        Bytes the GIF's frames take in memory until it is written (0 without a GIF).
    """

    duration: float
    fps: float
    size: tuple
    frames: int
    seconds: float
    bytes: int
    memory: int

    def describe(self, bound: str = "about") -> str:
        """The estimate in words: ``"about 2 h 10 min of rendering and 3.1 GB of files (...)"``.

        ``bound`` is the first word: ``"at least"`` for the estimate of the shortest motion, say.
        """
        memory = f", {format_bytes(self.memory)} of memory for the GIF" if self.memory > 100e6 else ""
        return (f"{bound} {format_duration(self.seconds)} of rendering and {format_bytes(self.bytes)} of files{memory} "
                f"({self.frames:,} frames of {self.size[0]}x{self.size[1]} px: {self.duration:,.1f} s of motion "
                f"at {self.fps:g} frames/s)")


def format_duration(seconds: float) -> str:
    """A duration in words: ``"42 s"``, ``"12 min"``, ``"2 h 10 min"``."""
    if seconds < 90:
        return f"{max(1, round(seconds))} s"
    minutes = round(seconds / 60)
    return f"{minutes} min" if minutes < 60 else f"{minutes // 60} h {minutes % 60} min"


def format_bytes(n: float) -> str:
    """A size in words: ``"512 bytes"``, ``"3.1 kB"``, ``"2.6 MB"``, ``"1.2 GB"``."""
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:,.1f} {unit}"
    return f"{int(n)} bytes"


def render_estimate(duration: float, fps: float = DEFAULT_FPS, size=DEFAULT_SIZE, *, gif: bool = True,
                    stills: int = 0) -> RenderEstimate:
    """About how long :func:`asmm.animation.animate` takes to render ``duration`` seconds of motion, and how large the files are.

    Parameters
    ----------
    duration : float
        Seconds of motion (``Motion.duration``, or a bound of :func:`asmm.animation.duration_bounds`).
    fps : float
        Video frame rate.
    size : (int, int)
        Frame size (width, height) [px].
    gif : bool
        Whether a GIF (half size, half rate) is written too.
    stills : int
        PNG stills written (one per gesture).

    Returns
    -------
    RenderEstimate

    Notes
    -----
    A frame of MP megapixels takes ``c0 + c1 * MP + c2 * MP**2`` seconds (:data:`RENDER_SECONDS`), a
    still twice as long; the files take :data:`FILE_BYTES` times ``MP ** FILE_BYTES_EXPONENT`` bytes
    per frame.  These are averages fitted to the demo's motion on the project's machine with
    ``benchmarks/bench_render_estimate.py``; on another motion or machine, that benchmark shows how
    far they are.
    """
    fps, size = check_fps(fps), check_size(size)
    duration = float(duration)
    if not np.isfinite(duration) or duration < 0:
        raise InvalidInputError(f"duration must be a finite number of seconds >= 0, got {duration!r}")
    frames = int(np.floor(duration * fps + 1e-9)) + 1
    megapixels = size[0] * size[1] / 1e6
    per_frame = sum(c * megapixels ** i for i, c in enumerate(RENDER_SECONDS))
    seconds = (frames + 2 * stills) * per_frame
    scale = megapixels ** FILE_BYTES_EXPONENT
    n_bytes = scale * (frames * (FILE_BYTES["mp4"] + (FILE_BYTES["gif"] if gif else 0)) + stills * FILE_BYTES["png"])
    memory = (frames + 1) // 2 * (size[0] // 2) * (size[1] // 2) if gif else 0  # one byte a pixel, every other frame
    return RenderEstimate(duration, fps, size, frames, seconds, int(n_bytes), memory)
