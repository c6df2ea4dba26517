import threading
import time
from pathlib import Path

import numpy as np
import pytest

from asmm.character.body import Character
from asmm.errors import InvalidInputError
from asmm.gestures.gesture_file import load_gesture_file, parse_gesture_text
from asmm.gestures.gesture_writer import gesture_file_text
from asmm.gestures.program import EXPRESSIVITY_PRESETS, HandTarget
from asmm.gestures.scheduler import Scheduler
from asmm.gestures.targets import hand_shape, place_position
from asmm.gestures.wall_clock import HISTORY_SECONDS, WallClock

CHARACTER = Character()
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def wrist(q_arm, side="right"):
    return CHARACTER.arm(side).frames(q_arm)[..., 5, :3, 3]


def test_a_program_played_on_the_wall_clock_moves_exactly_as_offline():
    program, _ = load_gesture_file(EXAMPLES / "pointing.yaml", CHARACTER)
    offline = Scheduler(CHARACTER).run(program)
    clock = WallClock(Scheduler(CHARACTER))
    clock.start_recording()
    clock.play(program)
    for _ in range(offline.n_frames + 5):  # the step_now of the thread, without the waits
        clock.step_now()
    live = clock.stop_recording().motion
    n = offline.n_frames
    for name in CHARACTER.chains:
        assert np.array_equal(live.q[name][:n], offline.q[name]), name
    assert [c.text for c in live.captions] == [c.text for c in offline.captions]


def test_a_tracked_target_is_handed_over_once_and_then_moved():
    scheduler = Scheduler(CHARACTER)
    scheduler.start()
    a = place_position(CHARACTER, "chest right near")
    assert scheduler.track("right", a) is True
    scheduler.step()
    arm = scheduler.states["right_arm"]
    elapsed = arm.time_on_target()
    assert scheduler.track("right", a + [0.0, 0.0, 0.05]) is False  # moved, not handed over again
    scheduler.step()
    assert arm.time_on_target() > elapsed  # the GO signal's clock carries on
    assert np.allclose(arm.current_target_position(), a + [0.0, 0.0, 0.05])
    scheduler.hand_over([HandTarget("right", position=a)])
    assert scheduler.track("right", a) is True  # another target took the wrist: a new tracked target


def test_the_thread_follows_a_target_given_from_outside_within_two_seconds():
    target = place_position(CHARACTER, "chest right near")
    with WallClock(Scheduler(CHARACTER)) as clock:
        started = time.perf_counter()
        threading.Thread(target=clock.track, args=("right", target)).start()
        while time.perf_counter() - started < 2.0:
            snap = clock.snapshot()
            if np.linalg.norm(wrist(snap.q["right_arm"]) - target) < 0.02:
                break
            time.sleep(0.01)
        assert np.linalg.norm(wrist(snap.q["right_arm"]) - target) < 0.02
        assert snap.rate_hz == pytest.approx(50.0, rel=0.2)
        assert snap.step_ms > 0
    assert clock._thread is None  # closed


def test_bad_requests_are_refused_when_made():
    clock = WallClock(Scheduler(CHARACTER))
    with pytest.raises(InvalidInputError, match="side"):
        clock.track("middle", [0.0, 0.3, 1.2])
    with pytest.raises(InvalidInputError, match="finite"):
        clock.track("right", [np.nan, 0.3, 1.2])
    with pytest.raises(InvalidInputError, match="HandTarget"):
        clock.give(["right"])
    with pytest.raises(InvalidInputError, match="nothing is being recorded"):
        clock.stop_recording()


def test_only_the_last_seconds_are_kept_while_not_recording():
    clock = WallClock(Scheduler(CHARACTER))
    for _ in range(int(2.5 * HISTORY_SECONDS / clock.dt)):
        clock.step_now()
    assert clock.scheduler.n_recorded <= 2 * HISTORY_SECONDS / clock.dt + 1


