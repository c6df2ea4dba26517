import numpy as np

from asmm.gestures.gesture_file import load_gesture_file
from asmm.gestures.scheduler import Scheduler
from asmm.gestures.targets import place_position
from asmm.gestures.wall_clock import WallClock
from asmm.kinematics.body import Character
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
