"""asmm.experiments.sweep_params: the swept parameters, their values and their ranges."""

import pytest

from asmm.errors import InvalidInputError
from asmm.experiments import ReproduceSettings
from asmm.experiments.sweep import SweepSettings
from asmm.experiments.sweep_params import RANGES, normal_value, parse_grid, parse_param, sweepable, value_label, with_values

TINY_PROTOCOL = ReproduceSettings(runs=2, n_targets=4, sizes=(50, 100))


@pytest.mark.parametrize("text, name, values", [
    ("direction_weight=0.5,1,2,4", "direction_weight", (0.5, 1.0, 2.0, 4.0)),
    ("n_neighbors=20,40", "n_neighbors", (20, 40)),
    (" novelty = joint,sensory ", "novelty", ("joint", "sensory")),
    ("tolerance=0.05,5%", "tolerance", (0.05, "5%")),
    ("joint_scale=uniform,1:1:1:1:0.5:0.5:0.5", "joint_scale", ("uniform", (1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5))),
    ("max_steps=200", "max_steps", (200,)),
])
def test_a_param_is_parsed_by_the_type_of_its_setting(text, name, values):
    assert parse_param(text) == (name, values)


def test_the_grid_is_every_param_in_order_and_refuses_a_param_twice():
    assert parse_grid(["n_neighbors=40,20", "epsilon=0.1"]) == {"n_neighbors": (40, 20), "epsilon": (0.1,)}
    with pytest.raises(InvalidInputError, match="param epsilon must be given once with all its values"):
        parse_grid(["epsilon=0.1", "epsilon=0.2"])
    with pytest.raises(InvalidInputError, match="param must be given at least once"):
        parse_grid([])


def test_a_value_is_kept_as_its_setting_keeps_it_and_labelled_exactly():
    assert normal_value("direction_weight", 1, TINY_PROTOCOL) == 1.0
    assert normal_value("tolerance", "5.0%", TINY_PROTOCOL) == "5%"
    assert value_label((1.0, 0.5)) == "1.0:0.5" and value_label(0.1) == "0.1" and value_label("joint") == "joint"
    changed = with_values(TINY_PROTOCOL, {"epsilon": 0.2, "max_steps": 100})
    assert (changed.learning.epsilon, changed.loop.max_steps) == (0.2, 100)
    assert TINY_PROTOCOL.learning.epsilon != 0.2  # a new settings object; the protocol's is unchanged


def test_every_sweepable_setting_has_a_range():
    bounded_by_their_settings = {"novelty", "max_steps", "joint_scale"}  # a choice, MAX_STEPS, per-joint factors
    assert set(RANGES) | bounded_by_their_settings == set(sweepable())
    with pytest.raises(InvalidInputError, match="param batch_size must be <= 4,096"):
        SweepSettings({"batch_size": (1024, 20_000_000)}, TINY_PROTOCOL)
    values = SweepSettings({"step": (1e-9, 1.0), "batch_size": (1, 4096)}, TINY_PROTOCOL).grid  # the ends are in
    assert values == {"step": (1e-9, 1.0), "batch_size": (1, 4096)}
