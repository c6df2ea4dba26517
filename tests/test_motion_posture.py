"""Posture measures of a motion (motion.posture), pinned on the demo and every example."""

from pathlib import Path

import numpy as np
import pytest

from asmm.animation import demo_program
from asmm.character.body import Character
from asmm.character.cache import wrist_maps
from asmm.control import LearningSettings
from asmm.errors import InvalidInputError
from asmm.gestures import Scheduler, load_gesture_file
from asmm.motion.posture import elbow_asymmetry, hands_gap, intrusion_frames, rest_error

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CHARACTER = Character()


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    maps, _ = wrist_maps(CHARACTER, LearningSettings(n_samples=20_000), cache=tmp_path_factory.mktemp("cache"))
    return Scheduler(CHARACTER, maps)


@pytest.fixture(scope="module")
def demo(scheduler):
    return scheduler.run(demo_program(CHARACTER))


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.yaml")) + ["asmm demo"])
def test_no_upper_arm_or_forearm_inside_the_body(scheduler, demo, name):
    motion = demo if name == "asmm demo" else scheduler.run(load_gesture_file(EXAMPLES / name, CHARACTER)[0])
    assert not intrusion_frames(motion).any()


def test_the_demo_rests_exactly(demo):
    motion = demo
    rests = [c for c in motion.captions if c.text == "back to rest"]
    assert len(rests) == 2
    for caption in rests:
        assert max(rest_error(motion, caption.end - motion.dt).values()) < np.radians(2.0)


def test_mirrored_two_hand_targets_end_with_mirrored_elbows(scheduler):
    program, _ = load_gesture_file(EXAMPLES / "both_hands.yaml", CHARACTER)
    motion = scheduler.run(program)
    both = [c for c, g in zip(motion.captions, program.gestures)
            if len(g.targets) == 2 and np.allclose(g.targets[1].position, g.targets[0].mirrored().position)]
    assert both
    for caption in both:
        assert elbow_asymmetry(motion, caption.end - motion.dt) < 0.05


def test_a_limb_through_the_body_is_counted(demo):
    motion = demo.slice(0.0, 1.0)
    q = {name: angles.copy() for name, angles in motion.q.items()}
    q["right_arm"][:] = np.radians([0.0, -5.0, 70.0, 100.0, 0.0, 0.0, 0.0])  # the forearm across the chest
    crossed = type(motion)(motion.character, motion.times, q)
    assert intrusion_frames(crossed).all()
    assert rest_error(crossed, 0.5)["right"] == pytest.approx(np.radians(100.0 - 15.0))  # the elbow rests at 15 deg
    with pytest.raises(InvalidInputError, match="time must be within the motion"):
        rest_error(crossed, 5.0)


def test_the_hands_gap_is_wide_at_rest_and_negative_for_hands_inside_each_other(demo):
    motion = demo.slice(0.0, 1.0)
    assert hands_gap(motion).shape == (motion.n_frames,) and hands_gap(motion)[0] > 0.2  # hanging at the sides
    q = {name: angles.copy() for name, angles in motion.q.items()}
    q["right_arm"][:] = np.radians([0.0, -30.0, 0.0, 60.0, 0.0, 0.0, 0.0])  # the hand across the midline
    q["left_arm"][:] = q["right_arm"][0]  # (the left arm is the right one mirrored: the same angles, mirrored)
    crossed = hands_gap(type(motion)(motion.character, motion.times, q))
    assert (crossed < 0).all()
    with pytest.raises(InvalidInputError, match="motion"):
        hands_gap("not a motion")
