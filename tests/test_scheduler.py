import numpy as np
import pytest

from asmm.character.arm import ARM_REST, arm_wrist_chain
from asmm.character.body import Character
from asmm.control import LearningSettings, learn_asmm_map
from asmm.errors import InvalidInputError
from asmm.gestures.program import EXPRESSIVITY_PRESETS, Expressivity, Gesture, HandTarget, MotorProgram
from asmm.gestures.scheduler import Scheduler
from asmm.gestures.targets import hand_shape, palm_direction, place_position

CHARACTER = Character()


def place(text, mirror=False):
    return place_position(CHARACTER, text, mirror)


def wrist_path(motion, side="right"):
    return motion.character.chains[f"{side}_arm"].frames(motion.q[f"{side}_arm"])[:, 5, :3, 3]


def test_a_reach_arrives_and_the_motion_holds_every_chain():
    program = MotorProgram([Gesture("reach", [HandTarget("right", position=place("chest right near"), shape=hand_shape("fist"))])])
    motion = Scheduler(CHARACTER).run(program)
    assert set(motion.q) == set(CHARACTER.chains)
    assert np.allclose(np.diff(motion.times), 0.02)
    (mark,) = motion.targets
    assert mark.reached_at is not None and mark.reached_at < motion.duration
    assert np.linalg.norm(wrist_path(motion)[-1] - place("chest right near")) < 0.02
    fist = hand_shape("fist")
    assert np.linalg.norm(motion.q["right_index"][-1] - fist["index"]) < np.radians(5)
    assert np.allclose(motion.q["left_arm"], ARM_REST)  # the other arm was given nothing: it stays at rest


def test_coarticulation_takes_up_the_next_target_before_the_previous_is_reached():
    a, b = place("chest right near"), place("chin centre far")
    early = MotorProgram([Gesture("two", [HandTarget("right", 0.0, position=a), HandTarget("right", 0.5, position=b)])])
    late = MotorProgram([Gesture("one", [HandTarget("right", 0.0, position=a)]), Gesture("two", [HandTarget("right", 0.0, position=b)])])
    m_early, m_late = Scheduler(CHARACTER).run(early), Scheduler(CHARACTER).run(late)
    first, second = m_early.targets
    assert second.start == pytest.approx(0.5)
    i = int(round(0.5 / 0.02))
    assert np.linalg.norm(wrist_path(m_early)[i] - a) > 0.1  # still far from the first target
    assert first.reached_at is None  # never stopped there
    assert np.linalg.norm(wrist_path(m_early)[-1] - b) < 0.02
    # without co-articulation the hand comes to rest between the two; with it, it never stops
    v_early = m_early.speed("right_arm")
    v_late = m_late.speed("right_arm")
    j = int(round(m_late.targets[1].start / 0.02))
    assert v_late[j - 1] < 0.05 * v_late.max()
    k = int(np.argmax(np.linalg.norm(wrist_path(m_early) - b, axis=1) < 0.1))  # nearly at the second target
    assert v_early[i:k].min() > 0.15 * v_early.max()
    assert m_early.duration < m_late.duration


@pytest.mark.parametrize("sync", [None, "together"])
def test_synchronised_hands_arrive_together(sync):
    # a long reach and a short one: unsynchronised, the short one arrives first (Fitts' law: sooner, not in proportion)
    near_rest = Scheduler(CHARACTER).controllers()["left_arm"].rest_wrist + [0.0, 0.06, 0.03]
    targets = [
        HandTarget("right", position=place("head right far"), sync=sync),
        HandTarget("left", position=near_rest, sync=sync),
    ]
    motion = Scheduler(CHARACTER).run(MotorProgram([Gesture("both", targets)]))
    right, left = motion.targets
    gap = abs(right.reached_at - left.reached_at)
    if sync:
        assert gap <= 0.1  # tolerance of this test: 5 control steps
    else:
        assert gap > 0.2


