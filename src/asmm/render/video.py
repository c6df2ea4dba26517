"""Pictures and videos of a :class:`~asmm.motion.Motion`, rendered headless on the CPU.

The camera is fixed for the whole motion (:func:`~asmm.render.camera.view_camera`):
one of the views of :data:`~asmm.render.camera.VIEWS` (``"front"`` by default),
framing the whole figure, head to feet, and everything the motion reaches (a
joint, a finger tip or a target, at any time) with a margin.  Each frame shows the shaded limbs and hands, the fixed torso, the
floor with the soft shadows of the arms, the targets handed to the arms at
that time (orange for the right hand, teal for the left one; a marker turns
solid once reached), a fading trail of each wrist over the last second, the
caption of the gesture being played and the time.

Frames are resampled from the motion's samples (every ``motion.dt``) at the
video frame rate by linear interpolation of the joint angles; a time before
the first or after the last sample gives the picture at that sample.

Examples
--------
>>> import numpy as np
>>> from asmm.character.body import Character
>>> from asmm.motion import Motion
>>> c = Character()
>>> m = Motion(c, [0.0, 0.02], {n: np.zeros((2, ch.n_dof)) for n, ch in c.chains.items()})
>>> render_frame(m, 0.0, size=(160, 120)).shape
(120, 160, 3)
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from pathlib import Path

import numpy as np

from ..character.arm import SIDES, chain_name
from ..errors import InvalidInputError
from ..fileio import atomic_path, atomic_write
from ..motion.motion import Motion
from ..parallel import core_count, watch_parent
from .camera import DEFAULT_SIZE, DEFAULT_VIEW, check_view, view_camera
from .checks import DEFAULT_FPS, check_fps, check_motion, check_output_path, check_size, check_time
from .scene import FrameRenderer
from .shading import COLOURS
from .text import caption_rows

__all__ = ["render_frame", "render_frames", "write_video", "write_videos", "write_png", "write_pngs",
           "VIDEO_SUFFIXES", "TRAIL_SECONDS", "DEFAULT_SIZE"]

#: File suffixes :func:`write_video` accepts.
VIDEO_SUFFIXES = (".mp4", ".gif")
#: H.264 constant rate factor of the MP4 files (lower is better; 18 is visually lossless for most content).
MP4_CRF = 18
#: Duration of the wrist trail drawn behind each hand [s].
TRAIL_SECONDS = 1.0


# ---------------------------------------------------------------------- motion sampling
def _target_side(mark) -> str:
    """The hand of a target mark: the side its chain's name starts with (the right one if neither)."""
    return next((side for side in SIDES if mark.chain.startswith(side)), SIDES[0])


class _Player:
    """Poses, targets, captions and wrist trails of a motion at arbitrary times."""

    def __init__(self, motion: Motion, size, view=DEFAULT_VIEW):
        self.motion = motion
        character = motion.character
        camera = view_camera(character, view, size, self._extent_points(motion), caption_rows(size))
        self.renderer = FrameRenderer(character, size, camera)
        sides = {_target_side(t) for t in motion.targets}
        self.renderer.legend = tuple(side for side in SIDES if side in sides)
        self.wrists = {side: motion.control_points(chain_name(side, "arm")) for side in SIDES}
        self.trail_step = max(1, int(round(0.03 / motion.dt))) if motion.dt > 0 else 1

    @staticmethod
    def _extent_points(motion: Motion) -> np.ndarray:
        """Every joint, limb tip and target position over the motion (sampled every 0.1 s at most) [m]."""
        step = max(1, int(round(0.1 / motion.dt))) if motion.dt > 0 else 1
        rows = np.unique(np.append(np.arange(0, motion.n_frames, step), motion.n_frames - 1))
        frames = motion.character.bone_frames({name: q[rows] for name, q in motion.q.items()})
        points = [f[:, :3, 3] for f in frames.values()]
        points += list(motion.character.limb_tips(frames).values())
        points += [t.position[None] for t in motion.targets]
        return np.concatenate(points)

    def angles(self, times: np.ndarray) -> dict:
        """Joint angles of every chain at ``times``, shape (n, n_dof) each, linearly interpolated."""
        t = self.motion.times
        if len(t) == 1:
            return {name: np.repeat(q, len(times), axis=0) for name, q in self.motion.q.items()}
        clipped = np.clip(times, t[0], t[-1])
        i = np.clip(np.searchsorted(t, clipped, side="right") - 1, 0, len(t) - 2)
        w = ((clipped - t[i]) / (t[i + 1] - t[i]))[:, None]
        return {name: (1.0 - w) * q[i] + w * q[i + 1] for name, q in self.motion.q.items()}

    def frame(self, time: float, frames: dict) -> np.ndarray:
        """The picture at ``time`` of the pose whose bone frames (4, 4) are ``frames``."""
        m = self.motion
        targets = []
        for mark in m.targets:
            if not (mark.start <= time <= mark.end):
                continue
            side = _target_side(mark)
            reached = mark.reached_at is not None and time >= mark.reached_at
            targets.append((mark.position, side, reached))
        caption = ""
        active = [c for c in m.captions if c.start <= time <= c.end]
        if active:
            caption = max(active, key=lambda c: c.start).text
        trails = []
        t = m.times
        step = self.trail_step
        lo = np.searchsorted(t, time - TRAIL_SECONDS, side="left")
        hi = np.searchsorted(t, time, side="right")
        for side in SIDES:
            current = frames[f"{side}_wrist"][:3, 3]
            points = self.wrists[side][lo:hi][::-1][::step][::-1]
            trails.append((np.concatenate([points, current[None]]), side))
        return self.renderer.draw(frames, time=time, caption=caption, targets=targets, trails=trails)

    def render(self, times: np.ndarray):
        """Iterator of the pictures at ``times``, computed in batches."""
        character = self.motion.character
        for start in range(0, len(times), 64):
            chunk = times[start:start + 64]
            frames = character.bone_frames(self.angles(chunk))
            for k, time in enumerate(chunk):
                yield self.frame(float(time), {name: f[k] for name, f in frames.items()})


