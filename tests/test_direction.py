import numpy as np
import pytest

from asmm import BlackBoxChain, InvalidInputError, human_arm
from asmm.character.arm import DISTAL_JOINTS, POSITION_JOINTS, arm_wrist_chain, swivel_shoulder
from asmm.character.hand import PALM_NORMALS
from asmm.character.palm import PalmNormalGradient
from asmm.control import (
    GSMM,
    AngleGradient,
    DirectionModel,
    FiniteDifferenceGradient,
    JacobianGradient,
    LearnedDirection,
    LearningSettings,
    LoopParameters,
    LoopState,
    SensoryMotorLoop,
    learn_asmm_map,
)

ARM = human_arm()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_finite_differences_match_the_analytic_jacobian(seed):
    rng = np.random.default_rng(seed)
    q = ARM.random_configurations(20, rng)
    q[:5] = ARM.upper - 1e-8  # at the limits the difference is one-sided
    end, jac = FiniteDifferenceGradient(ARM).forward_and_jacobian(q)
    np.testing.assert_allclose(end, ARM.forward(q), atol=1e-12)
    np.testing.assert_allclose(jac, ARM.jacobian(q), atol=1e-6)


def test_directions_are_unit_rows_down_the_gradient_and_zero_at_the_target():
    rng = np.random.default_rng(3)
    q = ARM.random_configurations(10, rng)
    target = ARM.forward(ARM.random_configurations(1, rng))[0]  # one target shared by every row
    for model in (JacobianGradient(ARM), FiniteDifferenceGradient(ARM)):
        direction, distance = model.direction(q, target)
        np.testing.assert_allclose(np.linalg.norm(direction, axis=1), 1.0)
        np.testing.assert_allclose(distance, np.linalg.norm(ARM.forward(q) - target, axis=1))
        # a small step along the direction brings E down at first order: E decreases
        before = np.sum((ARM.forward(q) - target) ** 2, axis=1)
        after = np.sum((ARM.forward(q + 1e-4 * direction) - target) ** 2, axis=1)
        assert np.all(after < before)
        at_target, zero = model.direction(q[0], ARM.forward(q[0]))
        np.testing.assert_array_equal(at_target, 0.0)
        assert zero == 0.0


def test_the_palm_normal_derivatives_match_finite_differences():
    """dn/d[swivel, q5, q6, q7]: the distal joints by perturbing q, the swivel by turning the shoulder."""
    rng = np.random.default_rng(4)
    for side in ("right", "left"):
        arm = human_arm(side=side)
        model = PalmNormalGradient(arm, PALM_NORMALS[side])
        for _ in range(5):
            q = np.clip(arm.random_configurations(1, rng)[0], arm.lower + 0.05, arm.upper - 0.05)
            q[2] = 0.0  # keep the shoulder rotation mid-range so that small swivels stay legal
            _, jac = model.normal_and_jacobian(arm.frames(q)[None])
            h = 1e-6

            def normal(angles):
                return arm.frames(angles)[-1, :3, :3] @ model.palm_local

            numeric = np.empty((3, 4))
            plus, minus = q.copy(), q.copy()
            plus[:3] = swivel_shoulder(arm, q[POSITION_JOINTS], h)
            minus[:3] = swivel_shoulder(arm, q[POSITION_JOINTS], -h)
            numeric[:, 0] = (normal(plus) - normal(minus)) / (2 * h)
            for j, joint in enumerate(range(DISTAL_JOINTS.start, DISTAL_JOINTS.stop), start=1):
                e = np.zeros(7)
                e[joint] = h
                numeric[:, j] = (normal(q + e) - normal(q - e)) / (2 * h)
            np.testing.assert_allclose(jac[0], numeric, atol=1e-6)


def test_the_angle_gradient_points_at_the_target_angles():
    finger = np.array([[0.0, 0.0], [1.0, 1.0]])
    model = AngleGradient(type("Chain", (), {"n_dof": 2, "lower": np.array([-2.0, -2.0]), "upper": np.array([2.0, 2.0])}))
    direction, distance = model.direction(finger, [1.0, 0.0])
    np.testing.assert_allclose(direction, [[1.0, 0.0], [0.0, -1.0]])
    np.testing.assert_allclose(distance, [1.0, 1.0])


def test_the_learned_direction_agrees_with_the_gradient_mostly():
    wrist = arm_wrist_chain(ARM)
    learned = learn_asmm_map(wrist, LearningSettings(n_samples=5000), rng=0)
    model = LearnedDirection(wrist, learned)
    assert model.name == "learned map (N=5000)"
    rng = np.random.default_rng(5)
    q = wrist.random_configurations(200, rng)
    targets = wrist.forward(wrist.random_configurations(200, rng))
    cosine = np.einsum("ni,ni->n", model.direction(q, targets)[0], JacobianGradient(wrist).direction(q, targets)[0])
    assert np.median(cosine) > 0.5  # a coarse map, but mostly downhill
    at_target, _ = model.direction(q[0], wrist.forward(q[0]))
    np.testing.assert_array_equal(at_target, 0.0)


