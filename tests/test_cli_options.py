import argparse
import dataclasses

import pytest

from asmm.chain_source import ChainSource
from asmm.cli import build_parser
from asmm.cli import options
from asmm.control import settings
from asmm.control.settings import LearningSettings, LoopParameters
from asmm.errors import InvalidInputError
from asmm.experiments.adaptation import AdaptSettings
from asmm.experiments.protocol import ReproduceSettings
from asmm.fields import describe, format_value, shown_default

#: The settings whose fields each command's options set.
COMMAND_SETTINGS = {
    "learn": (LearningSettings, ChainSource),
    "reach": (LoopParameters, ChainSource),
    "reproduce": (ReproduceSettings, LearningSettings, LoopParameters, ChainSource),
    "sweep": (ReproduceSettings, LearningSettings, LoopParameters, ChainSource),
    "adapt": (AdaptSettings,),
}


def _commands(parser=None) -> dict:
    parser = build_parser() if parser is None else parser
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def _option(command: str, flag: str, parser=None) -> argparse.Action:
    return next(a for a in _commands(parser)[command]._actions if flag in a.option_strings)


def _help(action) -> str:
    return " ".join(action.help.replace("%%", "%").split())


def _declaring(classes, name: str):
    """The first of ``classes`` whose field ``name`` has a flag (None if none has)."""
    for cls in classes:
        try:
            if describe(cls, name).flag is not None:
                return cls
        except InvalidInputError:
            pass
    return None


def _library_default(cls, name: str) -> str:
    """What the library's default of a setting is, in words: the chain's for the learning and the loop."""
    if cls in (LearningSettings, LoopParameters):
        index = 0 if cls is LearningSettings else 1
        arm, robot = (getattr(settings.chain_defaults(robot)[index], name) for robot in (False, True))
        shown = lambda value: shown_default(cls, name, value)  # noqa: E731
        return shown(arm) if arm == robot else f"{shown(arm)} for the arm, {shown(robot)} with --urdf"
    return shown_default(cls, name)


def test_every_option_of_a_setting_shows_the_librarys_default():
    checked = 0
    for command, classes in COMMAND_SETTINGS.items():
        for action in _commands()[command]._actions:
            cls = _declaring(classes, action.dest)
            if cls is None or action.required:
                continue
            s = describe(cls, action.dest)
            assert s.flag in action.option_strings, (command, action.dest)
            assert action.default is None, (command, action.dest)  # not given: the library's default applies
            if s.default is not None or s.shown is not None:
                assert f"(default {_library_default(cls, action.dest)})" in _help(action), (command, action.dest)
                checked += 1
    assert checked >= 35


def test_every_other_option_with_a_default_shows_it():
    for command, sub in _commands().items():
        for action in sub._actions:
            if action.help == argparse.SUPPRESS or action.default in (None, False, argparse.SUPPRESS):
                continue
            default = action.default
            text = f"{default[0]}x{default[1]}" if action.dest == "size" else format_value(default)
            assert f"(default {text})" in _help(action), (command, action.dest)


