import numpy as np
import pytest

from asmm.character.arm_controller import ArmController
from asmm.character.body import Character
from asmm.character.fingers import AngleController
from asmm.character.hand import PALM_NORMALS
from asmm.errors import InvalidInputError
from asmm.gestures.targets import palm_direction, place_position

CHARACTER = Character()


@pytest.mark.parametrize("palm", ["up", "down", "inward", "forward"])
def test_position_and_palm_are_reached_together(palm):
    arm = CHARACTER.arm("right")
    ctrl = ArmController(arm, None, PALM_NORMALS["right"])
    goal = place_position(CHARACTER, "chest right near")
    ctrl.set_position(goal)
    ctrl.set_palm(palm_direction(palm))
    for _ in range(300):
        ctrl.step()
    assert ctrl.position_distance() < 0.005
    assert np.degrees(ctrl.palm_angle()) < 5.0
    assert np.all(ctrl.q >= arm.lower - 1e-12) and np.all(ctrl.q <= arm.upper + 1e-12)


def test_an_angle_controller_reaches_its_target_and_copies_are_independent():
    finger = CHARACTER.chains["right_index"]
    ctrl = AngleController(finger)
    goal = np.radians([0.0, 80.0, 90.0, 50.0])
    ctrl.set_target(goal)
    twin = ctrl.copy()
    for _ in range(150):
        ctrl.step()
    assert ctrl.reached() and np.linalg.norm(ctrl.q - goal) < np.radians(5)
    np.testing.assert_array_equal(twin.q, np.zeros(4))