#: Frames rendered per task by the worker processes of :func:`_rendered`.
_FRAMES_PER_TASK = 16
#: Shorter videos are rendered in the calling process (starting workers would cost more).
_PARALLEL_FRAMES = 64

_worker_player = None  # the _Player of a worker process of _rendered


def _start_worker(motion: Motion, size, view, parent: int | None = None) -> None:
    global _worker_player
    watch_parent(parent)  # a worker whose parent was killed exits instead of rendering on
    _worker_player = _Player(motion, size, view)


def _render_task(times: np.ndarray) -> list:
    return list(_worker_player.render(times))


def _workers() -> int:
    """Worker processes for the frames: one per core this process may use (:func:`~asmm.parallel.core_count`), at most 4."""
    return min(core_count(), 4)


def _rendered(motion: Motion, size, view, times: np.ndarray, player: _Player):
    """Iterator of the pictures at ``times`` in order, rendered by up to one worker process per core.

    The frames are the same as ``player.render(times)``: each worker draws whole frames with its own
    :class:`_Player` of the same motion.  One core, or a short video, renders in this process.
    """
    workers = _workers()
    if workers < 2 or len(times) < _PARALLEL_FRAMES:
        yield from player.render(times)
        return
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    chunks = [times[i:i + _FRAMES_PER_TASK] for i in range(0, len(times), _FRAMES_PER_TASK)]
    with multiprocessing.get_context(method).Pool(workers, _start_worker, (motion, size, view, os.getpid())) as pool:
        for frames in pool.imap(_render_task, chunks):
            yield from frames


def _frame_times(motion: Motion, fps: float) -> np.ndarray:
    n = int(np.floor(motion.duration * fps + 1e-9)) + 1
    return motion.times[0] + np.arange(n) / fps


# ---------------------------------------------------------------------- public API
def render_frame(motion: Motion, time: float, *, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW) -> np.ndarray:
    """The picture of ``motion`` at one time.

    Parameters
    ----------
    motion : Motion
    time : float
        Time [s], in the clock of ``motion.times``; a time before the first
        sample or after the last one gives the picture at that sample.
    size : tuple of 2 int
        Image (width, height) [px].
    view : str
        The camera: ``"front"``, ``"three-quarter"``, ``"side"`` or ``"top"``
        (see :data:`~asmm.render.camera.VIEWS`).

    Returns
    -------
    ndarray of shape (height, width, 3), uint8
        RGB image.

    Raises
    ------
    InvalidInputError
        If ``motion`` is not a Motion, ``time`` is not finite, ``size`` not two integers within the
        limits of :func:`~asmm.render.checks.check_size` or ``view`` not one of the views.
    """
    motion = check_motion(motion)
    time = float(np.clip(check_time(time), motion.times[0], motion.times[-1]))
    size = check_size(size)
    return next(_Player(motion, size, check_view(view)).render(np.array([time])))


def render_frames(motion: Motion, *, fps: float = DEFAULT_FPS, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW):
    """The pictures of ``motion`` at a fixed frame rate, from its first sample to its last.

    Parameters
    ----------
    motion : Motion
    fps : float
        Frames per second; frame ``k`` is at ``motion.times[0] + k / fps`` and
        the joint angles are linearly interpolated between samples.
    size : tuple of 2 int
        Image (width, height) [px].
    view : str
        The camera: ``"front"``, ``"three-quarter"``, ``"side"`` or ``"top"``
        (see :data:`~asmm.render.camera.VIEWS`).

    Yields
    ------
    ndarray of shape (height, width, 3), uint8
        ``floor(duration * fps) + 1`` RGB frames (the array of each frame is new).

    Raises
    ------
    InvalidInputError
        On a bad ``motion``, ``fps`` or ``size`` (when called, before the first frame).
    """
    motion = check_motion(motion)
    fps = check_fps(fps)
    size = check_size(size)
    player = _Player(motion, size, check_view(view))
    return player.render(_frame_times(motion, fps))


