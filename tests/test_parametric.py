import numpy as np
import pytest

from asmm import human_arm
from asmm.control import ASMM, LearningSettings, LoopParameters, learn_asmm_map
from asmm.control.parametric import OnlineMLP, fit_mlp
from asmm.errors import InvalidInputError


def test_a_perceptron_trained_on_a_maps_samples_drives_the_loop_and_trains_online():
    arm = human_arm()
    m = learn_asmm_map(arm, LearningSettings(n_samples=600), rng=0)
    mlp, seconds = fit_mlp(m.inputs, m.outputs, seed=0)
    assert seconds > 0 and mlp.predict(m.inputs[:3]).shape == (3, 7)
    result = ASMM(arm, mlp, LoopParameters(max_steps=30)).reach_batch(arm.forward(arm.random_configurations(3, 1)), arm.random_configurations(3, 2))
    assert len(result) == 3 and "MLPRegressor" in result.direction
    trainer = OnlineMLP(mlp, batch=4, passes=2)
    before = [w.copy() for w in mlp.coefs_]
    for x, d in zip(m.inputs[:9], m.outputs[:9]):
        trainer(x, d)
    assert trainer.received == 9 and trainer.seconds > 0
    assert any(not np.array_equal(a, b) for a, b in zip(before, mlp.coefs_))
    replaying = OnlineMLP(mlp, batch=2, memory=m.regressor(), replay=3)
    replaying(m.inputs[0], m.outputs[0])
    replaying(m.inputs[1], m.outputs[1])
    assert replaying.seconds > 0
    with pytest.raises(InvalidInputError, match="memory"):
        OnlineMLP(mlp, replay=1)