def test_bad_shapes_are_refused_with_the_shape_expected():
    model = JacobianGradient(ARM)
    with pytest.raises(InvalidInputError, match=r"q must have shape \(7,\) or \(n, 7\), got \(4,\)"):
        model.direction(np.zeros(4), np.zeros(3))
    with pytest.raises(InvalidInputError, match=r"target must have shape \(3,\) or \(2, 3\), got \(3, 3\)"):
        model.direction(np.zeros((2, 7)), np.zeros((3, 3)))
    with pytest.raises(InvalidInputError, match="finite"):
        model.direction(np.zeros(7), [np.nan, 0, 0])
    with pytest.raises(InvalidInputError, match="chain must have a jacobian"):
        JacobianGradient(BlackBoxChain(ARM.forward, ARM.lower, ARM.upper))
    with pytest.raises(InvalidInputError, match="chain must have n_dof, lower, upper and forward"):
        JacobianGradient(object())
    with pytest.raises(InvalidInputError, match="direction_model must be a DirectionModel"):
        SensoryMotorLoop(ARM)
    with pytest.raises(InvalidInputError, match="palm_normal must be a non-zero vector"):
        PalmNormalGradient(ARM, [0, 0, 0])
    with pytest.raises(InvalidInputError, match="moves the joints it reads"):
        SensoryMotorLoop(PalmNormalGradient(ARM, PALM_NORMALS["right"])).reach_batch(np.zeros((1, 3)), np.zeros(4))


def test_one_step_at_a_time_is_the_batched_reach():
    """The controllers' way (step) and the experiments' way (reach_batch) are one engine."""
    params = LoopParameters(max_steps=60, stall_steps=1000)
    loop = GSMM(ARM, params)
    rng = np.random.default_rng(6)
    q0 = ARM.random_configurations(3, rng)
    targets = ARM.forward(ARM.random_configurations(3, rng))
    batch = loop.reach_batch(targets, q0, record=True)
    state = LoopState.at_rest(q0)
    for t in range(params.max_steps):
        active = t < batch.steps
        np.testing.assert_allclose(state.q[active], batch.q[active, t], atol=1e-12)
        loop.step(state, targets)


def test_the_loop_state_keeps_the_closing_rate_of_each_row():
    """The distance's decrease per radian, observed when ``sensitivity > 0``."""
    loop = GSMM(ARM, LoopParameters(sensitivity=0.3))
    rng = np.random.default_rng(7)
    state = LoopState.at_rest(ARM.random_configurations(2, rng))
    assert np.isnan(state.closing_rate).all()
    targets = ARM.forward(ARM.random_configurations(2, rng))
    for _ in range(5):
        loop.step(state, targets)
    assert np.isfinite(state.closing_rate).all()
    assert state.rows([1]).closing_rate[0] == state.closing_rate[1]
    state.new_target()
    assert np.isnan(state.closing_rate).all()


def test_a_users_direction_model_drives_the_loop():
    class Straight(DirectionModel):
        """Move the two coordinates straight at the target point (q is the position itself)."""

        name = "straight line"
        n_inputs = n_dof = target_dim = 2
        lower, upper = np.full(2, -5.0), np.full(2, 5.0)

        def evaluate(self, q, target):
            return target - q, np.linalg.norm(target - q, axis=1)

    result = SensoryMotorLoop(Straight(), LoopParameters(tolerance=1e-3)).reach([1.0, 2.0], [0.0, 0.0])
    assert result.reached and result.direction == "straight line"
    np.testing.assert_allclose(result.q[-1], [1.0, 2.0], atol=1e-3)
    path = result.q / np.linalg.norm(result.q[-1])
    assert np.max(np.abs(2.0 * path[:, 0] - path[:, 1])) < 1e-9  # a straight path along (1, 2)


def _palm_up_after_palm_down(character, place):
    """An arm (GSMM wrist, body volumes, natural posture) brought to ``place`` palm down, then asked for palm up."""
    from asmm.character.arm_controller import ArmController
    from asmm.gestures.targets import palm_direction, place_position
    from asmm.character.volumes import OBSTACLE_PARTS, body_ellipsoids

    arm = character.arm("right")
    body = body_ellipsoids(character.height, OBSTACLE_PARTS)
    ctrl = ArmController(arm, None, PALM_NORMALS["right"], body=body, height=character.height)
    wrist = place_position(character, place)
    ctrl.set_position(wrist)
    ctrl.set_palm(palm_direction("down"))
    for _ in range(200):
        ctrl.step()
    assert ctrl.position_distance() < 0.02 and np.degrees(ctrl.palm_angle()) < 5.0
    ctrl.set_palm(palm_direction("up"))
    for _ in range(150):
        ctrl.step()
    return ctrl, wrist


