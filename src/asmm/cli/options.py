"""The command's options, built from the library's settings, and the table that names them in errors.

An option that sets a field of a settings dataclass is made by :func:`add_setting` from the field
(:func:`asmm.fields.describe`): its flag, help, unit, choices, how its text is read, and the default
its help shows, which is the library's (the field's, or the chain's from
:meth:`~asmm.chain_source.ChainSource.defaults`), never a copy of it.  The argument's own default is
None, "not given", so that the library's default applies.  :func:`add_option` does the same for an
option whose default is a library constant (``--fps``, ``--size``).

:func:`option_table` maps each library parameter to its option, from the flags of the same fields
(and of the few parameters of functions), so that :func:`name_option` can say
``"tolerance (--tolerance) must be >= 0, got -0.1"``.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools

from ..errors import InvalidInputError
from ..fields import describe, flags, format_value, shown_default

__all__ = ["add_option", "add_setting", "given", "image_size", "library_type", "name_option", "option_table",
           "reaches_value", "settings_classes"]


# ---------------------------------------------------------------------- argument types
def library_type(parse, name: str | None = None):
    """``parse(text)`` as an argparse type: its :class:`~asmm.errors.InvalidInputError` becomes argparse's error."""

    def read(text):
        try:
            return parse(text)
        except InvalidInputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    read.__name__ = name or getattr(parse, "__name__", "value")
    return read


def image_size(text: str) -> tuple:
    """An image size WIDTHxHEIGHT [px], by the rule of :func:`~asmm.render.checks.check_size` for an MP4."""
    from ..render.checks import check_size, size_rule

    parts = text.lower().replace(" ", "").split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels like 720x960, got {text!r}") from None
    try:
        return check_size((width, height), even=True)
    except InvalidInputError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT as {size_rule(even=True)} like 720x960, "
                                         f"got {text!r}") from None


def reaches_value(text: str) -> tuple:
    """Reaches after the change (``300``), or before, after and in the washout (``50,300,100``)."""
    from ..fields import int_list

    parts = library_type(int_list)(text)
    if len(parts) not in (1, 3):
        raise argparse.ArgumentTypeError(f"expected N (reaches after the change) or BEFORE,AFTER,WASHOUT, got {text!r}")
    return parts


# ---------------------------------------------------------------------- the settings
def settings_classes() -> tuple:
    """The settings dataclasses whose fields the options set."""
    from ..chain_source import ChainSource
    from ..control.settings import LearningSettings, LoopParameters
    from ..experiments.adaptation import AdaptSettings
    from ..experiments.protocol import ReproduceSettings

    return LearningSettings, LoopParameters, ChainSource, ReproduceSettings, AdaptSettings


#: Parameters of library functions (not fields of settings) and the options that carry them.
_FUNCTION_OPTIONS = {
    "rng": "--seed",
    "workers": "--workers",
    "dask_address": "--dask-address",
    "fps": "--fps",
    "size": "--size",
    "view": "--view",
    "target": "--target",
    "q0": "--start",
    "path": "--urdf",
    "port": "--port",
    "out": "--out",
    "out_dir": "--out",
    "model": "--model",
    "param": "--param",
    "change": "--change",
}


@functools.lru_cache(maxsize=1)
def _table() -> dict:
    return {**_FUNCTION_OPTIONS, **flags(*settings_classes())}


def option_table() -> dict:
    """``{library parameter: option}``: the flags of the settings' fields, and of the functions' parameters."""
    return dict(_table())


def name_option(message: str) -> str:
    """Put the command-line option beside the library parameter that a message starts with."""
    name, space, rest = message.partition(" ")
    option = _table().get(name)
    return f"{name} ({option}) {rest}" if option and space else message


def given(args, cls, names=None) -> dict:
    """The fields of ``cls`` (or only ``names``) that the options of ``args`` set (those not None)."""
    names = [f.name for f in dataclasses.fields(cls)] if names is None else names
    return {name: getattr(args, name) for name in names if getattr(args, name, None) is not None}


# ---------------------------------------------------------------------- building the options
def _help(text: str, unit: str | None, default: str | None) -> str:
    """A help line: ``text``, its unit where ``[unit]`` stands (else at the end), then the default; ``%`` escaped."""
    if unit:
        text = text.replace("[unit]", f"[{unit}]") if "[unit]" in text else f"{text} [{unit}]"
    if default is not None:
        text = f"{text} (default {default})"
    return text.replace("%", "%%")


def _chain_default(cls, name: str) -> str:
    """The defaults of a learning or loop setting for the arm and for a URDF robot, in words."""
    from ..control.settings import LearningSettings, chain_defaults

    index = 0 if cls is LearningSettings else 1
    arm, robot = (getattr(chain_defaults(robot)[index], name) for robot in (False, True))
    if arm == robot:
        return shown_default(cls, name, arm)
    return f"{shown_default(cls, name, arm)} for the arm, {shown_default(cls, name, robot)} with --urdf"


def add_setting(parser, cls, name: str, *, help: str | None = None, by_chain: bool = False, required: bool = False,
                **kwargs):
    """Add the option of the field ``name`` of the settings dataclass ``cls`` to ``parser``.

    Parameters
    ----------
    parser : argparse.ArgumentParser or argument group
    cls : type
        A settings dataclass whose field was declared with :func:`asmm.fields.setting` (with a flag).
    name : str
        The field; the option's ``dest``.
    help : str, optional
        Another help text than the field's (the unit and the default are still added).
    by_chain : bool
        The default depends on the chain (a field of :class:`~asmm.control.settings.LearningSettings` or
        :class:`~asmm.control.settings.LoopParameters`): the help shows the arm's and the robot's.
    required : bool
        The option must be given (no default shown).
    **kwargs
        Passed on to ``add_argument`` (``type``, ``metavar``...).

    Returns
    -------
    argparse.Action
    """
    s = describe(cls, name)
    if s.flag is None:
        raise InvalidInputError(f"name must be a setting of {cls.__name__} with a flag, got {name!r}")
    if required or (s.default is None and s.shown is None):  # no default, or none to show
        shown = None
    elif by_chain:
        shown = _chain_default(cls, name)
    else:
        shown = shown_default(cls, name)
    options = {"dest": name, "default": None, "required": required, "help": _help(help or s.help, s.unit, shown),
               "metavar": s.metavar or s.flag[2:].upper().replace("-", "_")}
    if s.choices is not None:
        del options["metavar"]  # argparse shows the choices
        options["choices"] = s.choices
    elif s.parse is not None:
        options["type"] = library_type(s.parse, name)
    elif isinstance(s.default, (int, float)) and not isinstance(s.default, bool):
        options["type"] = type(s.default)
    options.update(kwargs)
    return parser.add_argument(s.flag, **options)


def add_option(parser, flag: str, *, default, help: str, unit: str | None = None, shown: str | None = None, **kwargs):
    """Add an option whose default is a library constant; the help shows it (or ``shown``)."""
    text = _help(help, unit, format_value(default) if shown is None else shown)
    return parser.add_argument(flag, default=default, help=text, **kwargs)
