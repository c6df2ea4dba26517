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
import math
import time
from dataclasses import dataclass, fields, replace
from pathlib import Path

from .. import __version__
from ..control import LearningSettings, LoopParameters
from ..errors import InvalidInputError
from ..fileio import atomic_write, check_output_folder, fresh_folder, remove_stale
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
    "MAX_SWEEP_POINTS",
    "SWEEP_FILES",
    "TABLE_COLUMNS",
    "SweepResult",
    "SweepSettings",
    "is_sweep_output",
    "parse_grid",
    "parse_param",
    "run_sweep",
    "sweep",
    "sweepable",
]

#: Most points (settings x runs) of a sweep.
MAX_SWEEP_POINTS = 100_000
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
    :class:`~asmm.control.settings.LoopParameters`.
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
    return getattr(group, name)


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
        settings refuse, a learner other than the GRNN, or more than :data:`MAX_SWEEP_POINTS` points.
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
            raise InvalidInputError(f"grid must have at most {MAX_SWEEP_POINTS:,} points (settings x runs; each one a "
                                    f"learning and its evaluation), got {n_settings:,} settings x {protocol.runs} runs = "
                                    f"{n_points:,}")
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
        self.damaged = []  # files that did not hold their point

    def claim(self) -> None:
        """Create the folder, or refuse it when it holds the points of a sweep of other fixed settings."""
        if self.folder.exists() and (self.folder.is_symlink() or not self.folder.is_dir()):
            raise InvalidInputError(f"out must hold a folder points/ of a sweep's points, got {str(self.folder)!r}, "
                                    "which is not a folder")
        self.folder.mkdir(parents=True, exist_ok=True)
        remove_stale(self.folder)  # once: the points are then written without a scan of the folder each
        path = self.folder / _SETTINGS_FILE
        if not path.exists():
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
            stored = json.loads(path.read_text(encoding="utf-8"))
            if stored["format"] != POINTS_FORMAT:
                raise ValueError("another format")
            stored = stored["fixed"]
        except (OSError, ValueError, KeyError, TypeError):
            raise InvalidInputError(f"out has a {_SETTINGS_FILE} that cannot be read in {str(self.folder)!r}: "
                                    "remove the folder or use another --out") from None
        if stored != self.fixed:
            changes = _differences(stored, self.fixed)
            raise InvalidInputError(
                f"out {str(self.folder.parent)!r} holds the points of a sweep with other fixed settings, which would mix "
                f"with these; expected the same {', '.join(changes)}; use another --out (or remove its points/ to start "
                "over). Only the swept values and --runs may change between runs into one folder")

    def _point_files(self):
        return (p for p in self.folder.glob("*.json") if p.name != _SETTINGS_FILE)

    def read(self, key: str, values: dict, run: int, sizes) -> list | None:
        """The records of a finished point, or None if it is missing or its file does not hold it."""
        path = self.folder / f"{key}.json"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            records = data["records"]
            ok = (data["format"] == POINTS_FORMAT and data["key"] == key and data["run"] == run
                  and data["values"] == _plain(values)
                  and [r["n_samples"] for r in records] == list(sizes))
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            self.damaged.append(path.name)
            return None
        return records

    def write(self, key: str, values: dict, run: int, records: list, seconds: float) -> list:
        """Write a finished point; returns its records as :meth:`read` gives them back."""
        data = {"format": POINTS_FORMAT, "key": key, "values": values, "run": run, "records": records,
                "seconds": round(seconds, 3), "asmm": __version__}
        text = json.dumps(data, indent=1, allow_nan=False)
        with atomic_write(self.folder / f"{key}.json", clean=False) as handle:
            handle.write(text + "\n")
        return json.loads(text)["records"]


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
    return "swept" if value is _SWEPT else json.dumps(value)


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
    """

    rows: list
    computed: int
    reused: int
    damaged: list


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
        When ``out_dir`` holds the points of a sweep of other fixed settings, or the scheduler
        cannot be used.
    """
    from ..cluster import open_scheduler

    workers = check_workers(workers)
    out_dir = check_output_folder(out_dir, "out", is_sweep_output)
    store = _Points(out_dir, settings.fixed())
    store.claim()
    sizes = settings.protocol.sizes
    points = settings.points()
    found = {key: store.read(key, values, run, sizes) for values, run, _, key in points}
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
    return SweepResult(rows=rows, computed=len(todo), reused=len(points) - len(todo), damaged=list(store.damaged))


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