def write_png(motion: Motion, path, time: float, *, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW) -> Path:
    """Write the picture of ``motion`` at ``time`` as a PNG file.

    Parameters
    ----------
    motion : Motion
    path : path-like
        Ending in ``.png``; its folder must exist.  Written atomically.
    time : float
        Time [s] (see :func:`render_frame`).
    size : tuple of 2 int
        Image (width, height) [px].
    view : str
        The camera: ``"front"``, ``"three-quarter"``, ``"side"`` or ``"top"``
        (see :data:`~asmm.render.camera.VIEWS`).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InvalidInputError
        On a bad argument or a missing folder.
    """
    return write_pngs(motion, [(path, time)], size=size, view=view)[0]


def write_pngs(motion: Motion, stills, *, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW) -> list:
    """Write several pictures of ``motion`` as PNG files, drawn with one renderer.

    Parameters
    ----------
    motion : Motion
    stills : sequence of (path-like, float)
        Each file to write (ending in ``.png``, in an existing folder) and the time [s] it shows.
    size : tuple of 2 int
        Image (width, height) [px].
    view : str
        The camera: ``"front"``, ``"three-quarter"``, ``"side"`` or ``"top"``
        (see :data:`~asmm.render.camera.VIEWS`).

    Returns
    -------
    list of Path
    """
    import imageio.v3 as iio

    motion = check_motion(motion)
    size = check_size(size)
    view = check_view(view)
    stills = [(check_output_path(path, (".png",)), check_time(time)) for path, time in stills]
    player = _Player(motion, size, view)
    written = []
    for path, time in stills:
        image = next(player.render(np.array([np.clip(time, motion.times[0], motion.times[-1])])))
        with atomic_write(path, "wb") as handle:
            iio.imwrite(handle, image, extension=".png")
        written.append(path)
    return written


def write_video(motion: Motion, path, *, fps: float = DEFAULT_FPS, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW,
                progress=None) -> Path:
    """Write a video of ``motion``: MP4 (H.264) or animated GIF, chosen by the suffix of ``path``.

    Parameters
    ----------
    motion : Motion
    path : path-like
        Ending in ``.mp4`` or ``.gif``; its folder must exist.  The video is
        rendered into a temporary file beside it and moved into place at the
        end, so a failure leaves no partial file (and an existing file as it was).
    fps : float
        Frames per second of an MP4.  A GIF is written at half this rate.
    size : tuple of 2 int
        Frame (width, height) [px] of an MP4, both even (as H.264 with
        yuv420p chroma needs; :func:`~asmm.render.checks.check_size`).  A GIF is written at half
        this size (rounded down), to keep the file small.
    view : str
        The camera: ``"front"``, ``"three-quarter"``, ``"side"`` or ``"top"``
        (see :data:`~asmm.render.camera.VIEWS`).
    progress : callable, optional
        Called as ``progress(done, total)`` after each frame.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InvalidInputError
        On a bad argument (an unknown view among them), an unsupported suffix, an odd MP4 size or a
        missing folder.

    Notes
    -----
    MP4: libx264, yuv420p, constant rate factor :data:`MP4_CRF`, ``+faststart``,
    through imageio's ffmpeg plugin (the ffmpeg of imageio-ffmpeg).  GIF:
    Pillow, one 255-colour palette for the whole video (taken from frames at
    the start, middle and end, plus the marker colours), no dithering, looping.
    """
    path = check_output_path(path, VIDEO_SUFFIXES)
    mp4 = path.suffix.lower() == ".mp4"
    return write_videos(motion, path if mp4 else None, None if mp4 else path, fps=fps, size=size, view=view,
                        progress=progress)[0]


