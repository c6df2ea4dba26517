"""What the live viewer records, written as an animator's files: BVH, MP4 and a gesture file.

:func:`save_recording` writes a :class:`~asmm.gestures.wall_clock.Recording`
with the writers of the offline program (:func:`asmm.export.write_bvh`,
:func:`asmm.render.write_video`) and
:func:`~asmm.gestures.gesture_writer.write_gesture_file` for the targets, so
that ``asmm animate gesture.yaml`` plays the recorded gesture again.

A recording's folder is written as the output folders of ``asmm demo`` are
(:func:`asmm.fileio.fresh_folder`): into a fresh temporary folder beside it, swapped in whole at
the end, so that a save stopped midway leaves nothing half-written and an earlier recording of the
same folder as it was.
"""

from __future__ import annotations

from pathlib import Path

from ..export import write_bvh
from ..fileio import fresh_folder
from ..gestures.gesture_writer import write_gesture_file
from ..render import write_video
from ..render.checks import DEFAULT_FPS

__all__ = ["RECORDING_FILES", "save_recording"]

#: The files :func:`save_recording` writes.
RECORDING_FILES = frozenset({"motion.bvh", "motion.mp4", "gesture.yaml"})


def save_recording(recording, folder, *, fps: int = DEFAULT_FPS, video: bool = True) -> dict:
    """Write ``motion.bvh``, ``motion.mp4`` and ``gesture.yaml`` of ``recording`` into ``folder`` (created).

    Parameters
    ----------
    recording : Recording
    folder : path-like
        The recording's folder: a new name, or a folder of an earlier recording (replaced whole).
    fps : int
        Video frame rate.
    video : bool
        False leaves the MP4 out (it takes the longest).

    Returns
    -------
    dict of str to Path
        ``"bvh"``, ``"video"`` (unless ``video`` is False), ``"gesture"``.

    Raises
    ------
    InvalidInputError
        If ``folder`` cannot be written, or holds a file of one of these names that asmm did not
        write (see :func:`asmm.fileio.check_output_folder`).
    """
    folder = Path(folder)
    with fresh_folder(folder, RECORDING_FILES.__contains__, "folder") as work:  # checks the folder first
        files = {"bvh": write_bvh(recording.motion, work / "motion.bvh")}
        if video:
            files["video"] = write_video(recording.motion, work / "motion.mp4", fps=fps)
        comment = (f"Recorded in the live viewer: {recording.motion.duration:.2f} s at "
                   f"{1.0 / recording.motion.dt:g} Hz.\nPlay it again with: asmm animate {folder / 'gesture.yaml'}")
        files["gesture"] = write_gesture_file(recording.program(), work / "gesture.yaml", comment)
    return {name: folder / path.name for name, path in files.items()}
