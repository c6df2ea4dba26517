from dataclasses import fields

import pytest

from asmm.control.settings import (JOINT_SCALES, NOVELTY_TESTS, ROBOT_LEARNING, ROBOT_LOOP, LearningSettings,
                                   LoopParameters, chain_defaults, parse_tolerance)
from asmm.errors import InvalidInputError
from asmm.fields import describe


@pytest.mark.parametrize("cls", [LearningSettings, LoopParameters])
def test_every_setting_is_declared_with_its_help(cls):
    for f in fields(cls):
        s = describe(cls, f.name)
        assert s.help and s.default == f.default


def test_the_choices_of_a_setting_are_the_library_constants():
    assert describe(LearningSettings, "novelty").choices == NOVELTY_TESTS
    assert describe(LearningSettings, "joint_scale").choices == JOINT_SCALES
    assert describe(LoopParameters, "tolerance").unit == "m" and describe(LoopParameters, "dt").unit == "s"


def test_chain_defaults_is_the_one_place_that_says_which_defaults_a_chain_gets():
    assert chain_defaults(robot=True) == (ROBOT_LEARNING, ROBOT_LOOP)
    assert chain_defaults(robot=False) == (LearningSettings(), LoopParameters())


@pytest.mark.parametrize("text, value", [("0.05", 0.05), (" 0.1 ", 0.1), ("5%", "5%"), ("5.0%", "5.0%"), ("-1", -1.0)])
def test_a_tolerance_is_read_from_text_and_checked_by_the_loop(text, value):
    assert parse_tolerance(text) == value
    if value == "5.0%":
        assert LoopParameters(tolerance=parse_tolerance(text)).tolerance == "5%"  # the loop keeps it normalised
    if value == -1.0:
        with pytest.raises(InvalidInputError, match="tolerance must be >= 0, got -1.0"):
            LoopParameters(tolerance=parse_tolerance(text))


def test_a_tolerance_that_is_neither_metres_nor_a_share_is_refused():
    with pytest.raises(InvalidInputError, match="expected a distance in metres or a share of the chain's workspace "
                                                "radius like 5%, got '5x'"):
        parse_tolerance("5x")
    with pytest.raises(InvalidInputError, match="tolerance must be a distance in metres or a share of the chain's "
                                                "workspace radius like '5%', got '200%'"):
        LoopParameters(tolerance=parse_tolerance("200%"))


def test_a_relative_tolerance_is_resolved_for_a_workspace_radius():
    params = LoopParameters(tolerance="5%")
    assert params.relative_tolerance == pytest.approx(0.05)
    assert params.resolved(2.0).tolerance == pytest.approx(0.1)
    with pytest.raises(InvalidInputError, match="radius must be > 0"):
        params.resolved(0.0)