def write_videos(motion: Motion, mp4=None, gif=None, *, fps: float = DEFAULT_FPS, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW,
                 progress=None) -> list:
    """Write an MP4 and a GIF of ``motion`` from one rendering of its frames.

    Same output as two calls of :func:`write_video` (the GIF at half the size
    and half the rate, its frames averaged down from the MP4's), in about the
    time of the MP4 alone.

    Parameters
    ----------
    motion : Motion
    mp4, gif : path-like, optional
        The files to write (suffixes ``.mp4`` and ``.gif``); at least one.
    fps, size, view, progress
        As for :func:`write_video`.

    Returns
    -------
    list of Path
        The files written, MP4 first.
    """
    motion = check_motion(motion)
    fps = check_fps(fps)
    size = check_size(size, even=mp4 is not None)
    view = check_view(view)
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be a callable progress(done, total) or None, got {progress!r}")
    mp4 = None if mp4 is None else check_output_path(mp4, (".mp4",))
    gif = None if gif is None else check_output_path(gif, (".gif",))
    if mp4 is None and gif is None:
        raise InvalidInputError("write_videos needs an mp4 or a gif path, got neither")
    for path in (mp4, gif):
        if path is not None and not path.parent.is_dir():
            raise InvalidInputError(f"output file must be in an existing directory, got {str(path)!r}")
    _write_both(motion, mp4, gif, fps, size, view, progress)
    return [p for p in (mp4, gif) if p is not None]


def _palette_lookup(palette) -> np.ndarray:
    """Index of the nearest palette colour for every colour at 5 bits per channel, shape (32, 32, 32) uint8."""
    colours = np.asarray(palette.getpalette()[: 3 * 255], dtype=np.int32).reshape(-1, 3)  # the 255 quantized colours
    grid = (np.arange(32) * 8 + 4).astype(np.int32)
    rgb = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
    nearest = np.empty(rgb.shape[0], dtype=np.uint8)
    for start in range(0, rgb.shape[0], 4096):
        d = ((rgb[start:start + 4096, None, :] - colours[None]) ** 2).sum(axis=2)
        nearest[start:start + 4096] = np.argmin(d, axis=1)
    return nearest.reshape(32, 32, 32)


def _halve(frame: np.ndarray) -> np.ndarray:
    """A frame at half size, each pixel the mean of a 2 x 2 block (at least 1 x 1)."""
    h, w = max(1, frame.shape[0] // 2), max(1, frame.shape[1] // 2)
    if frame.shape[0] < 2 or frame.shape[1] < 2:
        return frame[:h, :w].copy()
    f = frame[: 2 * h, : 2 * w].astype(np.uint16)
    return ((f[0::2, 0::2] + f[1::2, 0::2] + f[0::2, 1::2] + f[1::2, 1::2] + 2) // 4).astype(np.uint8)


def _write_both(motion, mp4: Path | None, gif: Path | None, fps, size, view, progress):
    """Render the frames once; feed every frame to the MP4 and every other one, halved, to the GIF."""
    import imageio.v2 as imageio
    from PIL import Image


    player = _Player(motion, size, view)
    gif_every = 2 if mp4 is not None else 1  # a GIF alone is rendered at its own rate, half the MP4's
    times = _frame_times(motion, fps if mp4 is not None else fps / 2.0)
    with contextlib.ExitStack() as stack:
        writer = palette = None
        images = []
        if mp4 is not None:
            tmp = stack.enter_context(atomic_path(mp4, suffix=".mp4"))
            writer = imageio.get_writer(
                tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p",
                macro_block_size=2, quality=None, ffmpeg_log_level="error",
                output_params=["-crf", str(MP4_CRF), "-preset", "veryfast", "-movflags", "+faststart"])
            stack.callback(writer.close)  # closed before the file is published (callbacks run last-in first)
        if gif is not None:
            # one palette for the whole video, so that still parts do not flicker
            probe = [next(player.render(np.array([times[i]]))) for i in sorted({0, len(times) // 2, len(times) - 1})]
            samples = [_halve(f) for f in probe]
            swatch = np.zeros((8, samples[0].shape[1], 3), dtype=np.uint8)
            for i, name in enumerate((*SIDES, "skin", "shirt")):
                swatch[2 * i:2 * i + 2] = (255 * np.array(COLOURS[name])).astype(np.uint8)
            palette = Image.fromarray(np.concatenate(samples + [swatch])).quantize(
                colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
            lookup, colours = _palette_lookup(palette), palette.getpalette()
        for k, frame in enumerate(_rendered(motion, size, view, times, player)):
            if writer is not None:
                writer.append_data(frame)
            if palette is not None and k % gif_every == 0:
                small = _halve(frame) >> 3
                image = Image.fromarray(lookup[small[..., 0], small[..., 1], small[..., 2]], mode="P")
                image.putpalette(colours)
                images.append(image)
            if progress is not None:
                progress(k + 1, len(times))
        if gif is not None:
            period_cs = 200.0 / fps  # GIF delays are centiseconds; the GIF runs at half the rate
            durations = (10 * np.diff(np.round(np.arange(len(images) + 1) * period_cs))).astype(int).tolist()
            with atomic_write(gif, "wb") as handle:
                images[0].save(handle, format="GIF", save_all=True, append_images=images[1:], duration=durations,
                               loop=0, optimize=False, disposal=1)
