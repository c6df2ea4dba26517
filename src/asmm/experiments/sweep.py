"""A grid of learning and loop settings x runs, each point the protocol's ASMM evaluation (``asmm sweep``).

A *setting* is one combination of the swept values; a *point* is a setting and a run.  Each point
learns a map with the protocol's own task (:func:`~asmm.experiments.protocol._task_learn`, the
random stream of that run) and evaluates it at every size N with the protocol's evaluation
(:func:`~asmm.experiments.protocol._task_eval_asmm`: the run's targets and starts, the same for
every setting), so a point whose settings are the protocol's gives exactly the records of
``asmm reproduce`` for that run.

Resuming
--------
Each finished point is written at once, as one small JSON file ``points/<key>.json`` of the
output folder (atomically: written beside, then renamed), named by a digest of everything that
determines it.  A run stopped at any moment (Ctrl-C, SIGTERM, a crash, SIGKILL) loses at most the
points in flight; run again, it reads the points already there and computes only the missing ones.
``points/settings.json``, written before the first point, holds the settings that do not vary
over the grid: a run whose fixed settings differ (targets, sizes, seed, chain, the values of the
settings not swept, the swept names, the asmm version) is refused, so a folder never mixes two
sweeps.  Adding values to the grid or runs to the sweep is allowed: the points already computed are
kept.

The files of ``points/`` are read back as regular files of at most :data:`MAX_STATE_BYTES` bytes,
never through a symbolic link: anything else at one of their names (a link, a FIFO, a device) is
refused before any work, naming it.  A point file that does not hold its point (not JSON, another
format, another point, a value out of its range such as an error rate of -7, NaN or a word) is
treated as missing: its point is computed again, and a warning says so and why.

The table ``sweep.csv`` (and ``sweep.parquet``), the figures and ``sweep.json`` are assembled from
the points at the end of a run, written into a fresh folder and moved into the output folder file by
file (``points/`` stays where it is: it is the sweep's state, not one run's output).  Every one of
them can be derived again from the points: a run stopped while they are moved leaves at worst an
outdated table, rewritten by the next run, which has nothing left to compute.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import json
import logging
import math
import os
import stat
import time
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from .. import __version__
from ..control import LearningSettings, LoopParameters
from ..control.settings import MAX_STEPS
from ..errors import InvalidInputError
from ..fileio import atomic_write, check_output_folder, fresh_folder, read_regular_file, remove_stale
from ..validation import check_between, check_int
from .protocol import (
    ReproduceSettings,
    _task_eval_asmm,
    _task_learn,
    _versions,
    check_workers,
    size_chunks,
    task_pool,
)

__all__ = [
    "MAX_BATCH_SIZE",
    "MAX_NEIGHBORS",
    "MAX_STATE_BYTES",
    "MAX_SWEEP_POINTS",
    "MAX_SWEEP_SIZES",
    "MAX_WEIGHT",
    "SWEEP_FILES",
    "TABLE_COLUMNS",
    "SweepCost",
    "SweepResult",
    "SweepSettings",
    "is_sweep_output",
    "parse_grid",
    "parse_param",
    "run_sweep",
    "sweep",
    "sweep_cost",
    "sweepable",
]

_log = logging.getLogger(__name__)

#: Most points (settings x runs) of a sweep.
MAX_SWEEP_POINTS = 1_000
_POINTS_WHY = ("each point learns a map of the largest N and evaluates it at every N, a minute or more at the paper's "
               "sizes: more is days of computing; run a part of the grid at a time into the same --out, whose points are "
               "kept")
#: Most sizes N of a sweep (the paper's protocol has 16).
MAX_SWEEP_SIZES = 100
#: Longest file read back from ``points/`` [bytes]; a point file is about 200 bytes per size N.
MAX_STATE_BYTES = 1 << 20
#: Most candidates of a learning batch swept: the learning compares every two of a batch.
MAX_BATCH_SIZE = 4096
#: Most neighbours k swept: each estimate of the learning holds k neighbours of every candidate of a batch.
MAX_NEIGHBORS = 1000
#: Largest weight of ``W`` (``joint_weight``, ``direction_weight``, a factor of ``joint_scale``) swept.
MAX_WEIGHT = 1e6
_WEIGHT_WHY = "weights of W against each other, the paper's 1 and 2: a million times more leaves the others no part"
#: The columns of ``sweep.csv`` after one per swept parameter.
TABLE_COLUMNS = ("run", "n_samples", "error_rate", "mean_time_to_target", "mean_residual_distance")
#: The version of the files under ``points/``.
POINTS_FORMAT = 1
_SETTINGS_FILE = "settings.json"


# ---------------------------------------------------------------------- the parameters
def sweepable() -> dict:
    """The parameters a sweep can vary: ``{name: "learning" or "loop"}``.

    Every field of :class:`~asmm.control.settings.LearningSettings` but ``n_samples`` (the sizes N
    are the protocol's ``sizes``: every point is evaluated at each of them), and every field of
    :class:`~asmm.control.settings.LoopParameters`.  A swept value is checked by its setting and kept
    within a range (``_RANGES``: ``batch_size`` at most :data:`MAX_BATCH_SIZE`, ``n_neighbors`` at most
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
    "tolerance": "distances in metres or shares of the reach like 5%",
    "joint_scale": "'uniform', 'sensitivity' or per-joint factors joined by ':' like 1:1:0.5:0.5:1:1:1",
}


#: The range of each swept value beyond its setting's own checks: ``name: (low, high, unit, why)``; an int
#: ``low`` marks an integer setting, a ``high`` of None the chain's reach [m]. ``novelty`` and ``max_steps``
#: are bounded by their settings, ``joint_scale`` by :func:`_check_range`.
_RANGES = {
    "n_neighbors": (1, MAX_NEIGHBORS, "", "each estimate of the learning holds k neighbours of every candidate of a "
                                          "batch; 25 times the paper's 40"),
    "bandwidth": (1e-3, 1e3, "", "relative to the distance of the k-th neighbour: below, only the nearest counts; "
                                 "above, all count alike"),
    "joint_weight": (0.0, MAX_WEIGHT, "", _WEIGHT_WHY),
    "direction_weight": (0.0, MAX_WEIGHT, "", _WEIGHT_WHY),
    "epsilon": (0.0, 2.0, "", "a candidate's novelty is a distance between unit vectors, at most 2: above, none is "
                              "ever stored"),
    "step": (1e-9, 1.0, "rad", "a probe must move the end point by more than float64 resolves, the learning dropping "
                               "moves under 1e-12 m, and stay a small change like the paper's 0.01 rad"),
    "batch_size": (1, MAX_BATCH_SIZE, "", "the learning compares every two candidates of a batch, batch_size squared "
                                          "numbers: 134 MB at 4,096, four times the default"),
    "dt": (1e-4, 1.0, "s", "a control period from 10 kHz to 1 Hz; the paper's is 0.02 s"),
    "max_speed": (1e-3, 1e3, "rad/s", "beyond, a reach's steps overflow or never move"),
    "stiffness": (1e-3, 1e4, "rad/s per m", "beyond, a reach's steps overflow or never move"),
    "onset": (1e-3, 1e3, "s", "onset**go_exponent must stay within float64"),
    "go_exponent": (1.0, 16.0, "", "t**go_exponent and onset**go_exponent must stay within float64 over a reach"),
    "tau": (1e-4, 1e3, "s", "beyond, the filter's smoothing factor is lost in rounding"),
    "limit_margin": (0.0, math.pi, "rad", "half a turn, wider than any joint's half range"),
    "limit_avoidance": (0.0, 100.0, "", "a weight relative to the unit direction, 0.5 for robot arms"),
    "sensitivity": (0.0, 10.0, "m/rad", "an end-point displacement per radian: arms reach a few metres at most"),
    "tolerance": (0.0, None, "m", "the chain's reach; a share of it is given as a percentage like 5%"),
    "stall_steps": (1, MAX_STEPS, "", "the most steps a reach may take: a longer window never ends one"),
    "stall_distance": (0.0, None, "m", "the chain's reach"),
}


def _check_range(name: str, value, protocol: ReproduceSettings) -> None:
    """Refuse a swept ``value`` (already accepted by its setting) outside :data:`_RANGES`, naming the parameter."""
    label = f"param {name}"
    if name == "joint_scale":
        if isinstance(value, tuple):
            n_dof = protocol.chain().n_dof
            if len(value) != n_dof:
                raise InvalidInputError(f"{label} must have {n_dof} factors joined by ':' (one per joint of the chain), "
                                        f"got {len(value)}: {_label(value)}")
            for factor in value:
                check_between(factor, label, 0.0, MAX_WEIGHT, reason=_WEIGHT_WHY)
        return
    if name not in _RANGES or isinstance(value, str):  # a share of the reach like '5%' is checked by its setting
        return
    low, high, unit, why = _RANGES[name]
    if high is None:
        high = protocol.chain().reach()
    if isinstance(low, int):
        check_int(value, label, minimum=low, maximum=high, reason=why)
    else:
        check_between(value, label, low, high, unit=unit, reason=why)


def _parse_value(name: str, text: str):
    kind = _kind(name)
    text = text.strip()
    try:
        if kind == "int":
            return int(text)
        if kind == "float":
            return float(text)
        if kind == "tolerance":
            return text if text.endswith("%") else float(text)
        if kind == "joint_scale":
            return text if text in ("uniform", "sensitivity") or ":" not in text else tuple(float(v) for v in text.split(":"))
    except ValueError:
        raise InvalidInputError(f"param {name} must be {_EXPECTED[kind]} separated by commas, got {text!r}") from None
    return text


def parse_param(text: str) -> tuple:
    """One ``NAME=V1,V2,...`` of ``--param``, as ``(name, values)``.

    The values are parsed by the type of the setting (integers, numbers, words; a tolerance may be
    a share of the reach like ``5%``, a joint scale a tuple joined by ``:``) and checked as in
    :class:`SweepSettings`.

    Raises
    ------
    InvalidInputError
        Naming the parameter, what was expected and what came.
    """
    if not isinstance(text, str) or "=" not in text:
        raise InvalidInputError(f"param must be NAME=V1,V2,... (a learning or loop setting and its values, like "
                                f"direction_weight=0.5,1,2), got {text!r}")
    name, _, values = text.partition("=")
    name = _check_name(name.strip())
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


def _check_name(name: str) -> str:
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


def _label(value) -> str:
    """A value as the table writes it: numbers exactly (repr), a tuple joined by ':'."""
    if isinstance(value, tuple):
        return ":".join(repr(v) for v in value)
    return value if isinstance(value, str) else repr(value)


def _set(protocol: ReproduceSettings, values: dict) -> ReproduceSettings:
    """``protocol`` with the swept ``values`` in its learning and loop settings (checked by them)."""
    names = sweepable()
    learning = {k: v for k, v in values.items() if names[k] == "learning"}
    loop = {k: v for k, v in values.items() if names[k] == "loop"}
    return replace(protocol, learning=replace(protocol.learning, **learning) if learning else protocol.learning,
                   loop=protocol.loop.replace(**loop) if loop else protocol.loop)


def _normal(name: str, value, protocol: ReproduceSettings):
    """``value`` as its settings keep it (a float for a float setting, '5%' for '5.0%'), or a message."""
    kind = _kind(name)
    if kind == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = float(value)
    try:
        checked = _set(protocol, {name: value})
    except (InvalidInputError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"param {name} must be values its setting accepts, got {_label(value)!r}: {exc}") from None
    group = checked.learning if sweepable()[name] == "learning" else checked.loop
    value = getattr(group, name)
    _check_range(name, value, protocol)
    return value


# ---------------------------------------------------------------------- the settings
@dataclass(frozen=True)
class SweepSettings:
    """A grid of settings x runs of the protocol's ASMM evaluation.

    Parameters
    ----------
    grid : dict of str to sequence
        The swept parameters (see :func:`sweepable`) and their values, in order: the table has a
        column per parameter, and the figures draw the first two.
    protocol : ReproduceSettings
        Everything else: ``runs``, ``n_targets``, ``sizes``, ``seed``, the chain, and the learning
        and loop settings whose swept fields the grid replaces.  Its W sweep, figure 9 and learner
        are not used.

    Raises
    ------
    InvalidInputError
        For an unknown parameter, no values, a value given twice, a value (or a combination) its
        settings refuse, a value outside its range (see :func:`sweepable`; each bounded so that a
        point ends in bounded memory and time, and without overflow), a learner other than the GRNN,
        more than :data:`MAX_SWEEP_SIZES` sizes or more than :data:`MAX_SWEEP_POINTS` points.
    """

    grid: dict
    protocol: ReproduceSettings

    def __post_init__(self):
        if not isinstance(self.protocol, ReproduceSettings):
            raise InvalidInputError(f"protocol must be a ReproduceSettings, got {self.protocol!r}")
        if self.protocol.learner != "grnn":
            raise InvalidInputError(f"learner must be 'grnn' for a sweep (its points are ASMM's error rates), "
                                    f"got {self.protocol.learner!r}")
        if not isinstance(self.grid, dict) or not self.grid:
            raise InvalidInputError(f"grid must map at least one setting to its values, got {self.grid!r}")
        protocol = replace(self.protocol, w_sweep=(), w_sweep_samples=self.protocol.sizes[-1], fig9_tries=0)
        object.__setattr__(self, "protocol", protocol)
        if len(protocol.sizes) > MAX_SWEEP_SIZES:
            raise InvalidInputError(f"sizes must be at most {MAX_SWEEP_SIZES} numbers for a sweep (every point is "
                                    f"evaluated at each; the paper's protocol has 16), got {len(protocol.sizes):,}")
        given = {}
        for name, values in self.grid.items():
            name = _check_name(name)
            if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
                raise InvalidInputError(f"param {name} must have a sequence of values, got {values!r}")
            given[name] = tuple(values)
            if not given[name]:
                raise InvalidInputError(f"param {name} must have at least one value, got none")
        n_settings = math.prod(len(v) for v in given.values())
        n_points = n_settings * protocol.runs
        if n_points > MAX_SWEEP_POINTS:  # before any value is checked: a huge grid is refused at once
            raise InvalidInputError(f"grid must have at most {MAX_SWEEP_POINTS:,} points (settings x runs; {_POINTS_WHY}), "
                                    f"got {n_settings:,} settings x {protocol.runs} runs = {n_points:,}")
        grid = {}
        for name, values in given.items():
            normal, seen = [], set()
            for v in values:
                v = _normal(name, v, protocol)
                if v in seen:
                    raise InvalidInputError(f"param {name} must have distinct values, got {_label(v)} twice")
                seen.add(v)
                normal.append(v)
            grid[name] = tuple(normal)
        object.__setattr__(self, "grid", grid)
        for values in self.settings():  # every combination checked by the settings before any work
            try:
                _set(protocol, values)
            except InvalidInputError as exc:
                raise InvalidInputError(f"param values {self.describe(values)} must make valid settings together, "
                                        f"got: {exc}") from None

    @property
    def n_points(self) -> int:
        """Settings x runs."""
        return math.prod(len(v) for v in self.grid.values()) * self.protocol.runs

    def settings(self) -> list:
        """Every combination of the grid, ``{name: value}``, the last parameter varying fastest."""
        names = list(self.grid)
        return [dict(zip(names, combo)) for combo in itertools.product(*self.grid.values())]

    @staticmethod
    def describe(values: dict) -> str:
        """``"direction_weight=0.5, n_neighbors=20"``."""
        return ", ".join(f"{k}={_label(v)}" for k, v in values.items())

    def points(self) -> list:
        """Every point: ``(values, run, protocol settings, key)``, in the table's order."""
        out = []
        for values in self.settings():
            settings = _set(self.protocol, values)
            identity = {k: v for k, v in settings.as_dict().items() if k != "runs"}
            for run in range(self.protocol.runs):
                out.append((values, run, settings, _digest({"point": identity, "run": run})))
        return out

    def fixed(self) -> dict:
        """What a folder's points must share: every setting but the swept values and the runs."""
        s = self.protocol.as_dict()
        swept = set(self.grid)
        for group in ("learning", "loop"):
            s[group] = {k: v for k, v in s[group].items() if k not in swept}
        for name in ("runs", "w_sweep", "w_sweep_samples", "fig9_tries", "learner"):
            s.pop(name)
        return _plain({"swept": list(self.grid), **s, "asmm": __version__})


@dataclass(frozen=True)
class SweepCost:
    """What a whole sweep asks for (see :func:`sweep_cost`).

    Attributes
    ----------
    points : int
        Settings x runs.
    samples : int
        Samples learned in all: each point learns a map of the largest N.
    reaches : int
        Reaches evaluated in all: each point reaches its targets at every N.
    """

    points: int
    samples: int
    reaches: int


def sweep_cost(settings: SweepSettings) -> SweepCost:
    """The work of every point of ``settings``, the points already in a folder counted too.

    The command asks for ``--yes`` when it is large, as it does for a large map.

    Parameters
    ----------
    settings : SweepSettings

    Returns
    -------
    SweepCost
    """
    s = settings.protocol
    return SweepCost(points=settings.n_points, samples=settings.n_points * s.sizes[-1],
                     reaches=settings.n_points * len(s.sizes) * s.n_targets)


def _plain(value):
    """``value`` as JSON gives it back (tuples as lists)."""
    return json.loads(json.dumps(value, allow_nan=False))


def _digest(value) -> str:
    text = json.dumps(value, sort_keys=True, allow_nan=False, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:24]


# ---------------------------------------------------------------------- the points folder
class _Points:
    """The ``points/`` folder of an output folder: its fixed settings and one file per finished point."""

    def __init__(self, out_dir: Path, fixed: dict):
        self.folder = out_dir / "points"
        self.fixed = fixed
        self.damaged = {}  # file name: why it did not hold its point

    def claim(self) -> None:
        """Create the folder, or refuse it when it holds the points of a sweep of other fixed settings."""
        if os.path.lexists(self.folder) and (self.folder.is_symlink() or not self.folder.is_dir()):
            raise InvalidInputError(f"out must hold a folder points/ of a sweep's points, got {str(self.folder)!r}, "
                                    "which is not a folder")
        self.folder.mkdir(parents=True, exist_ok=True)
        remove_stale(self.folder)  # once: the points are then written without a scan of the folder each
        path = self.folder / _SETTINGS_FILE
        if not os.path.lexists(path):
            if any(self._point_files()):
                raise InvalidInputError(f"out holds points without their {_SETTINGS_FILE} in {str(self.folder)!r}: "
                                        "remove the folder or use another --out")
            try:
                with atomic_write(path, exclusive=True) as handle:
                    handle.write(json.dumps({"format": POINTS_FORMAT, "fixed": self.fixed}, indent=1) + "\n")
                return
            except FileExistsError:
                pass  # a sweep started at the same time wrote it first: compared below
        try:
            stored = _json(read_regular_file(path, MAX_STATE_BYTES, f"points/{_SETTINGS_FILE}"))
            if (not isinstance(stored, dict) or stored.get("format") != POINTS_FORMAT
                    or not isinstance(stored.get("fixed"), dict)):
                raise ValueError(f"expected the fixed settings of a sweep in format {POINTS_FORMAT}")
            stored = stored["fixed"]
        except (OSError, ValueError) as exc:  # InvalidInputError too: a link, a FIFO, a device, too long
            raise InvalidInputError(f"out has a {_SETTINGS_FILE} that cannot be read in {str(self.folder)!r}: {exc}; "
                                    "remove the folder or use another --out") from None
        if stored != self.fixed:
            changes = _differences(stored, self.fixed)
            raise InvalidInputError(
                f"out {str(self.folder.parent)!r} holds the points of a sweep with other fixed settings, which would mix "
                f"with these; expected the same {', '.join(changes)}; use another --out (or remove its points/ to start "
                "over). Only the swept values and --runs may change between runs into one folder")

    def _point_files(self):
        return (p for p in self.folder.glob("*.json") if p.name != _SETTINGS_FILE)

    def read(self, key: str, values: dict, run: int, settings: ReproduceSettings) -> list | None:
        """The records of a finished point, or None if it is missing or its file does not hold it.

        A file that does not hold its point is noted in :attr:`damaged` with why, and a warning is logged.

        Raises
        ------
        InvalidInputError
            If something else than a regular file is at the point's name (a symbolic link, a FIFO, a
            device): it is neither read nor replaced.
        """
        path = self.folder / f"{key}.json"
        try:
            data = read_regular_file(path, MAX_STATE_BYTES, f"points/{path.name}")
            return _point_records(_json(data), key, values, run, settings)
        except FileNotFoundError:
            return None
        except InvalidInputError as exc:
            if not _is_regular(path):
                raise InvalidInputError(f"out must hold only the point files asmm wrote in points/: {exc}; asmm neither "
                                        "reads nor replaces it: remove it and run again") from None
            why = str(exc)  # too long, or unreadable
        except (OSError, ValueError) as exc:
            why = str(exc)
        self.damaged[path.name] = why
        _log.warning("points/%s did not hold its point (%s): computed again", path.name, why)
        return None

    def write(self, key: str, values: dict, run: int, records: list, seconds: float) -> list:
        """Write a finished point; returns its records as :meth:`read` gives them back."""
        data = {"format": POINTS_FORMAT, "key": key, "values": values, "run": run, "records": records,
                "seconds": round(seconds, 3), "asmm": __version__}
        text = json.dumps(data, indent=1, allow_nan=False)
        with atomic_write(self.folder / f"{key}.json", clean=False) as handle:
            handle.write(text + "\n")
        return json.loads(text)["records"]


def _is_regular(path: Path) -> bool:
    """Whether ``path`` is a regular file itself (not through a symbolic link)."""
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _json(data: bytes):
    """The JSON value of a state file's bytes; ValueError if there is none (nesting too deep included)."""
    try:
        return json.loads(data.decode("utf-8"))
    except RecursionError:
        raise ValueError("not JSON asmm wrote: nested too deeply") from None
    except ValueError as exc:
        raise ValueError(f"not JSON: {exc}") from None


def _point_records(data, key: str, values: dict, run: int, settings: ReproduceSettings) -> list:
    """The records of the point file ``data`` of the point ``key``, each value checked; ValueError saying what is wrong."""
    if not isinstance(data, dict):
        raise ValueError(f"expected a JSON object, got {_shown(data)}")
    for name, expected in (("format", POINTS_FORMAT), ("key", key), ("run", run), ("values", _plain(values))):
        if type(data.get(name)) is not type(expected) or data.get(name) != expected:
            raise ValueError(f"{name} must be {_shown(expected)}, got {_shown(data.get(name, _MISSING))}")
    records, sizes = data.get("records"), settings.sizes
    if not isinstance(records, list) or len(records) != len(sizes):
        raise ValueError(f"records must be a list of {len(sizes)} (one per size N), got {_shown(records)}")
    return [_record(r, n, settings) for r, n in zip(records, sizes)]


def _record(record, n: int, settings: ReproduceSettings) -> dict:
    """One record of a point file at the size ``n``, checked; ValueError saying what is wrong."""
    if not isinstance(record, dict):
        raise ValueError(f"the record of N={n} must be a JSON object, got {_shown(record)}")
    for name, expected in (("n_samples", n), ("n_targets", settings.n_targets)):
        if type(record.get(name)) is not int or record.get(name) != expected:
            raise ValueError(f"{name} of the record of N={n} must be {expected}, got {_shown(record.get(name, _MISSING))}")
    rate = _number(record, "error_rate", n, 1.0)
    time_to_target = _number(record, "mean_time_to_target", n, float(settings.loop.max_steps), optional=True)
    residual = _number(record, "mean_residual_distance", n, math.inf, optional=True)
    misses = rate * settings.n_targets
    if abs(misses - round(misses)) > 1e-6:
        raise ValueError(f"error_rate of the record of N={n} must be a share of its {settings.n_targets} targets, "
                         f"got {rate!r}")
    if (time_to_target is None) != (rate == 1.0) or (residual is None) != (rate == 0.0):
        raise ValueError(f"the record of N={n} must have a mean_time_to_target unless no target was reached, and a "
                         f"mean_residual_distance unless all were, got error_rate {rate!r} with "
                         f"{_shown(time_to_target)} and {_shown(residual)}")
    return {"n_samples": n, "n_targets": settings.n_targets, "error_rate": rate,
            "mean_time_to_target": time_to_target, "mean_residual_distance": residual}


def _number(record: dict, name: str, n: int, high: float, optional: bool = False) -> float | None:
    """``record[name]`` as a finite float from 0 to ``high`` (or None when ``optional``); ValueError otherwise."""
    value = record.get(name, _MISSING)
    if value is None and optional:
        return None
    try:
        number = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
    except OverflowError:  # an integer of hundreds of digits
        number = math.nan
    if not (math.isfinite(number) and 0.0 <= number <= high):
        expected = f"{'null or ' if optional else ''}a number " + (f"from 0 to {high:g}" if high < math.inf else ">= 0")
        raise ValueError(f"{name} of the record of N={n} must be {expected}, got {_shown(value)}")
    return number


_MISSING = object()  # a key that a file does not have


def _differences(stored: dict, current: dict, prefix: str = "") -> list:
    """The dotted names whose values differ, as ``"seed (0 there, 1 here)"``."""
    out = []
    for key in sorted(set(stored) | set(current), key=str):
        a, b = stored.get(key, _SWEPT), current.get(key, _SWEPT)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key} ({_shown(a)} there, {_shown(b)} here)")
    return out


