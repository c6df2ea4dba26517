import numpy as np
import pytest
from scipy.signal import find_peaks

from asmm import BlackBoxChain, InvalidInputError, human_arm
from asmm.control import GSMM, LoopParameters, gain
from asmm.experiments import draw_trials


def test_gsmm_reaches_easy_targets():
    arm = human_arm()
    rng = np.random.default_rng(0)
    q0 = arm.random_configurations(30, rng)
    # targets a little away from the start: no local minimum in between
    targets = arm.forward(np.clip(q0 + rng.normal(scale=0.3, size=q0.shape), arm.lower, arm.upper))
    result = GSMM(arm).reach_batch(targets, q0)
    assert result.reached.mean() >= 0.95
    assert np.all(result.residual[result.reached] < 0.05)


def test_reach_from_rest_has_a_bell_shaped_speed_profile():
    """One prominent peak (find_peaks, prominence 5 % of the maximum), starting and ending slow."""
    arm = human_arm()
    params = LoopParameters(tolerance=0.005, max_steps=800, stall_distance=1e-6)
    q_goal = np.radians([60, 20, 10, 70, 0, 10, 0])
    result = GSMM(arm, params).reach(arm.forward(q_goal), np.zeros(7))
    assert result.reached
    speed = np.linalg.norm(np.diff(arm.forward(result.q), axis=0), axis=1) / result.dt
    peaks, _ = find_peaks(np.r_[0.0, speed, 0.0], prominence=0.05 * speed.max())
    assert len(peaks) == 1
    assert speed[0] < 0.2 * speed.max() and speed[-1] < 0.2 * speed.max()


def test_joint_limits_are_respected():
    arm = human_arm()
    rng = np.random.default_rng(1)
    targets = rng.uniform(-1, 1, size=(20, 3)) + [0, 0, 1.2]  # some out of reach
    result = GSMM(arm, LoopParameters(max_steps=80)).reach_batch(targets, arm.random_configurations(20, rng), record=True)
    q = result.q[~np.isnan(result.q[..., 0])]
    assert np.all(q >= arm.lower - 1e-12) and np.all(q <= arm.upper + 1e-12)


def test_gain_is_sigmoid_in_distance_and_grows_with_the_go_signal():
    p = LoopParameters(max_speed=2.0, stiffness=10.0, onset=0.5)
    d = np.linspace(0, 1, 101)
    g = gain(d, 0.5, p)
    assert g[0] == 0 and np.all(np.diff(g) > 0) and g[-1] < 2.0
    assert gain(1e-4, 0.5, p) == pytest.approx(5.0 * 1e-4, rel=1e-6)  # slope go(t) near the target
    assert gain(0.3, 0.0, p) == 0.0  # a movement starts from rest
    assert np.all(np.diff(gain(0.3, np.linspace(0, 5, 50), p)) > 0)
    assert gain(100.0, 5.0, p) == pytest.approx(2.0)


def test_gsmm_on_a_black_box_takes_the_gradient_by_finite_differences():
    arm = human_arm()
    box = BlackBoxChain(arm.forward, arm.lower, arm.upper, name="boxed arm")
    analytic, numeric = GSMM(arm), GSMM(box)
    assert "analytic" in repr(analytic) and "finite-difference" in repr(numeric)
    targets, q0 = draw_trials(arm, 250, np.random.default_rng(0))
    a, n = analytic.reach_batch(targets, q0), numeric.reach_batch(targets, q0)
    assert a.direction == "analytic gradient" and n.direction == "finite-difference gradient"
    assert abs(a.reached.mean() - n.reached.mean()) <= 0.01  # the same success within one point
    assert n.reached.mean() > 0.8