def test_fingers_and_arm_of_one_target_arrive_together():
    target = HandTarget("right", position=place("chest centre far"), shape=hand_shape("point"), sync="t")
    scheduler = Scheduler(CHARACTER)
    motion = scheduler.run(MotorProgram([Gesture("point", [target])]))
    arm_arrival = motion.targets[0].reached_at
    point = hand_shape("point")
    index_error = np.linalg.norm(motion.q["right_index"] - point["index"], axis=1)
    finger_arrival = motion.times[np.argmax(index_error < np.radians(5))]
    assert abs(finger_arrival - arm_arrival) <= 0.2


def test_a_moving_target_is_tracked():
    path = np.array([[0.0, *place("chest right near")], [2.0, *place("chin centre near")]])
    target = HandTarget("right", path=path)
    motion = Scheduler(CHARACTER).run(MotorProgram([Gesture("track", [target], hold=0.0, timeout=3.0)]))
    wrist = wrist_path(motion)
    i = int(round(1.6 / 0.02))
    assert np.linalg.norm(wrist[i] - target.position_at(1.6)) < 0.12  # follows, with a lag
    assert np.linalg.norm(wrist[-1] - path[-1, 1:]) < 0.03


def test_expressivity_changes_timing_not_destination():
    goal = place("chin right far")
    durations = {}
    for name in ("calm", "energetic"):
        g = Gesture(name, [HandTarget("right", position=goal)], expressivity=EXPRESSIVITY_PRESETS[name], hold=0.0)
        motion = Scheduler(CHARACTER).run(MotorProgram([g]))
        assert np.linalg.norm(wrist_path(motion)[-1] - goal) < 0.02
        durations[name] = motion.targets[0].reached_at
    assert durations["energetic"] < 0.6 * durations["calm"]


def test_a_mark_says_how_much_faster_than_neutral_its_movement_was_planned():

    calm = EXPRESSIVITY_PRESETS["calm"]
    program = MotorProgram([
        Gesture("neutral", [HandTarget("right", position=place("chest right far"))], hold=0.0),
        Gesture("calm", [HandTarget("right", position=place("chin right far"))], expressivity=calm, hold=0.0),
        Gesture("both", [HandTarget("right", position=place("waist right near"), sync="s"),
                         HandTarget("left", position=place("shoulder right far", mirror=True), sync="s")], hold=0.0),
    ])
    marks = Scheduler(CHARACTER).run(program).targets
    assert marks[0].time_scale == 1.0
    s, k, f = calm.speed, 2.0 ** (2.0 * (calm.tension - 0.5)), 3.0 ** (2.0 * (calm.fluidity - 0.5))
    assert marks[1].time_scale == pytest.approx(s * k / np.sqrt(f)) and marks[1].time_scale < 1.0  # Expressivity's Notes
    by_chain = {m.chain: m.time_scale for m in marks[2:]}
    assert min(by_chain.values()) < 1.0 and max(by_chain.values()) == 1.0  # the shorter reach slowed to arrive with the other


def test_a_target_with_its_own_expressivity_is_reached_with_it():
    goal = place("chin right far")
    times = {}
    for own in (None, EXPRESSIVITY_PRESETS["energetic"]):
        g = Gesture("g", [HandTarget("right", position=goal, expressivity=own)],
                    expressivity=EXPRESSIVITY_PRESETS["calm"], hold=0.0)
        times[own is None] = Scheduler(CHARACTER).run(MotorProgram([g])).targets[0].reached_at
    assert times[False] < 0.6 * times[True]  # the target's energetic, not the gesture's calm


def test_palm_orientation_is_reached_with_a_learned_map():
    maps = {"right": learn_asmm_map(arm_wrist_chain(CHARACTER.arm("right")), LearningSettings(n_samples=20000), rng=0)}
    target = HandTarget("right", position=place("chest right far"), palm=palm_direction("inward"))
    scheduler = Scheduler(CHARACTER, maps)
    motion = scheduler.run(MotorProgram([Gesture("palm", [target])]))
    arm = CHARACTER.arm("right")
    frames = arm.frames(motion.q["right_arm"][-1])
    normal = frames[-1, :3, :3] @ np.array([-1.0, 0.0, 0.0])
    assert np.degrees(np.arccos(normal @ palm_direction("inward"))) < 10
    assert np.linalg.norm(frames[5, :3, 3] - place("chest right far")) < 0.02


