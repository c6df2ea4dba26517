"""The parameters a sweep varies (``asmm sweep --param NAME=V1,V2,...``): their names, values and ranges.

A swept parameter is a field of :class:`~asmm.control.settings.LearningSettings` (but
``n_samples``) or of :class:`~asmm.control.settings.LoopParameters`; its values are parsed by the
type of the field, checked by the settings and kept within :data:`RANGES`, so that each point of a
sweep ends in bounded time and memory with finite numbers.
"""

from __future__ import annotations

import math
from dataclasses import fields, replace

from ..control import LearningSettings, LoopParameters
from ..control.settings import MAX_STEPS, parse_tolerance
from ..errors import InvalidInputError
from ..fields import describe
from ..validation import check_between, check_int
from .protocol import ReproduceSettings

__all__ = ["MAX_BATCH_SIZE", "MAX_NEIGHBORS", "MAX_WEIGHT", "RANGES", "check_name", "normal_value", "parse_grid",
           "parse_param", "sweepable", "value_label", "with_values"]

#: Most candidates of a learning batch swept: the learning compares every two of a batch.
MAX_BATCH_SIZE = 4096
#: Most neighbours k swept: each estimate of the learning holds k neighbours of every candidate of a batch.
MAX_NEIGHBORS = 1000
#: Largest weight of ``W`` (``joint_weight``, ``direction_weight``, a factor of ``joint_scale``) swept.
MAX_WEIGHT = 1e6
_WEIGHT_WHY = "weights of W against each other, the paper's 1 and 2: a million times more leaves the others no part"


def sweepable() -> dict:
    """The parameters a sweep can vary: ``{name: "learning" or "loop"}``.

    Every field of :class:`~asmm.control.settings.LearningSettings` but ``n_samples`` (the sizes N
    are the protocol's ``sizes``: every point is evaluated at each of them), and every field of
    :class:`~asmm.control.settings.LoopParameters`.  A swept value is checked by its setting and kept
    within a range (:data:`RANGES`: ``batch_size`` at most :data:`MAX_BATCH_SIZE`, ``n_neighbors`` at most
    :data:`MAX_NEIGHBORS`, ``step`` from 1e-9 to 1 rad...) so that each point ends in bounded time and
    memory with finite numbers; the message of a value outside says why.
    """
    names = {f.name: "learning" for f in fields(LearningSettings) if f.name != "n_samples"}
    names.update({f.name: "loop" for f in fields(LoopParameters)})
    return names


def _kind(name: str) -> str:
    """What the values of a parameter are: "int", "float", "str", "tolerance" or "joint_scale"."""
    if name in ("tolerance", "joint_scale"):
        return name
    group = LearningSettings if sweepable()[name] == "learning" else LoopParameters
    default = next(f.default for f in fields(group) if f.name == name)
    return type(default).__name__


_EXPECTED = {
    "int": "integers",
    "float": "numbers",
    "str": "words",
    "tolerance": "distances in metres or shares of the chain's workspace radius like 5%",
    "joint_scale": "'uniform', 'sensitivity' or per-joint factors joined by ':' like 1:1:0.5:0.5:1:1:1",
}


#: The range of each swept value beyond its setting's own checks: ``name: (low, high, why)`` in the unit of
#: the setting (:func:`~asmm.fields.describe`); an int ``low`` marks an integer setting, a ``high`` of None the
#: chain's workspace radius [m]. ``novelty`` and ``max_steps`` are bounded by their settings, ``joint_scale`` by
#: :func:`_check_range`.
RANGES = {
    "n_neighbors": (1, MAX_NEIGHBORS, "each estimate of the learning holds k neighbours of every candidate of a "
                                      "batch; 25 times the paper's 40"),
    "bandwidth": (1e-3, 1e3, "relative to the distance of the k-th neighbour: below, only the nearest counts; "
                             "above, all count alike"),
    "joint_weight": (0.0, MAX_WEIGHT, _WEIGHT_WHY),
    "direction_weight": (0.0, MAX_WEIGHT, _WEIGHT_WHY),
    "epsilon": (0.0, 2.0, "a candidate's novelty is a distance between unit vectors, at most 2: above, none is "
                          "ever stored"),
    "step": (1e-9, 1.0, "a probe must move the end point by more than float64 resolves, the learning dropping "
                        "moves under 1e-12 m, and stay a small change like the paper's 0.01 rad"),
    "batch_size": (1, MAX_BATCH_SIZE, "the learning compares every two candidates of a batch, batch_size squared "
                                      "numbers: 134 MB at 4,096, four times the default"),
    "dt": (1e-4, 1.0, "a control period from 10 kHz to 1 Hz; the paper's is 0.02 s"),
    "max_speed": (1e-3, 1e3, "beyond, a reach's steps overflow or never move"),
    "stiffness": (1e-3, 1e4, "beyond, a reach's steps overflow or never move"),
    "onset": (1e-3, 1e3, "onset**go_exponent must stay within float64"),
    "go_exponent": (1.0, 16.0, "t**go_exponent and onset**go_exponent must stay within float64 over a reach"),
    "tau": (1e-4, 1e3, "beyond, the filter's smoothing factor is lost in rounding"),
    "limit_margin": (0.0, math.pi, "half a turn, wider than any joint's half range"),
    "limit_avoidance": (0.0, 100.0, "a weight relative to the unit direction, 0.5 for robot arms"),
    "sensitivity": (0.0, 10.0, "an end-point displacement per radian: arms reach a few metres at most"),
    "tolerance": (0.0, None, "the chain's workspace radius; a share of it is given as a percentage like 5%"),
    "stall_steps": (1, MAX_STEPS, "the most steps a reach may take: a longer window never ends one"),
    "stall_distance": (0.0, None, "the chain's workspace radius"),
}