def test_a_recording_replays_as_a_gesture_file():
    clock = WallClock(Scheduler(CHARACTER))
    start = place_position(CHARACTER, "chest right near")
    clock.start_recording()
    clock.give(HandTarget("left", shape=hand_shape("fist")))
    for k in range(60):  # a drag: the target moves up 10 cm over 1.2 s, then stays
        clock.track("right", start + [0.0, 0.0, 0.1 * min(k, 40) / 40])
        clock.step_now()
    for _ in range(60):
        clock.step_now()
    recording = clock.stop_recording()
    assert recording.motion.duration == pytest.approx(2.4, abs=0.03)
    program = recording.program()
    (gesture,) = program.gestures
    dragged = [t for t in gesture.targets if t.side == "right"][0]
    assert dragged.path is not None and np.allclose(dragged.path[-1, 1:], start + [0.0, 0.0, 0.1])
    text = gesture_file_text(program)
    replay, warnings = parse_gesture_text(text, CHARACTER)
    assert warnings == []
    motion = Scheduler(CHARACTER).run(replay)
    assert np.linalg.norm(wrist(motion.q["right_arm"][-1]) - (start + [0.0, 0.0, 0.1])) < 0.02
    assert np.allclose(wrist(recording.motion.q["right_arm"][-1]), wrist(motion.q["right_arm"][-1]), atol=0.02)
    assert np.linalg.norm(motion.q["left_index"][-1] - hand_shape("fist")["index"]) < np.radians(5)


def test_a_recording_keeps_the_expressivity_of_each_target():
    clock = WallClock(Scheduler(CHARACTER))
    calm, energetic = EXPRESSIVITY_PRESETS["calm"], EXPRESSIVITY_PRESETS["energetic"]
    clock.start_recording()
    clock.give(HandTarget("right", position=place_position(CHARACTER, "chest right near")), calm)
    for _ in range(30):
        clock.step_now()
    clock.give(HandTarget("left", shape=hand_shape("fist")), energetic)
    for _ in range(30):
        clock.step_now()
    (gesture,) = clock.stop_recording().program().gestures
    assert gesture.expressivity == calm
    assert [t.expressivity for t in gesture.targets] == [None, energetic]


def test_a_program_needs_something_handed_over():
    clock = WallClock(Scheduler(CHARACTER))
    clock.start_recording()
    clock.step_now()
    with pytest.raises(InvalidInputError, match="nothing was handed over"):
        clock.stop_recording().program()


def test_a_recording_begun_away_from_rest_replays_from_its_first_pose():
    clock = WallClock(Scheduler(CHARACTER))
    target = place_position(CHARACTER, "chest right near")
    clock.track("right", target)
    for _ in range(80):
        clock.step_now()
    clock.start_recording()
    clock.give(HandTarget("right", shape=hand_shape("fist")))
    for _ in range(30):
        clock.step_now()
    recording = clock.stop_recording()
    first, second = recording.program().gestures
    assert first.name == "to the start of the recording" and [t.side for t in first.targets] == ["right"]
    assert np.allclose(first.targets[0].position, wrist(recording.motion.q["right_arm"][0]))
    motion = Scheduler(CHARACTER).run(recording.program())
    assert np.linalg.norm(wrist(motion.q["right_arm"][-1]) - target) < 0.03


def test_a_failing_step_is_logged_once_and_the_clock_goes_on(caplog):
    clock = WallClock(Scheduler(CHARACTER))
    program, _ = load_gesture_file(EXAMPLES / "pointing.yaml", CHARACTER)

    def broken(gesture):
        raise RuntimeError("broken gesture")
        yield

    clock.scheduler.playing = broken
    clock.play(program)
    with caplog.at_level("ERROR", logger="asmm.gestures.wall_clock"):
        for _ in range(3):
            clock.step_now()
    assert sum("control step failed" in r.getMessage() for r in caplog.records) == 1
    assert clock.snapshot().playing == ""
    assert clock.snapshot().time > 0