class _PlanarArm:
    """A user's chain: a 3-link planar arm with its own forward map and a public Jacobian (no asmm base class)."""

    has_jacobian = True
    n_dof = 3
    lower = np.full(3, -2.5)
    upper = np.full(3, 2.5)
    lengths = np.array([0.5, 0.4, 0.3])

    def forward(self, q):
        c = np.cumsum(np.atleast_2d(q), axis=1)
        return np.stack([(self.lengths * np.cos(c)).sum(1), (self.lengths * np.sin(c)).sum(1), 0 * c[:, 0]], axis=1)

    def jacobian(self, q):
        c = np.cumsum(np.atleast_2d(q), axis=1)
        sx, cy = -self.lengths * np.sin(c), self.lengths * np.cos(c)
        # column j moves every link from j on
        jx = np.cumsum(sx[:, ::-1], axis=1)[:, ::-1]
        jy = np.cumsum(cy[:, ::-1], axis=1)[:, ::-1]
        return np.stack([jx, jy, np.zeros_like(jx)], axis=1)


def test_a_users_chain_with_a_public_jacobian_plugs_in():
    chain = _PlanarArm()
    loop = GSMM(chain, LoopParameters(tolerance=0.005))
    assert "analytic" in repr(loop)
    target = chain.forward(np.array([0.6, 0.8, -0.4]))[0]
    result = loop.reach(target, np.array([0.1, 0.1, 0.1]))
    assert result.reached and result.residual < 0.005


def test_a_users_jacobian_of_the_wrong_shape_is_refused():
    class Flat(_PlanarArm):
        def jacobian(self, q):
            return np.zeros((3, 3))  # not batched

    with pytest.raises(InvalidInputError, match=r"chain.jacobian must give shape \(n, 3, 3\)"):
        GSMM(Flat())


def test_bad_reach_input():
    loop = GSMM(human_arm())
    with pytest.raises(InvalidInputError, match=r"target must have shape \(3,\), got \(2,\)"):
        loop.reach([0.1, 0.2], np.zeros(7))
    with pytest.raises(InvalidInputError, match="finite"):
        loop.reach([np.inf, 0, 0], np.zeros(7))
    with pytest.raises(InvalidInputError, match="tolerance must be >= 0"):
        LoopParameters(tolerance=-0.1)


def test_motion_towards_a_near_limit_is_slowed_smoothly():
    from asmm.control.loop import limit_and_normalise

    lower, upper = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    direction = np.array([[1.0, 1.0], [1.0, 1.0], [-1.0, 1.0]])
    q = np.array([[0.0, 0.0], [0.95, 0.0], [0.95, 0.0]])  # row 1 is 0.05 rad from its upper limit
    out = limit_and_normalise(direction, q, lower, upper, margin=0.2)
    np.testing.assert_allclose(out[0], [2**-0.5, 2**-0.5])
    assert 0 < out[1, 0] < 0.25 * out[1, 1]  # heading into the near limit: slowed, not stopped
    np.testing.assert_allclose(out[2], [-(2**-0.5), 2**-0.5])  # heading away: untouched
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0)


def test_limit_avoidance_pushes_joints_off_their_stops():
    from asmm.control.loop import advance

    lower, upper = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    q = np.array([[0.999, 0.0], [0.999, 0.0]])  # joint 0 at its upper stop
    direction = np.array([[0.0, 1.0], [0.0, 0.0]])  # row 1: at rest
    zeros = np.zeros((2, 2))
    params = LoopParameters(limit_avoidance=0.5, tau=1e-3)
    q_new, _, v = advance(q, zeros, zeros, direction, np.ones(2), lower, upper, params)
    assert v[0, 0] < 0 and v[0, 1] > 0  # pushed back from the stop while heading where the task says
    np.testing.assert_array_equal(v[1], 0.0)  # a row at rest stays at rest
    q_off, _, v_off = advance(q, zeros, zeros, direction, np.ones(2), lower, upper, params.replace(limit_avoidance=0.0))
    assert v_off[0, 0] == 0.0
    with pytest.raises(InvalidInputError, match="limit_avoidance"):
        LoopParameters(limit_avoidance=-1.0)


