import numpy as np
import pytest
from scipy.signal import find_peaks

from asmm import BlackBoxChain, InvalidInputError, human_arm
from asmm.control import GSMM, LoopParameters, gain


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


def test_gsmm_needs_a_jacobian():
    chain = BlackBoxChain(lambda q: np.c_[q, np.zeros(len(q))], lower=[-1, -1], upper=[1, 1])
    with pytest.raises(InvalidInputError, match="Jacobian"):
        GSMM(chain)


def test_bad_reach_input():
    loop = GSMM(human_arm())
    with pytest.raises(InvalidInputError, match=r"target must have shape \(3,\), got \(2,\)"):
        loop.reach([0.1, 0.2], np.zeros(7))
    with pytest.raises(InvalidInputError, match="finite"):
        loop.reach([np.inf, 0, 0], np.zeros(7))
    with pytest.raises(InvalidInputError, match="tolerance must be >= 0"):
        LoopParameters(tolerance=-0.1)


def test_motion_towards_a_near_limit_is_slowed_smoothly():
    from asmm.control.loop import _limit_and_normalise

    lower, upper = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    direction = np.array([[1.0, 1.0], [1.0, 1.0], [-1.0, 1.0]])
    q = np.array([[0.0, 0.0], [0.95, 0.0], [0.95, 0.0]])  # row 1 is 0.05 rad from its upper limit
    out = _limit_and_normalise(direction, q, lower, upper, margin=0.2)
    np.testing.assert_allclose(out[0], [2**-0.5, 2**-0.5])
    assert 0 < out[1, 0] < 0.25 * out[1, 1]  # heading into the near limit: slowed, not stopped
    np.testing.assert_allclose(out[2], [-(2**-0.5), 2**-0.5])  # heading away: untouched
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0)