def test_bad_input():
    arm = CHARACTER.arm("right")
    with pytest.raises(InvalidInputError, match="arm must be a 7-joint"):
        ArmController(CHARACTER.chains["right_index"], None, PALM_NORMALS["right"])
    ctrl = ArmController(arm, None, PALM_NORMALS["right"])
    with pytest.raises(InvalidInputError, match="normal must be a non-zero vector"):
        ctrl.set_palm([0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"target must have shape \(3,\)"):
        ctrl.set_position([0.1, 0.2])


def test_a_blocked_reach_settles_by_the_stall_rule():
    """A wrist target out of reach: the loop stops coming nearer and counts as settled, trembling or not."""
    arm = CHARACTER.arm("right")
    controller = ArmController(arm, None, PALM_NORMALS["right"])
    controller.set_position(arm.base[:3, 3] + [0.0, 2.0, 0.0])  # two metres in front of the shoulder
    steps = 0
    while not controller.position_settled() and steps < 500:
        controller.step()
        steps += 1
    assert controller.position_settled() and not controller.position_reached()
    assert steps < 300


def test_fingers_stepped_together_move_as_stepped_one_by_one():
    from asmm.character.parameters import FINGER_PARAMETERS
    from asmm.character.stepping import step_controllers

    fingers = Character().fingers("right")
    rng = np.random.default_rng(0)
    apart = [AngleController(f, q0=rng.uniform(f.lower, f.upper)) for f in fingers]
    for i, (c, f) in enumerate(zip(apart, fingers)):
        if i != 2:  # one finger has no target: it comes to rest
            c.set_target(rng.uniform(f.lower, f.upper), FINGER_PARAMETERS.time_scaled(0.5 + 0.3 * i))
    together = [c.copy() for c in apart]
    for k in range(60):
        if k == 30:  # new targets and time scales midway: the rows' parameters change
            for i, (a, b) in enumerate(zip(apart, together)):
                angles = rng.uniform(fingers[i].lower, fingers[i].upper)
                a.set_target(angles, FINGER_PARAMETERS.time_scaled(1.7 - 0.2 * i))
                b.set_target(angles, FINGER_PARAMETERS.time_scaled(1.7 - 0.2 * i))
        for c in apart:
            c.step()
        step_controllers(together)
    for a, b in zip(apart, together):
        assert np.array_equal(a.q, b.q)
        assert a.settled() == b.settled() and a._loop.best == b._loop.best
    assert len({tuple(np.round(c.q, 6)) for c in apart}) == len(apart)  # each finger went its own way


def test_rows_stepped_together_must_share_all_but_their_time_scale():
    from asmm.character.parameters import FINGER_PARAMETERS
    from asmm.control.loop_state import RowParameters

    rows = RowParameters.stack([FINGER_PARAMETERS, FINGER_PARAMETERS.time_scaled(2.0)])
    assert rows.max_speed.tolist() == [FINGER_PARAMETERS.max_speed, 2 * FINGER_PARAMETERS.max_speed]
    assert rows.alpha.shape == (2, 1)
    with pytest.raises(InvalidInputError, match="limit_margin"):
        RowParameters.stack([FINGER_PARAMETERS, FINGER_PARAMETERS.replace(limit_margin=0.1)])


# ---------------------------------------------------------------- planned reaches (docs/motion.md)
def _run(ctrl, steps):
    wrists = [ctrl.wrist_position().copy()]
    for _ in range(steps):
        ctrl.step()
        wrists.append(ctrl.wrist_position().copy())
    return np.array(wrists)


def _between(a, b, palm=None):
    """A GSMM arm with the body, at rest at ``a``, then sent to ``b``: the wrist positions of the second reach."""
    from asmm.character.volumes import OBSTACLE_PARTS, body_ellipsoids

    arm = CHARACTER.arm("right")
    ctrl = ArmController(arm, None, PALM_NORMALS["right"], body=body_ellipsoids(CHARACTER.height, OBSTACLE_PARTS))
    ctrl.set_position(place_position(CHARACTER, a))
    _run(ctrl, 90)
    ctrl.set_position(place_position(CHARACTER, b))
    return ctrl, _run(ctrl, 90)


@pytest.mark.parametrize("a, b", [("chest right far", "shoulder centre far"), ("waist right near", "head right far")])
def test_a_reach_follows_a_straight_minimum_jerk_path(a, b):
    from asmm.control.trajectory import reach_duration
    from asmm.motion.quality import measure_movement

    ctrl, wrists = _between(a, b)
    m = measure_movement(wrists, 0.02)
    assert m.path_ratio < 1.05 and m.largest_deviation < 0.06  # the loop with the true gradient used to bow out
    assert 0.4 <= m.peak_time <= 0.6
    planned = reach_duration(np.linalg.norm(place_position(CHARACTER, b) - place_position(CHARACTER, a)))
    assert m.duration == pytest.approx(0.88 * planned, abs=0.12)  # minimum jerk's speed is above 5 % for 88 % of it
    assert ctrl.position_reached() and ctrl.position_distance() < 0.005


def test_durations_grow_with_the_distance():
    from asmm.motion.quality import measure_movement

    arm = CHARACTER.arm("right")
    durations = []
    for d in (0.04, 0.32):
        ctrl = ArmController(arm, None, PALM_NORMALS["right"])
        start = place_position(CHARACTER, "chest right far")
        ctrl.set_position(start)
        _run(ctrl, 80)
        ctrl.set_position(start + [0.0, 0.0, d])
        durations.append(measure_movement(_run(ctrl, 80), 0.02).duration)
    assert durations[1] - durations[0] == pytest.approx(0.88 * 0.12 * np.log2(0.32 / 0.04), abs=0.12)  # 3 bits more


def test_a_target_taken_up_on_the_way_bends_the_path_without_a_corner():
    arm = CHARACTER.arm("right")
    ctrl = ArmController(arm, None, PALM_NORMALS["right"])
    ctrl.set_position(place_position(CHARACTER, "shoulder right far"))
    first = _run(ctrl, 25)  # half-way
    ctrl.set_position(place_position(CHARACTER, "chest centre far"))
    wrists = np.concatenate([first, _run(ctrl, 80)[1:]])
    v = np.diff(wrists, axis=0) / 0.02
    turn = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", v[24:30], v[25:31])
                                        / np.maximum(np.linalg.norm(v[24:30], axis=1) * np.linalg.norm(v[25:31], axis=1), 1e-12), -1, 1)))
    assert turn.max() < 20.0  # the velocity turns over several steps (it used to turn 90 deg within 40 ms)
    assert np.linalg.norm(v[25:35], axis=1).min() > 0.2  # and the hand does not stop at the corner
    assert ctrl.position_distance() < 0.01


