import numpy as np
import pytest

from asmm import human_arm
from asmm.character.arm import arm_wrist_chain
from asmm.character.arm_controller import ArmController
from asmm.character.changes import changed_arm
from asmm.control import ASMM, LearningSettings, OnlineLearning, learn_asmm_map
from asmm.control.online import OnlineDirection
from asmm.errors import InvalidInputError


@pytest.fixture(scope="module")
def arm_map():
    arm = human_arm()
    return arm, learn_asmm_map(arm, LearningSettings(n_samples=1500), rng=0)


def _centre_out(arm, n, rng):
    q0 = np.radians([40.0, 10.0, 0.0, 80.0, 0.0, 0.0, 0.0]) + rng.uniform(-0.05, 0.05, size=(n, 7))
    angle = rng.integers(0, 8, n) * np.pi / 4
    return q0, arm.forward(q0) + 0.2 * np.stack([np.cos(angle), np.sin(angle), 0 * angle], axis=1)


def test_online_learning_stores_and_forgets(arm_map):
    arm, m = arm_map
    rotated = changed_arm(arm, "rotation")
    loop = ASMM(rotated, m, online=OnlineLearning(min_samples=100))
    q0, targets = _centre_out(rotated, 4, np.random.default_rng(0))
    before = loop.regressor.n_samples_fit_
    loop.reach_batch(targets, q0)
    stats = loop.direction_model.stats
    assert stats["observed"] > 50 and stats["stored"] > 0 and stats["forgotten"] > 0
    assert loop.regressor.n_samples_fit_ == before + stats["stored"] - stats["forgotten"]
    assert m.regressor().n_samples_fit_ == m.n_samples  # the map itself is not changed


def test_online_off_is_the_plain_loop(arm_map):
    arm, m = arm_map
    q0, targets = _centre_out(arm, 3, np.random.default_rng(1))
    plain = ASMM(arm, m).reach_batch(targets, q0)
    frozen_online = ASMM(arm, m, online=OnlineLearning(epsilon=10.0, contradiction=10.0))  # never stores or forgets
    again = frozen_online.reach_batch(targets, q0)
    np.testing.assert_array_equal(plain.steps, again.steps)
    np.testing.assert_array_equal(plain.q_final, again.q_final)


def test_online_settings_are_checked():
    with pytest.raises(InvalidInputError, match="novelty"):
        OnlineLearning(novelty="both")
    with pytest.raises(InvalidInputError, match="max_step"):
        OnlineLearning(min_step=0.5, max_step=0.1)
    with pytest.raises(InvalidInputError, match="forget"):
        OnlineLearning(forget=-1)


def test_online_needs_a_grnn(arm_map):
    arm, m = arm_map
    from sklearn.linear_model import LinearRegression

    lin = LinearRegression().fit(m.inputs, m.outputs)
    ASMM(arm, lin)  # any regressor drives the loop...
    with pytest.raises(InvalidInputError, match="GRNN"):
        OnlineDirection(arm, lin)  # ...but only a GRNN memory learns online


def test_arm_controller_learns_online_and_its_copy_does_not():
    arm = human_arm()
    wrist_map = learn_asmm_map(arm_wrist_chain(arm), LearningSettings(n_samples=800), rng=0)
    ctrl = ArmController(arm, wrist_map, palm_normal=[0, 1, 0], online=OnlineLearning(epsilon=0.0, min_samples=100))
    ctrl.set_position(ctrl.wrist_position() + [0.0, 0.15, 0.1])
    twin = ctrl.copy()
    n0 = ctrl.online_model.regressor.n_samples_fit_
    for _ in range(20):
        twin.step()
    assert ctrl.online_model.stats["observed"] == 0 and ctrl.online_model.regressor.n_samples_fit_ == n0
    for _ in range(20):
        ctrl.step()
    assert ctrl.online_model.stats["stored"] > 0
    with pytest.raises(InvalidInputError, match="wrist map"):
        ArmController(arm, None, palm_normal=[0, 1, 0], online=OnlineLearning())
