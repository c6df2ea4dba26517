"""The demo program and the files of animate."""

from pathlib import Path

import numpy as np

from asmm.animation import animate, demo_program
from asmm.character.body import Character
from asmm.gestures import Gesture, HandTarget, MotorProgram, Scheduler, load_gesture_file

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CHARACTER = Character()


def same_target(a: HandTarget, b: HandTarget) -> bool:
    def same(x, y):
        return (x is None and y is None) or (x is not None and y is not None and np.array_equal(x, y))

    shapes = (a.shape is None and b.shape is None) or (
        a.shape is not None and b.shape is not None and a.shape.keys() == b.shape.keys()
        and all(np.array_equal(a.shape[f], b.shape[f]) for f in a.shape))
    return (a.side, a.at, a.label, a.sync) == (b.side, b.at, b.label, b.sync) and shapes and all(
        same(getattr(a, part), getattr(b, part)) for part in ("position", "path", "palm"))


def test_the_demo_starts_with_the_figure_11_file():
    file_program, warnings = load_gesture_file(EXAMPLES / "figure11.yaml", CHARACTER)
    demo = demo_program(CHARACTER).gestures[:len(file_program.gestures)]
    assert warnings == [] and len(file_program.gestures) == 2
    for ours, theirs in zip(demo, file_program.gestures):
        assert ours.name == f"figure 11: {theirs.name}"
        assert (ours.expressivity, ours.hold, ours.timeout) == (theirs.expressivity, theirs.hold, theirs.timeout)
        assert len(ours.targets) == len(theirs.targets)
        assert all(same_target(a, b) for a, b in zip(ours.targets, theirs.targets))
    # the caption of figure 11: the right hand, then the left hand
    assert [g.targets[0].side for g in demo] == ["right", "left"]


def test_the_demo_pairs_are_mirror_images():
    for gesture in demo_program(CHARACTER).gestures:
        sides = [t.side for t in gesture.targets]
        if sides == ["right", "left"]:
            right, left = gesture.targets
            assert same_target(right.mirrored(), left), gesture.name


def test_the_summary_says_the_tolerance_of_the_arm_controllers(tmp_path):
    unreachable = HandTarget("right", position=[0.2, 1.5, 1.3], label="far ahead")
    program = MotorProgram([Gesture("too far", [unreachable], timeout=0.2, hold=0.0)])
    result = animate(program, tmp_path, character=CHARACTER, gif=False, fps=5, size=(96, 72), stills=False)
    arm = Scheduler(CHARACTER).controllers()["right_arm"]
    tolerance = arm.neutral_params[0].tolerance
    assert result.summary["targets"][0]["reached_s"] is None
    assert f"| right_arm | far ahead | 0.0 | not within {tolerance:g} m |" in (tmp_path / "summary.md").read_text()