def test_a_default_changed_in_one_place_is_the_one_the_help_shows(monkeypatch):
    from asmm.character import arm as arm_preset
    from asmm.render import camera, checks

    runs = next(f for f in dataclasses.fields(ReproduceSettings) if f.name == "runs")
    monkeypatch.setattr(runs, "default", 7)  # where the protocol's runs are declared
    monkeypatch.setattr(settings, "ROBOT_LEARNING", dataclasses.replace(settings.ROBOT_LEARNING, n_neighbors=99))
    monkeypatch.setattr(settings, "ROBOT_LOOP", settings.ROBOT_LOOP.replace(tolerance="10%"))
    monkeypatch.setattr(arm_preset, "REFERENCE_HEIGHT", 1.6)
    monkeypatch.setattr(checks, "DEFAULT_FPS", 30)
    monkeypatch.setattr(camera, "DEFAULT_SIZE", (640, 480))
    monkeypatch.setattr(camera, "DEFAULT_VIEW", "side")
    parser = build_parser()
    assert "learning runs (default 7)" in _help(_option("reproduce", "--runs", parser))
    assert "(default 40 for the arm, 99 with --urdf)" in _help(_option("learn", "--neighbors", parser))
    assert "(default 0.05 for the arm, 10% with --urdf)" in _help(_option("reach", "--tolerance", parser))
    assert "(default 1.6)" in _help(_option("reproduce", "--height", parser))
    assert "(default 30)" in _help(_option("demo", "--fps", parser))
    assert "(default 640x480)" in _help(_option("animate", "--size", parser))
    assert "(default side)" in _help(_option("demo", "--view", parser))
    args = parser.parse_args(["demo"])
    assert (args.fps, args.size, args.view) == (30, (640, 480), "side")  # and the value given when none is
    # the library follows the same declarations
    assert ChainSource(urdf="robot.urdf", tip="tip").defaults()[0].n_neighbors == 99
    assert ChainSource().arm_height == 1.6


def test_every_option_of_a_setting_is_in_the_error_table():
    table = options.option_table()
    for command, classes in COMMAND_SETTINGS.items():
        for action in _commands()[command]._actions:
            if _declaring(classes, action.dest) is not None:
                assert table[action.dest] in action.option_strings, (command, action.dest)
    assert table["tolerance"] == describe(LoopParameters, "tolerance").flag == "--tolerance"
    assert table["n_targets"] == "--targets" and table["changes"] == table["change"] == "--change"


def test_name_option_puts_the_option_beside_the_parameter():
    assert options.name_option("tolerance must be >= 0, got -1") == "tolerance (--tolerance) must be >= 0, got -1"
    assert options.name_option("rng must be a seed") == "rng (--seed) must be a seed"
    assert options.name_option("something else") == "something else"


def test_an_option_reads_its_text_with_the_librarys_parse():
    parser = argparse.ArgumentParser()
    options.add_setting(parser, LoopParameters, "tolerance", by_chain=True)
    options.add_setting(parser, ReproduceSettings, "sizes")
    options.add_setting(parser, LearningSettings, "novelty", by_chain=True)
    args = parser.parse_args(["--tolerance", "5%", "--sizes", "500,1000", "--novelty", "sensory"])
    assert (args.tolerance, args.sizes, args.novelty) == ("5%", (500, 1000), "sensory")
    assert parser.parse_args([]).tolerance is None  # not given: the chain's default applies
    assert options.given(args, ReproduceSettings) == {"sizes": (500, 1000)}
    with pytest.raises(SystemExit):
        parser.parse_args(["--novelty", "visual"])  # the choices are the library's


def test_a_field_without_a_flag_has_no_option():
    with pytest.raises(InvalidInputError, match="name must be a setting of LoopParameters with a flag, got 'dt'"):
        options.add_setting(argparse.ArgumentParser(), LoopParameters, "dt")


def test_the_size_option_follows_the_renderers_rule(monkeypatch):
    from asmm.render import checks

    assert options.image_size("32x64") == (32, 64)
    monkeypatch.setattr(checks, "MIN_SIZE", 64)  # one rule, the renderer's
    with pytest.raises(argparse.ArgumentTypeError, match="from 64 to 4096 like 720x960, got '32x64'"):
        options.image_size("32x64")
    with pytest.raises(argparse.ArgumentTypeError, match="two even numbers of pixels"):
        options.image_size("65x64")


def test_reaches_are_one_or_three_numbers():
    assert options.reaches_value("300") == (300,) and options.reaches_value("5,10,5") == (5, 10, 5)
    with pytest.raises(argparse.ArgumentTypeError, match="expected N"):
        options.reaches_value("1,2")
    with pytest.raises(argparse.ArgumentTypeError, match="expected comma-separated integers"):
        options.reaches_value("x")
