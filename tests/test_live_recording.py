import numpy as np
import pytest

from asmm.character.body import Character
from asmm.errors import InvalidInputError
from asmm.fileio import MANIFEST, TMP_MARK
from asmm.gestures.gesture_file import load_gesture_file
from asmm.gestures.scheduler import Scheduler
from asmm.gestures.targets import place_position
from asmm.gestures.wall_clock import WallClock
from asmm.live import recording as recording_module
from asmm.live.recording import save_recording

CHARACTER = Character()


def test_a_recording_is_written_as_bvh_video_and_a_gesture_file_that_replays_it(tmp_path):
    clock = WallClock(Scheduler(CHARACTER))
    target = place_position(CHARACTER, "chest right near")
    clock.start_recording()
    clock.track("right", target)
    for _ in range(40):
        clock.step_now()
    recording = clock.stop_recording()
    files = save_recording(recording, tmp_path / "rec", fps=10)
    assert set(files) == {"bvh", "video", "gesture"}
    text = files["bvh"].read_text()
    assert f"Frames: {recording.motion.n_frames}" in text
    assert files["video"].stat().st_size > 1000
    program, warnings = load_gesture_file(files["gesture"], CHARACTER)
    assert warnings == []
    assert files["gesture"].read_text().startswith("# Recorded in the live viewer")
    replay = Scheduler(CHARACTER).run(program)
    n = recording.motion.n_frames
    assert np.allclose(replay.q["right_arm"][:n], recording.motion.q["right_arm"], atol=1e-9)  # the same steps
    assert not (files["bvh"].parent / "motion.mp4.tmp").exists()
    assert save_recording(recording, tmp_path / "no_video", video=False).keys() == {"bvh", "gesture"}


def _short_recording():
    clock = WallClock(Scheduler(CHARACTER))
    clock.start_recording()
    clock.track("right", place_position(CHARACTER, "chin right near"))
    for _ in range(10):
        clock.step_now()
    return clock.stop_recording()


def test_a_recording_goes_into_a_fresh_folder_swapped_in_whole(tmp_path, monkeypatch):
    recording = _short_recording()
    folder = tmp_path / "rec"
    first = save_recording(recording, folder, fps=10)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert set(before) == {"motion.bvh", "motion.mp4", "gesture.yaml", MANIFEST}
    assert first["gesture"] == folder / "gesture.yaml"

    def fail(*args, **kwargs):
        raise RuntimeError("stopped while saving")

    monkeypatch.setattr(recording_module, "write_gesture_file", fail)  # after the BVH and the MP4 are written
    with pytest.raises(RuntimeError, match="stopped while saving"):
        save_recording(recording, folder, fps=10)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before  # the earlier recording as it was
    assert [p.name for p in tmp_path.iterdir()] == ["rec"]  # no temporary folder left
    monkeypatch.undo()
    save_recording(recording, folder, video=False)
    assert sorted(p.name for p in folder.iterdir()) == sorted([MANIFEST, "gesture.yaml", "motion.bvh"])  # whole
    assert not [p for p in tmp_path.rglob("*") if TMP_MARK in p.name]


def test_a_recording_does_not_replace_a_file_of_the_user(tmp_path):
    folder = tmp_path / "rec"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    (folder / "gesture.yaml").write_text("name: mine\n")
    with pytest.raises(InvalidInputError, match="holds 'gesture.yaml', which asmm writes but did not write there"):
        save_recording(_short_recording(), folder, video=False)
    assert (folder / "gesture.yaml").read_text() == "name: mine\n"
    assert sorted(p.name for p in folder.iterdir()) == ["gesture.yaml", "notes.txt"]