_SWEPT = object()  # a setting that one of two sweeps varies


def _shown(value) -> str:
    """``value`` for a message: JSON, cut after 80 characters."""
    if value is _SWEPT or value is _MISSING:
        return "swept" if value is _SWEPT else "nothing"
    text = json.dumps(value)
    return text if len(text) <= 80 else text[:77] + "..."


# ---------------------------------------------------------------------- running
@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` gives.

    Attributes
    ----------
    rows : list of dict
        One per setting, run and N, in the grid's order: the swept values, then
        :data:`TABLE_COLUMNS` (``error_rate`` a fraction, ``mean_time_to_target`` in iterations or
        None when no target was reached, ``mean_residual_distance`` in metres or None when all were).
    computed, reused : int
        Points computed by this run, and read from the folder.
    damaged : list of str
        Point files that did not hold their point (edited, say): computed again.
    damaged_why : dict of str to str
        For each of them, what was wrong.
    """

    rows: list
    computed: int
    reused: int
    damaged: list
    damaged_why: dict = field(default_factory=dict)


def run_sweep(settings: SweepSettings, out_dir, workers: int = 1, progress=None, scheduler: str | None = None) -> SweepResult:
    """Compute the points of a sweep missing from ``out_dir/points`` and give the whole table.

    Parameters
    ----------
    settings : SweepSettings
    out_dir : path
        The output folder; its ``points/`` is created, or read and completed.
    workers : int
        Processes (1: this process), or the workers of ``scheduler="local"``. The results do not
        depend on it.
    progress : callable, optional
        ``progress(done, total, label)`` as the tasks of the missing points finish.
    scheduler : str, optional
        A Dask scheduler's address, or ``"local"`` (see :func:`asmm.cluster.open_scheduler`),
        opened only when some point is missing.

    Returns
    -------
    SweepResult

    Raises
    ------
    InvalidInputError
        When ``out_dir`` holds the points of a sweep of other fixed settings, a ``settings.json``
        or a point's name in ``points/`` that is not a regular file asmm can read (a symbolic link,
        a FIFO, a device), or the scheduler cannot be used.
    """
    from ..cluster import open_scheduler

    workers = check_workers(workers)
    out_dir = check_output_folder(out_dir, "out", is_sweep_output)
    store = _Points(out_dir, settings.fixed())
    store.claim()
    sizes = settings.protocol.sizes
    points = settings.points()
    found = {key: store.read(key, values, run, s) for values, run, s, key in points}
    todo = [p for p in points if found[p[3]] is None]
    if todo:
        per_point = 1 + len(size_chunks(sizes))
        with open_scheduler(scheduler, workers) as executor:
            if executor is not None:
                found.update(_drive(executor, executor.slots, todo, store, per_point, progress))
            else:
                with task_pool(min(workers, len(todo) * per_point)) as pool:
                    found.update(_drive(pool, workers, todo, store, per_point, progress))
    rows = []
    for values, run, _settings, key in points:
        for record in found[key]:
            rows.append({**values, "run": run, **{c: record[c] for c in TABLE_COLUMNS[1:]}})
    return SweepResult(rows=rows, computed=len(todo), reused=len(points) - len(todo), damaged=list(store.damaged),
                       damaged_why=dict(store.damaged))


def _drive(pool, slots: int, todo: list, store: _Points, per_point: int, progress) -> dict:
    """Run the points of ``todo``, at most ``slots`` at once, writing each as soon as it is finished.

    Few points in flight at once: a stop loses only those, and the maps waiting for their
    evaluation stay few.
    """
    queue = iter(todo)
    pending, partial, finished = {}, {}, {}
    total, done = len(todo) * per_point, 0

    def start():
        point = next(queue, None)
        if point is not None:
            _values, run, s, key = point
            partial[key] = {"began": time.perf_counter(), "records": [], "waiting": 0}
            pending[pool.submit(_task_learn, s, run, s.learning, 0)] = ("learn", point)

    for _ in range(max(1, slots)):
        start()
    while pending:
        ready, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
        for future in ready:
            kind, point = pending.pop(future)
            values, run, s, key = point
            value = future.result()
            done += 1
            state = partial[key]
            if kind == "learn":
                for chunk in size_chunks(s.sizes):
                    pending[pool.submit(_task_eval_asmm, s, run, value, chunk)] = ("eval", point)
                    state["waiting"] += 1
                label = "learned"
            else:
                state["records"].extend(value)
                state["waiting"] -= 1
                label = "evaluated"
                if not state["waiting"]:
                    del partial[key]
                    records = [{c: r[c] for c in ("n_samples", "n_targets", *TABLE_COLUMNS[2:])}
                               for r in sorted(state["records"], key=lambda r: r["n_samples"])]
                    finished[key] = store.write(key, values, run, records, time.perf_counter() - state["began"])
                    label = "finished"
                    start()
            if progress is not None:
                progress(done, total, f"{label} {SweepSettings.describe(values)}, run {run}")
    return finished


# ---------------------------------------------------------------------- writing
#: The files :func:`sweep` writes at the top of its folder.
SWEEP_FILES = frozenset({"sweep.csv", "sweep.parquet", "sweep.json"})


def is_sweep_output(name: str) -> bool:
    """Whether a file name is one :func:`sweep` writes at the top of its folder (not ``points/``)."""
    return name in SWEEP_FILES or (name.startswith("sweep_error_rate") and name.endswith(".png"))


def sweep(settings: SweepSettings, out_dir, workers: int = 1, progress=None, command: str = "asmm sweep",
          scheduler: str | None = None) -> list[Path]:
    """Run a sweep (resuming what ``out_dir`` holds) and write its table, figures and ``sweep.json``.

    Parameters
    ----------
    settings : SweepSettings
    out_dir : path
        The output folder; created if missing.  See the module's notes on resuming.
    workers : int
        Processes to use (or the workers of ``scheduler="local"``); the results do not depend on it.
    progress : callable, optional
        ``progress(done, total, label)``.
    command : str
        The command line, written into ``sweep.json``.
    scheduler : str, optional
        A Dask scheduler's address or ``"local"``; by default a process pool.

    Returns
    -------
    list of Path
        ``sweep.csv``, ``sweep.parquet`` (when pyarrow is installed), the figures and ``sweep.json``.
    """
    from .sweep_figures import write_sweep_figures

    started = time.perf_counter()
    result = run_sweep(settings, out_dir, workers=workers, progress=progress, scheduler=scheduler)
    columns = [*settings.grid, *TABLE_COLUMNS]
    with fresh_folder(out_dir, is_sweep_output, "out") as work:
        written = [_write_csv(result.rows, columns, work / "sweep.csv")]
        parquet = _write_parquet(result.rows, columns, settings.grid, work / "sweep.parquet")
        written += [parquet] if parquet else []
        figures, skipped = write_sweep_figures(result.rows, settings, work)
        written += figures
        meta = {
            "command": command,
            "grid": _plain({k: list(v) for k, v in settings.grid.items()}),
            "runs": settings.protocol.runs,
            "fixed": settings.fixed(),
            "points": settings.n_points,
            "computed": result.computed,
            "reused": result.reused,
            "damaged_points_recomputed": result.damaged,
            "damaged_points_why": result.damaged_why,
            "figures_skipped": skipped,
            "seconds": round(time.perf_counter() - started, 1),
            "scheduler": scheduler or f"process pool of {workers}",
            "versions": _versions(),
            "files": [p.name for p in written],
        }
        path = work / "sweep.json"
        with atomic_write(path) as handle:
            handle.write(json.dumps(meta, indent=1, allow_nan=False) + "\n")
        written.append(path)
    return [Path(out_dir) / p.name for p in written]


def _cell(value) -> str:
    if value is None:
        return ""
    return _label(value)


def _write_csv(rows: list, columns: list, path: Path) -> Path:
    import csv

    with atomic_write(path) as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(columns)
        for row in rows:
            writer.writerow([_cell(row[c]) for c in columns])
    return path


def _write_parquet(rows: list, columns: list, grid: dict, path: Path) -> Path | None:
    """``sweep.parquet`` with typed columns, or None without pyarrow."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    data = {}
    for c in columns:
        values = [row[c] for row in rows]
        kinds = {type(v) for v in grid.get(c, ())}
        if c in grid and (len(kinds) > 1 or tuple in kinds):  # a tolerance in metres and in %, joint factors
            values = [_label(v) for v in values]
        data[c] = values
    table = pa.table(data)
    with atomic_write(path, "wb") as handle:
        pq.write_table(table, handle)
    return path