def test_at_a_target_out_of_reach_the_hand_comes_to_rest():
    from scipy.signal import butter, sosfiltfilt

    arm = CHARACTER.arm("right")
    ctrl = ArmController(arm, None, PALM_NORMALS["right"])
    far = arm.base[:3, 3] + [0.9, 0.4, 0.0]  # beyond the arm's length
    ctrl.set_position(far)
    wrists = _run(ctrl, 250)
    assert ctrl.position_settled() and ctrl.position_distance() > 0.1
    tail = wrists[-100:]
    high = sosfiltfilt(butter(2, 5.0 / 25.0, btype="high", output="sos"), tail, axis=0)
    assert np.sqrt(np.mean(np.sum(high**2, axis=1))) < 0.001  # no tremor above 5 Hz
    assert np.linalg.norm(tail[-1] - tail[0]) < 0.005  # no glide


def test_a_rest_goes_back_to_the_rest_posture_with_one_speed_peak():
    from scipy.signal import find_peaks

    from asmm.character.arm import ARM_REST

    arm = CHARACTER.arm("right")
    ctrl = ArmController(arm, None, PALM_NORMALS["right"])
    np.testing.assert_allclose(ctrl.q, ARM_REST)  # it starts there
    ctrl.set_position(place_position(CHARACTER, "head right far"))
    _run(ctrl, 100)
    ctrl.set_rest()
    wrists = _run(ctrl, 100)
    assert ctrl.rest_reached() and ctrl.rest_error() < np.radians(2.0)
    speed = np.linalg.norm(np.diff(wrists, axis=0), axis=1) / 0.02
    peaks, _ = find_peaks(np.r_[0.0, speed, 0.0], prominence=0.05 * speed.max())
    assert len(peaks) == 1


@pytest.mark.parametrize("place", ["chest right near", "chin right far", "head right near"])
def test_a_reach_from_rest_leaves_it_smoothly(place):
    # from the hanging arm a straight line cannot be followed (the first steps went sideways, then back: jerk
    # gap about -2.2 below minimum jerk, path ratio 1.3 with the true gradient); the arm now follows a smooth
    # joint-space way to the posture its own loop finds on a copy
    from asmm.character.volumes import OBSTACLE_PARTS, body_ellipsoids
    from asmm.motion.quality import measure_movement

    arm = CHARACTER.arm("right")
    ctrl = ArmController(arm, None, PALM_NORMALS["right"], body=body_ellipsoids(CHARACTER.height, OBSTACLE_PARTS))
    ctrl.set_position(place_position(CHARACTER, place))
    assert ctrl._leave is not None
    m = measure_movement(np.concatenate([np.repeat(ctrl.wrist_position()[None], 5, axis=0), _run(ctrl, 90)]), 0.02)
    assert m.jerk_gap > -1.5 and m.path_ratio < 1.2 and m.peak_acceleration < 7.0
    assert 0.4 <= m.peak_time <= 0.6 and ctrl.position_distance() < 0.005


def _hands_to_one_point(together: bool):
    """Both GSMM arms sent to one point in front of the chest; the smallest gap between their capsules [m]."""
    from asmm.character.stepping import step_controllers
    from asmm.character.volumes import capsule_contact

    arms = {side: ArmController(CHARACTER.arm(side), None, PALM_NORMALS[side]) for side in ("right", "left")}
    for arm in arms.values():
        arm.set_position(place_position(CHARACTER, "chest centre far"))
    smallest = np.inf
    for _ in range(120):
        if together:
            step_controllers(arms.values())
        else:
            for arm in arms.values():
                arm.step()
        for own in arms["right"].capsules():
            for other in arms["left"].capsules():
                smallest = min(smallest, capsule_contact(own, other)[0])
    return smallest, arms


def test_each_arm_keeps_out_of_the_other():
    alone, _ = _hands_to_one_point(together=False)
    assert alone < -0.03  # each arm blind to the other: the hands go through each other
    together, arms = _hands_to_one_point(together=True)
    assert together > -0.002  # stepped together, each keeps out of the other's forearm and hand
    assert all(arm.position_settled() for arm in arms.values())  # and they rest against each other
    assert all(len(arm.others) == 2 for arm in arms.values())
