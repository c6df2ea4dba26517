import numpy as np
import pytest

from asmm.control.controllers import AngleController, ArmController
from asmm.errors import InvalidInputError
from asmm.gestures.targets import palm_direction, place_position
from asmm.kinematics.body import Character
from asmm.kinematics.hand import PALM_NORMALS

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
    from asmm.control.controllers import FINGER_PARAMETERS, step_controllers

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
    from asmm.control.controllers import FINGER_PARAMETERS
    from asmm.control.loop import RowParameters

    rows = RowParameters.stack([FINGER_PARAMETERS, FINGER_PARAMETERS.time_scaled(2.0)])
    assert rows.max_speed.tolist() == [FINGER_PARAMETERS.max_speed, 2 * FINGER_PARAMETERS.max_speed]
    assert rows.alpha.shape == (2, 1)
    with pytest.raises(InvalidInputError, match="limit_margin"):
        RowParameters.stack([FINGER_PARAMETERS, FINGER_PARAMETERS.replace(limit_margin=0.1)])