def test_bad_input():
    with pytest.raises(InvalidInputError, match="program must be a MotorProgram"):
        Scheduler(CHARACTER).run("wave")
    with pytest.raises(InvalidInputError, match="wrist_maps keys"):
        Scheduler(CHARACTER, {"middle": None})
    with pytest.raises(InvalidInputError, match="tension must be between 0 and 1"):
        Expressivity(tension=2)
    with pytest.raises(InvalidInputError, match="at least one of"):
        HandTarget("right")
    with pytest.raises(InvalidInputError, match="position must contain only finite numbers"):
        HandTarget("right", position=[np.nan, 0.0, 1.0])
    with pytest.raises(InvalidInputError, match=r"position must have shape \(3,\)"):
        HandTarget("right", position=[0.0, 1.0])
    with pytest.raises(InvalidInputError, match="palm must be a name or a non-zero vector"):
        HandTarget("right", palm=[0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="shape must map each of"):
        HandTarget("right", shape={"index": np.zeros(4)})
    with pytest.raises(InvalidInputError, match="at must be at most 600"):
        HandTarget("right", at=1e6, palm=[0.0, 0.0, 1.0])
    with pytest.raises(InvalidInputError, match="targets must be HandTarget"):
        Gesture("g", ["wave"])
    with pytest.raises(InvalidInputError, match="dt must be between"):
        Scheduler(CHARACTER, dt=0.5)


def test_two_targets_for_one_part_at_once_the_later_wins():
    goal = place("chest right near")
    targets = [
        HandTarget("right", position=place("shoulder right far"), sync="s"),
        HandTarget("left", position=place("chin left far"), sync="s"),
        HandTarget("right", position=goal),
    ]
    motion = Scheduler(CHARACTER).run(MotorProgram([Gesture("g", targets)]))
    assert np.linalg.norm(wrist_path(motion)[-1] - goal) < 0.02
    assert sorted(m.chain for m in motion.targets) == ["left_arm", "right_arm"]  # no mark for the target that lost
    (right,) = [m for m in motion.targets if m.chain == "right_arm"]
    np.testing.assert_allclose(right.position, goal)


def test_a_gesture_already_done_still_takes_a_step():
    program = MotorProgram([Gesture("nothing to do", [HandTarget("right", shape=hand_shape("relaxed"))], hold=0.0)])
    motion = Scheduler(CHARACTER).run(program)
    assert motion.n_frames >= 2


def test_a_moving_target_is_reached_only_at_the_end_of_its_path():
    start = place("chest right near")
    path = np.array([[0.0, *start], [1.5, *place("chin centre near")]])
    program = MotorProgram([Gesture("ready", [HandTarget("right", position=start)]),
                            Gesture("track", [HandTarget("right", path=path)])])
    motion = Scheduler(CHARACTER).run(program)
    mark = motion.targets[1]
    assert mark.reached_at is not None and mark.reached_at - mark.start >= 1.5 - 1e-9


@pytest.mark.parametrize("where", ["chest centre far", "chin centre near"])
def test_both_hands_sent_to_one_place_meet_side_by_side_touching(where):
    from asmm.gestures.hands import HAND_SEPARATION
    from asmm.motion.posture import elbow_asymmetry, hands_gap

    target = HandTarget("right", position=place(where), sync="both")
    motion = Scheduler(CHARACTER).run(MotorProgram([Gesture("meet", [target, target.mirrored()])]))
    right, left = motion.control_points("right_arm"), motion.control_points("left_arm")
    gap = np.linalg.norm(right - left, axis=1)
    assert gap.min() > 0.04  # never through each other (both wrists used to end on one point)
    assert right[-1, 0] > 0.0 > left[-1, 0]  # each hand on its own side
    hands = hands_gap(motion)
    assert hands.min() >= 0.0 and hands[-1] < 0.02  # never inside each other; touching at the end (palms 0-2 cm apart)
    marks = {m.chain: m.position for m in motion.targets}
    assert marks["right_arm"][0] - marks["left_arm"][0] >= HAND_SEPARATION - 1e-9  # moved apart, at least that much
    assert elbow_asymmetry(motion, motion.times[-1]) < 0.02