def test_limit_avoidance_lifts_the_reaches_that_stall_at_the_stops():
    arm = human_arm()
    targets, q0 = draw_trials(arm, 150, np.random.default_rng(4))
    plain = GSMM(arm).reach_batch(targets, q0)
    avoiding = GSMM(arm, LoopParameters(limit_avoidance=0.5)).reach_batch(targets, q0)
    assert avoiding.reached.sum() >= plain.reached.sum() + 5


def test_one_start_is_shared_by_every_target():
    arm = human_arm()
    targets, q0 = draw_trials(arm, 4, np.random.default_rng(2))
    shared = GSMM(arm).reach_batch(targets, q0[0])
    each = GSMM(arm).reach_batch(targets, np.repeat(q0[:1], 4, axis=0))
    np.testing.assert_array_equal(shared.q_final, each.q_final)
    with pytest.raises(InvalidInputError, match=r"q0 must have shape \(7,\) or \(4, 7\), got \(2, 7\)"):
        GSMM(arm).reach_batch(targets, q0[:2])


def test_speed_in_the_sensory_space_makes_the_approach_more_alike_across_postures():
    """With ``sensitivity`` the gain follows the observed closing rate: the time from 8 cm to 1 cm varies less."""
    from asmm.character.arm import arm_wrist_chain

    wrist = arm_wrist_chain(human_arm())
    rng = np.random.default_rng(3)
    q0 = rng.uniform(wrist.lower, wrist.upper, size=(40, 4)) * 0.6
    way = rng.normal(size=(40, 3))
    targets = wrist.forward(q0) + 0.2 * way / np.linalg.norm(way, axis=1, keepdims=True)
    spread = {}
    for sensitivity in (0.0, 0.3):
        params = LoopParameters(sensitivity=sensitivity, tolerance=0.005, max_steps=600, stall_distance=1e-6)
        result = GSMM(wrist, params).reach_batch(targets, q0)
        tail = [np.argmax(d < 0.01) - np.argmax(d < 0.08) for d in result.distance[result.reached]]
        assert len(tail) >= 15
        spread[sensitivity] = np.quantile(tail, 0.9) / np.quantile(tail, 0.1)
    assert spread[0.3] < 0.75 * spread[0.0]


def test_go_exponent_shapes_the_go_signal():
    from asmm.control.loop import go_signal

    p = LoopParameters(stiffness=10.0, onset=1.0, go_exponent=4.0)
    assert float(go_signal(1.0, p)) == pytest.approx(5.0)  # half way at the onset, whatever the exponent
    assert float(go_signal(0.5, p)) == pytest.approx(10.0 / 17.0)  # 0.5^4 / (0.5^4 + 1)
    assert float(go_signal(0.5, p)) < float(go_signal(0.5, LoopParameters(stiffness=10.0, onset=1.0)))
    for bad in (0.5, float("nan"), "4"):
        with pytest.raises(InvalidInputError, match="go_exponent"):
            LoopParameters(go_exponent=bad)
    with pytest.raises(InvalidInputError, match="sensitivity"):
        LoopParameters(sensitivity=-0.1)


def test_a_tolerance_relative_to_the_reach():
    arm = human_arm()
    params = LoopParameters(tolerance="5%")
    assert params.relative_tolerance == pytest.approx(0.05)
    loop = GSMM(arm, params)
    assert loop.params.tolerance == pytest.approx(0.05 * arm.workspace_radius())  # resolved for this chain, in metres
    assert 0.6 < arm.workspace_radius() < 1.2
    result = loop.reach(arm.forward(np.radians([40, 20, 0, 60, 0, 0, 0])), np.zeros(7))
    assert result.reached and result.residual < loop.params.tolerance
    for bad in ("5", "0%", "150%", "five%"):
        with pytest.raises(InvalidInputError, match="tolerance"):
            LoopParameters(tolerance=bad)
