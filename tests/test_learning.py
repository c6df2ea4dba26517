import numpy as np
import pytest

from asmm import BlackBoxChain, InvalidInputError, human_arm
from asmm.control import ASMM, GSMM, LearningSettings, learn_asmm_map
from asmm.experiments import draw_trials


@pytest.mark.parametrize("novelty, epsilon", [("joint", 1.1), ("joint", 0.8), ("sensory", 0.3)])  # 0.8: nearly all stored, decided at once, one decision then in order
def test_batching_does_not_change_what_is_learned(novelty, epsilon):
    """Batches are resolved as if candidates came one at a time."""
    from asmm.control.learning import _sensory_miss

    arm = human_arm()
    # a large epsilon so that acceptance depends on the estimates
    common = dict(n_samples=300, n_neighbors=10, epsilon=epsilon, novelty=novelty)
    many = learn_asmm_map(arm, LearningSettings(batch_size=4000, **common), rng=3)
    # replay the same candidate stream one candidate at a time
    from asmm.control.learning import draw_candidates
    from asmm.memory import GRNNRegressor

    rng = np.random.default_rng(3)
    x, d = draw_candidates(arm, 4000, 0.01, rng)
    w = LearningSettings(**common).feature_weights(7)
    stored_x, stored_d = list(x[:10]), list(d[:10])
    for xi, di in zip(x[10:], d[10:]):
        if len(stored_x) == 300:
            break
        est = GRNNRegressor(n_neighbors=10, feature_weights=w, bandwidth=1.0).fit(np.array(stored_x), np.array(stored_d)).predict(xi[None])[0]
        miss = np.linalg.norm(est - di) if novelty == "joint" else _sensory_miss(arm, xi[None], est[None], 0.01)[0]
        if miss > epsilon:
            stored_x.append(xi)
            stored_d.append(di)
    np.testing.assert_allclose(many.inputs, np.array(stored_x), rtol=0, atol=0)
    assert many.n_candidates > 300  # some candidates were rejected


def test_asmm_learned_on_a_small_map_reaches_most_targets():
    arm = human_arm()
    learned = learn_asmm_map(arm, LearningSettings(n_samples=6000), rng=0)
    targets, q0 = draw_trials(arm, 60, np.random.default_rng(1))
    result = ASMM(arm, learned).reach_batch(targets, q0)
    assert result.reached.mean() >= 0.75


def test_asmm_drives_a_black_box_chain():
    """A 3-joint planar arm known only through its forward callable."""

    def forward(q):
        c = np.cumsum(q, axis=1)
        return np.stack([np.cos(c).sum(1), np.sin(c).sum(1), np.zeros(len(q))], axis=1)

    chain = BlackBoxChain(forward, lower=[-2.5] * 3, upper=[2.5] * 3)
    learned = learn_asmm_map(chain, LearningSettings(n_samples=4000, direction_weight=1.0), rng=0)
    rng = np.random.default_rng(2)
    targets, q0 = draw_trials(chain, 40, rng)
    result = ASMM(chain, learned).reach_batch(targets, q0)
    # the same arm with its equations known, driven by the true gradient, as a yardstick
    from asmm import KinematicChain

    known = KinematicChain(axes=[[0, 0, 1]] * 3, offsets=[[0, 0, 0], [1, 0, 0], [1, 0, 0]], lower=[-2.5] * 3, upper=[2.5] * 3, tool_offset=[1, 0, 0])
    np.testing.assert_allclose(known.forward(q0), forward(q0), atol=1e-12)
    reference = GSMM(known).reach_batch(targets, q0)
    assert result.reached.mean() >= 0.6
    assert result.reached.mean() >= reference.reached.mean() - 0.15


def test_the_sensory_novelty_test_selects():
    """The paper's test stores every candidate of a redundant arm; the sensory one rejects most once the map knows."""
    arm = human_arm()
    paper = learn_asmm_map(arm, LearningSettings(n_samples=3000), rng=0)
    sensory = learn_asmm_map(arm, LearningSettings(n_samples=3000, novelty="sensory", epsilon=0.3), rng=0)
    assert paper.n_candidates == 3000
    assert sensory.n_candidates > 1.5 * 3000  # about half the candidates rejected
    with pytest.raises(InvalidInputError, match="novelty must be one of"):
        LearningSettings(novelty="paper")


def test_a_bare_forward_function_is_pointed_to_black_box_chain():
    with pytest.raises(InvalidInputError, match=r"chain must have n_dof.*wrap a forward function in BlackBoxChain"):
        learn_asmm_map(human_arm().forward, LearningSettings(n_samples=100))


def test_settings_are_checked():
    with pytest.raises(InvalidInputError, match="n_samples must be >= n_neighbors=40, got 10"):
        LearningSettings(n_samples=10)
    with pytest.raises(InvalidInputError, match="epsilon must be >= 0"):
        LearningSettings(epsilon=-1.0)


def test_asmm_refuses_a_map_learned_within_other_limits():
    learned = learn_asmm_map(human_arm(), LearningSettings(n_samples=100), rng=0)
    other = BlackBoxChain(human_arm().forward, lower=human_arm().lower, upper=human_arm().upper + 0.1)
    with pytest.raises(InvalidInputError, match="learned within other limits"):
        ASMM(other, learned)


def test_joint_sensitivity_measures_how_much_each_joint_moves_the_end_point(tmp_path):
    from asmm import KinematicChain
    from asmm.control.learned_map import ASMMMap
    from asmm.control.learning import joint_sensitivity

    # a planar arm of 1 m and 0.5 m links, then a joint about the tool's own axis: it moves nothing
    chain = KinematicChain(axes=[[0, 0, 1], [0, 0, 1], [1, 0, 0]], offsets=[[0, 0, 0], [1, 0, 0], [0.5, 0, 0]],
                           lower=[-1, -1, -1], upper=[1, 1, 1], tool_offset=[0.1, 0, 0])
    scale = joint_sensitivity(chain, 0.01, np.random.default_rng(0))
    assert scale.shape == (3,) and scale.mean() == pytest.approx(1.0)
    assert scale[0] > scale[1] > 0 and scale[2] == pytest.approx(0.0, abs=1e-9)
    learned = learn_asmm_map(chain, LearningSettings(n_samples=300, joint_scale="sensitivity"), rng=1)
    assert isinstance(learned.settings.joint_scale, tuple) and len(learned.settings.joint_scale) == 3
    np.testing.assert_allclose(learned.regressor().feature_weights[:3], learned.settings.joint_scale)
    again = ASMMMap.load(learned.save(tmp_path / "m.npz"))
    assert again.settings == learned.settings  # the measured metric travels with the map


def test_joint_scale_is_checked():
    for bad in ("wide", (1.0, -1.0), (), ("a", 1.0)):
        with pytest.raises(InvalidInputError, match="joint_scale"):
            LearningSettings(joint_scale=bad)
    with pytest.raises(InvalidInputError, match="3 factors"):
        LearningSettings(joint_scale=(1.0, 2.0)).feature_weights(3)
