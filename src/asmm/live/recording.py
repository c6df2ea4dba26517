"""What the live viewer records, written as an animator's files: BVH, MP4 and a gesture file.

:func:`save_recording` writes a :class:`~asmm.gestures.wall_clock.Recording`
with the writers of the offline program (:func:`asmm.export.write_bvh`,
:func:`asmm.render.write_video`) and
:func:`~asmm.gestures.gesture_writer.write_gesture_file` for the targets, so
that ``asmm animate gesture.yaml`` plays the recorded gesture again.
"""

from __future__ import annotations

from pathlib import Path

from ..export import write_bvh
from ..gestures.gesture_writer import write_gesture_file
from ..render import write_video

__all__ = ["save_recording"]


def save_recording(recording, folder, *, fps: int = 25, video: bool = True) -> dict:
    """Write ``motion.bvh``, ``motion.mp4`` and ``gesture.yaml`` of ``recording`` into ``folder`` (created).

    Parameters
    ----------
    recording : Recording
    folder : path-like
    fps : int
        Video frame rate.
    video : bool
        False leaves the MP4 out (it takes the longest).

    Returns
    -------
    dict of str to Path
        ``"bvh"``, ``"video"`` (unless ``video`` is False), ``"gesture"``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = {"bvh": write_bvh(recording.motion, folder / "motion.bvh")}
    if video:
        files["video"] = write_video(recording.motion, folder / "motion.mp4", fps=fps)
    comment = (f"Recorded in the live viewer: {recording.motion.duration:.2f} s at "
               f"{1.0 / recording.motion.dt:g} Hz.\nPlay it again with: asmm animate {folder / 'gesture.yaml'}")
    files["gesture"] = write_gesture_file(recording.program(), folder / "gesture.yaml", comment)
    return files
