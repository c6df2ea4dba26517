"""Settings declared once: what a user interface shows of a field of a settings dataclass.

A field of a settings dataclass (:class:`~asmm.control.settings.LearningSettings`,
:class:`~asmm.control.settings.LoopParameters`, :class:`~asmm.chain_source.ChainSource`,
:class:`~asmm.experiments.protocol.ReproduceSettings`,
:class:`~asmm.experiments.adaptation.AdaptSettings`) is declared with :func:`setting`, which keeps
beside its default a short help text, the command-line option that sets it, its unit and the values
it may take, in the spirit of scikit-learn's ``_parameter_constraints``::

    tolerance: float | str = setting(0.05, help="reached below this distance [unit], or ...",
                                     flag="--tolerance", unit="m", parse=parse_tolerance)

:func:`describe` reads it back.  The ``asmm`` command builds its options from these fields
(:func:`asmm.cli.options.add_setting`: flag, help, choices and the default shown, never a copy of
it) and names the option of a parameter in its error messages (:func:`flags`).  The values are
still checked by the dataclass itself, in its ``__post_init__``.
"""

from __future__ import annotations

import dataclasses
from typing import Callable, NamedTuple

from .errors import InvalidInputError

__all__ = ["Setting", "describe", "flags", "format_value", "int_list", "setting", "shown_default"]

#: The key of a field's metadata that :func:`setting` fills.
_KEY = "asmm.setting"


class Setting(NamedTuple):
    """What :func:`setting` declared of a field, with its default.

    Attributes
    ----------
    name : str
        The field's name, the parameter named in error messages.
    default : object
        The field's default (``dataclasses.MISSING`` when it has none); a ``default_factory`` is called.
    help : str
        What the setting is, in a few words; ``[unit]`` in it stands for the unit (else the unit ends it).
    flag : str or None
        The command-line option that sets it, like ``"--tolerance"``.
    unit : str or None
        Its unit, like ``"m"`` or ``"rad/s"``.
    choices : tuple or None
        The values it may take (a library constant such as
        :data:`~asmm.control.settings.NOVELTY_TESTS`).
    parse : callable or None
        ``parse(text) -> value`` for a value given as text, raising
        :class:`~asmm.errors.InvalidInputError`; by default the type of the default.
    metavar : str or None
        The value's name in a usage line.
    shown : callable or None
        ``shown(default) -> str``, the default as a help shows it (by default :func:`format_value`).
    """

    name: str
    default: object
    help: str
    flag: str | None
    unit: str | None
    choices: tuple | None
    parse: Callable | None
    metavar: str | None
    shown: Callable | None


def setting(default=dataclasses.MISSING, *, help: str, flag: str | None = None, unit: str | None = None,
            choices=None, parse: Callable | None = None, metavar: str | None = None, shown: Callable | None = None,
            default_factory=dataclasses.MISSING):
    """A dataclass field with its default and what a user interface shows of it (see :class:`Setting`).

    Parameters
    ----------
    default : object, optional
        The field's default, as for :func:`dataclasses.field`.
    help, flag, unit, choices, parse, metavar, shown
        See :class:`Setting`.
    default_factory : callable, optional
        As for :func:`dataclasses.field`.

    Returns
    -------
    dataclasses.Field
    """
    if not isinstance(help, str) or not help:
        raise InvalidInputError(f"help must be a non-empty text, got {help!r}")
    if flag is not None and (not isinstance(flag, str) or not flag.startswith("--")):
        raise InvalidInputError(f"flag must be an option like '--tolerance', got {flag!r}")
    meta = {"help": help, "flag": flag, "unit": unit, "choices": None if choices is None else tuple(choices),
            "parse": parse, "metavar": metavar, "shown": shown}
    return dataclasses.field(default=default, default_factory=default_factory, metadata={_KEY: meta})


def describe(cls, name: str) -> Setting:
    """What the field ``name`` of the settings dataclass ``cls`` declares (see :func:`setting`).

    Raises
    ------
    InvalidInputError
        If ``cls`` has no such field, or it was not declared with :func:`setting`.
    """
    found = {f.name: f for f in dataclasses.fields(cls)}
    if name not in found or _KEY not in found[name].metadata:
        declared = [n for n, f in found.items() if _KEY in f.metadata]
        raise InvalidInputError(f"name must be a setting of {cls.__name__} ({', '.join(declared)}), got {name!r}")
    f = found[name]
    default = f.default
    if default is dataclasses.MISSING and f.default_factory is not dataclasses.MISSING:
        default = f.default_factory()
    return Setting(name, default, **f.metadata[_KEY])


def flags(*classes) -> dict:
    """``{parameter: option}`` of every field of ``classes`` that has a flag, like ``{"tolerance": "--tolerance"}``.

    Raises
    ------
    InvalidInputError
        If one name has two different flags.
    """
    table = {}
    for cls in classes:
        for f in dataclasses.fields(cls):
            flag = f.metadata.get(_KEY, {}).get("flag")
            if flag is None:
                continue
            if table.setdefault(f.name, flag) != flag:
                raise InvalidInputError(f"{f.name} must have one flag, got {table[f.name]} and {flag} "
                                        f"(in {cls.__name__})")
    return table


def format_value(value) -> str:
    """A value as a help shows it: ``0.05``, ``2`` (a float with ``g``), ``5%``, ``grnn``, ``50,300,100``."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (tuple, list)):
        return ",".join(format_value(v) for v in value)
    return str(value)


def shown_default(cls, name: str, default=dataclasses.MISSING) -> str:
    """The default of the field ``name`` of ``cls`` (or ``default``) as its help shows it."""
    s = describe(cls, name)
    value = s.default if default is dataclasses.MISSING else default
    return s.shown(value) if s.shown is not None else format_value(value)


def int_list(text: str) -> tuple:
    """Comma-separated integers like ``1000,5000,85000`` as a tuple (their values are checked by their setting).

    Raises
    ------
    InvalidInputError
        If a part is not an integer.
    """
    try:
        return tuple(int(part) for part in str(text).split(","))
    except ValueError:
        raise InvalidInputError(f"expected comma-separated integers like 1000,5000,85000, got {text!r}") from None