def _check_range(name: str, value, protocol: ReproduceSettings) -> None:
    """Refuse a swept ``value`` (already accepted by its setting) outside :data:`RANGES`, naming the parameter."""
    label = f"param {name}"
    if name == "joint_scale":
        if isinstance(value, tuple):
            n_dof = protocol.chain().n_dof
            if len(value) != n_dof:
                raise InvalidInputError(f"{label} must have {n_dof} factors joined by ':' (one per joint of the chain), "
                                        f"got {len(value)}: {value_label(value)}")
            for factor in value:
                check_between(factor, label, 0.0, MAX_WEIGHT, reason=_WEIGHT_WHY)
        return
    if name not in RANGES or isinstance(value, str):  # a share of the radius like '5%' is checked by its setting
        return
    low, high, why = RANGES[name]
    if high is None:
        high = protocol.chain().workspace_radius()
    if isinstance(low, int):
        check_int(value, label, minimum=low, maximum=high, reason=why)
    else:
        group = LearningSettings if sweepable()[name] == "learning" else LoopParameters
        check_between(value, label, low, high, unit=describe(group, name).unit or "", reason=why)


def _parse_value(name: str, text: str):
    kind = _kind(name)
    text = text.strip()
    try:
        if kind == "int":
            return int(text)
        if kind == "float":
            return float(text)
        if kind == "tolerance":
            return parse_tolerance(text)
        if kind == "joint_scale":
            return text if text in ("uniform", "sensitivity") or ":" not in text else tuple(float(v) for v in text.split(":"))
    except ValueError:
        raise InvalidInputError(f"param {name} must be {_EXPECTED[kind]} separated by commas, got {text!r}") from None
    return text


def parse_param(text: str) -> tuple:
    """One ``NAME=V1,V2,...`` of ``--param``, as ``(name, values)``.

    The values are parsed by the type of the setting (integers, numbers, words; a tolerance may be
    a share of the chain's workspace radius like ``5%``, read by
    :func:`~asmm.control.settings.parse_tolerance`; a joint scale a tuple joined by ``:``) and
    checked as in :class:`SweepSettings`.

    Raises
    ------
    InvalidInputError
        Naming the parameter, what was expected and what came.
    """
    if not isinstance(text, str) or "=" not in text:
        raise InvalidInputError(f"param must be NAME=V1,V2,... (a learning or loop setting and its values, like "
                                f"direction_weight=0.5,1,2), got {text!r}")
    name, _, values = text.partition("=")
    name = check_name(name.strip())
    if not values.strip():
        raise InvalidInputError(f"param {name} must have at least one value after '=', like {name}=V1,V2, got {text!r}")
    parts = values.split(",")
    if any(not p.strip() for p in parts):
        raise InvalidInputError(f"param {name} must have values separated by single commas, got an empty value in {values!r}")
    return name, tuple(_parse_value(name, p) for p in parts)


def parse_grid(texts) -> dict:
    """The grid of several ``--param`` texts, ``{name: values}`` in their order.

    Raises
    ------
    InvalidInputError
        On a bad text (see :func:`parse_param`), none at all, or a parameter given twice.
    """
    texts = list(texts or ())
    if not texts:
        raise InvalidInputError("param must be given at least once, like --param direction_weight=0.5,1,2, got none")
    grid = {}
    for text in texts:
        name, values = parse_param(text)
        if name in grid:
            raise InvalidInputError(f"param {name} must be given once with all its values (like {name}=V1,V2,V3), "
                                    f"got it twice")
        grid[name] = values
    return grid


def check_name(name: str) -> str:
    names = sweepable()
    if name == "n_samples":
        raise InvalidInputError("param n_samples is not swept with --param: every point is evaluated at each size N "
                                "of the protocol's sizes (--sizes)")
    if name not in names:
        learning = ", ".join(n for n, g in names.items() if g == "learning")
        loop = ", ".join(n for n, g in names.items() if g == "loop")
        raise InvalidInputError(f"param must name a learning setting ({learning}) or a loop setting ({loop}), "
                                f"got {name!r}")
    return name


def value_label(value) -> str:
    """A value as the table writes it: numbers exactly (repr), a tuple joined by ':'."""
    if isinstance(value, tuple):
        return ":".join(repr(v) for v in value)
    return value if isinstance(value, str) else repr(value)


def with_values(protocol: ReproduceSettings, values: dict) -> ReproduceSettings:
    """``protocol`` with the swept ``values`` in its learning and loop settings (checked by them)."""
    names = sweepable()
    learning = {k: v for k, v in values.items() if names[k] == "learning"}
    loop = {k: v for k, v in values.items() if names[k] == "loop"}
    return replace(protocol, learning=replace(protocol.learning, **learning) if learning else protocol.learning,
                   loop=protocol.loop.replace(**loop) if loop else protocol.loop)


def normal_value(name: str, value, protocol: ReproduceSettings):
    """``value`` as its settings keep it (a float for a float setting, '5%' for '5.0%'), or a message."""
    kind = _kind(name)
    if kind == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = float(value)
    try:
        checked = with_values(protocol, {name: value})
    except (InvalidInputError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"param {name} must be values its setting accepts, got {value_label(value)!r}: {exc}") from None
    group = checked.learning if sweepable()[name] == "learning" else checked.loop
    value = getattr(group, name)
    _check_range(name, value, protocol)
    return value
