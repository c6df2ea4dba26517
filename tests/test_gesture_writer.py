import numpy as np

from asmm.gestures.gesture_file import load_gesture_file, parse_gesture_text
from asmm.gestures.gesture_writer import gesture_file_text, write_gesture_file
from asmm.gestures.program import EXPRESSIVITY_PRESETS, Gesture, HandTarget, MotorProgram
from asmm.gestures.targets import hand_shape
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def same_target(a, b):
    for name in ("position", "path", "palm"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            assert np.allclose(x, y, atol=1e-6), name
    assert (a.side, a.at, a.sync, a.rest, a.expressivity) == (b.side, b.at, b.sync, b.rest, b.expressivity)
    if a.shape is not None:
        assert all(np.allclose(a.shape[f], b.shape[f], atol=1e-6) for f in a.shape)


def test_every_example_reads_back_the_same():
    for path in sorted(EXAMPLES.glob("*.yaml")):
        program, _ = load_gesture_file(path)
        again, _ = parse_gesture_text(gesture_file_text(program))
        assert again.name == program.name
        for g, h in zip(program.gestures, again.gestures, strict=True):
            assert (g.name, g.expressivity, g.hold, g.timeout) == (h.name, h.expressivity, h.hold, h.timeout)
            for a, b in zip(g.targets, h.targets, strict=True):
                same_target(a, b)


def test_paths_rests_and_a_comment(tmp_path):
    program = MotorProgram([Gesture("g", [
        HandTarget("right", 0.5, path=[[0.0, 0.2, 0.3, 1.2], [1.0, 0.2, 0.3, 1.3]], sync="s"),
        HandTarget("left", 1.0, rest=True, shape=hand_shape("fist")),
    ], expressivity=EXPRESSIVITY_PRESETS["calm"])], name="mine")
    path = write_gesture_file(program, tmp_path / "g.yaml", comment="first line\nsecond")
    text = path.read_text()
    assert text.startswith("# first line\n# second\n")
    again, _ = load_gesture_file(path)
    for a, b in zip(program.gestures[0].targets, again.gestures[0].targets, strict=True):
        same_target(a, b)
    assert again.gestures[0].expressivity == EXPRESSIVITY_PRESETS["calm"]


def test_a_target_keeps_its_own_expressivity():
    energetic = EXPRESSIVITY_PRESETS["energetic"]
    program = MotorProgram([Gesture("g", [
        HandTarget("right", position=[0.2, 0.3, 1.3]),
        HandTarget("right", 1.0, position=[0.25, 0.35, 1.4], expressivity=energetic),
    ], expressivity=EXPRESSIVITY_PRESETS["calm"])])
    text = gesture_file_text(program)
    assert text.count("expressivity") == 2
    again, _ = parse_gesture_text(text)
    first, second = again.gestures[0].targets
    assert first.expressivity is None and second.expressivity == energetic
    assert second.mirrored().expressivity == energetic