@pytest.mark.parametrize("place", ["shoulder right near", "chest right far", "chest centre far"])
def test_palm_up_from_palm_down_is_reached_as_near_as_the_oracle(place):
    # from palm down the gradient of |n - n_c|^2 nearly vanishes (at chest right far the forearm used to turn
    # into its stop, 90 deg off): the look-ahead picks the turn with room
    from asmm.experiments.palm_oracle import palm_oracle
    from asmm.gestures.targets import palm_direction
    from asmm.character.body import Character

    character = Character()
    ctrl, wrist = _palm_up_after_palm_down(character, place)
    best = palm_oracle(character, "right", wrist, palm_direction("up"), starts=8)
    assert np.linalg.norm(ctrl.wrist_position() - wrist) < 0.02  # the palm did not move the wrist away
    assert np.degrees(ctrl.palm_angle()) < best.palm_error + 5.0


def test_the_look_ahead_keeps_the_wrist_and_beats_the_current_posture():
    model = PalmNormalGradient(ARM, PALM_NORMALS["right"])
    rng = np.random.default_rng(5)
    for q in rng.uniform(ARM.lower, ARM.upper, size=(5, 7)):
        frames = ARM.frames(q)
        target = -(frames[-1, :3, :3] @ model.palm_local)  # the opposite normal: no gradient at all
        goal, chord = model.look_ahead(q, frames, target)
        assert goal.shape == (4,) and chord < 2.0
        assert np.all(goal[1:] >= ARM.lower[DISTAL_JOINTS]) and np.all(goal[1:] <= ARM.upper[DISTAL_JOINTS])
        shoulder = swivel_shoulder(ARM, q[POSITION_JOINTS], goal[0])
        assert shoulder is not None  # a swivel the shoulder can take
        moved = np.r_[shoulder, q[3], goal[1:]]
        after = ARM.frames(moved)
        assert np.allclose(after[5, :3, 3], frames[5, :3, 3], atol=1e-9)  # the wrist stays
        assert np.linalg.norm(after[-1, :3, :3] @ model.palm_local - target) == pytest.approx(chord, abs=1e-9)
        direction, distance = model.direction(q, target)
        assert distance == pytest.approx(2.0) and np.linalg.norm(direction) == pytest.approx(1.0)


def test_the_look_ahead_picks_the_same_posture_whatever_the_swivel_it_starts_from():
    """Mirrored or not, the palm's goal for a wrist and a palm target does not depend on the path: two postures of
    one wrist that differ by a swivel turn (a multiple of the look-ahead's step) lead to the same goal posture."""
    from asmm.character.swivel import SwivelPosture

    model = PalmNormalGradient(ARM, PALM_NORMALS["right"], posture=SwivelPosture(ARM))
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(40):
        q = np.radians([50.0, 10.0, 20.0, 80.0, 0.0, 0.0, 0.0]) + rng.normal(scale=0.15, size=7)
        shoulder = swivel_shoulder(ARM, q[POSITION_JOINTS], np.radians(40.0))
        if shoulder is None:
            continue
        other = np.r_[shoulder, q[3:]]
        target = rng.normal(size=3)
        target /= np.linalg.norm(target)
        goals = []
        for start in (q, other):
            goal, _ = model.look_ahead(start, ARM.frames(start), target)
            turned = swivel_shoulder(ARM, start[POSITION_JOINTS], goal[0])
            goals.append(np.r_[turned, start[3], goal[1:]])
        checked += 1
        assert np.allclose(goals[0], goals[1], atol=1e-6)
    assert checked >= 10


def test_without_the_swivel_the_palm_turns_the_distal_joints_only():
    from asmm.character.swivel import SwivelPosture

    q = np.radians([[50.0, 10.0, 20.0, 80.0, 10.0, 0.0, 0.0]])
    target = np.array([[0.0, 0.0, 1.0]])
    free = PalmNormalGradient(ARM, PALM_NORMALS["right"]).direction(q, target)[0]
    alone = PalmNormalGradient(ARM, PALM_NORMALS["right"], swivel=False).direction(q, target)[0]
    assert abs(free[0, 0]) > 1e-3 and alone[0, 0] == 0.0 and np.linalg.norm(alone[0, 1:]) > 0.5
    posture = SwivelPosture(ARM)
    carried = PalmNormalGradient(ARM, PALM_NORMALS["right"], posture=posture, swivel=False).direction(q, target)[0]
    assert np.sign(carried[0, 0]) == np.sign(posture.swivel_error(q[0], posture.goal))  # the posture's turn
    with pytest.raises(InvalidInputError, match="swivel"):
        PalmNormalGradient(ARM, PALM_NORMALS["right"], swivel="no")
