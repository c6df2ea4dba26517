"""A grid of learning and loop settings x runs, each point the protocol's ASMM evaluation (``asmm sweep``).

A *setting* is one combination of the swept values; a *point* is a setting and a run.  Each point
learns a map with the protocol's own task (:func:`~asmm.experiments.tasks.task_learn`, the
random stream of that run) and evaluates it at every size N with the protocol's evaluation
(:func:`~asmm.experiments.tasks.task_eval_asmm`: the run's targets and starts, the same for
every setting), so a point whose settings are the protocol's gives exactly the records of
``asmm reproduce`` for that run.  The swept parameters are those of
:mod:`~asmm.experiments.sweep_params`.

Resuming
--------
Each finished point is written at once, as one small JSON file ``points/<key>.json`` of the
output folder (atomically: written beside, then renamed; :mod:`~asmm.experiments.sweep_points`),
named by a digest of everything that determines it.  A run stopped at any moment (Ctrl-C, SIGTERM, a crash, SIGKILL) loses at most the
points in flight; run again, it reads the points already there and computes only the missing ones.
``points/settings.json``, written before the first point, holds the settings that do not vary
over the grid: a run whose fixed settings differ (targets, sizes, seed, chain, the values of the
settings not swept, the swept names, the asmm version) is refused, so a folder never mixes two
sweeps.  Adding values to the grid or runs to the sweep is allowed: the points already computed are
kept.

The files of ``points/`` are read back as regular files of at most
:data:`~asmm.experiments.sweep_points.MAX_STATE_BYTES` bytes,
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

import hashlib
import itertools
import json
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from .. import __version__
from ..errors import InvalidInputError
from ..fileio import atomic_write, check_output_folder, fresh_folder, read_regular_file
from ..parallel import Task, check_workers, open_executor, run_tasks
from .protocol import ReproduceSettings, size_chunks
from .sweep_params import check_name, normal_value, value_label, with_values
from .sweep_points import MAX_STATE_BYTES, PointStore, plain
from .tasks import RESIDENT_TASKS, task_eval_asmm, task_learn, versions

__all__ = [
    "MAX_SWEEP_POINTS",
    "MAX_SWEEP_SIZES",
    "SWEEP_FILES",
    "TABLE_COLUMNS",
    "SweepCost",
    "SweepResult",
    "SweepSettings",
    "is_sweep_output",
    "read_summary",
    "run_sweep",
    "sweep",
    "sweep_cost",
]

#: Most points (settings x runs) of a sweep.
MAX_SWEEP_POINTS = 1_000
_POINTS_WHY = ("each point learns a map of the largest N and evaluates it at every N, a minute or more at the paper's "
               "sizes: more is days of computing; run a part of the grid at a time into the same --out, whose points are "
               "kept")
#: Most sizes N of a sweep (the paper's protocol has 16).
MAX_SWEEP_SIZES = 100
#: The columns of ``sweep.csv`` after one per swept parameter.
TABLE_COLUMNS = ("run", "n_samples", "error_rate", "mean_time_to_target", "mean_residual_distance")


# ---------------------------------------------------------------------- the settings
@dataclass(frozen=True)
class SweepSettings:
    """A grid of settings x runs of the protocol's ASMM evaluation.

    Parameters
    ----------
    grid : dict of str to sequence
        The swept parameters (see :func:`~asmm.experiments.sweep_params.sweepable`) and their values, in order: the table has a
        column per parameter, and the figures draw the first two.
    protocol : ReproduceSettings
        Everything else: ``runs``, ``n_targets``, ``sizes``, ``seed``, the chain, and the learning
        and loop settings whose swept fields the grid replaces.  Its W sweep, figure 9 and learner
        are not used.

    Raises
    ------
    InvalidInputError
        For an unknown parameter, no values, a value given twice, a value (or a combination) its
        settings refuse, a value outside its range (see :func:`~asmm.experiments.sweep_params.sweepable`; each bounded so that a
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
            name = check_name(name)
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
                v = normal_value(name, v, protocol)
                if v in seen:
                    raise InvalidInputError(f"param {name} must have distinct values, got {value_label(v)} twice")
                seen.add(v)
                normal.append(v)
            grid[name] = tuple(normal)
        object.__setattr__(self, "grid", grid)
        for values in self.settings():  # every combination checked by the settings before any work
            try:
                with_values(protocol, values)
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
        return ", ".join(f"{k}={value_label(v)}" for k, v in values.items())

    def points(self) -> list:
        """Every point: ``(values, run, protocol settings, key)``, in the table's order."""
        out = []
        for values in self.settings():
            settings = with_values(self.protocol, values)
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
        return plain({"swept": list(self.grid), **s, "asmm": __version__})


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

    The command asks for ``--yes`` when it is large (:data:`~asmm.estimates.BIG_SWEEP_SAMPLES`,
    :data:`~asmm.estimates.BIG_SWEEP_REACHES`), as it does for a large map.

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


def _digest(value) -> str:
    text = json.dumps(value, sort_keys=True, allow_nan=False, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:24]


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


def run_sweep(settings: SweepSettings, out_dir, workers: int = 1, progress=None,
              dask_address: str | None = None) -> SweepResult:
    """Compute the points of a sweep missing from ``out_dir/points`` and give the whole table.

    Parameters
    ----------
    settings : SweepSettings
    out_dir : path
        The output folder; its ``points/`` is created, or read and completed.
    workers : int
        Processes (1: this process), or the workers of ``dask_address="local"``. The results do
        not depend on it.
    progress : callable, optional
        ``progress(done, total, label)`` as the tasks of the missing points finish.
    dask_address : str, optional
        A Dask scheduler's address, or ``"local"`` (see :func:`asmm.parallel.cluster.open_cluster`),
        opened only when some point is missing.

    Returns
    -------
    SweepResult

    Raises
    ------
    InvalidInputError
        When ``out_dir`` holds the points of a sweep of other fixed settings, a ``settings.json``
        or a point's name in ``points/`` that is not a regular file asmm can read (a symbolic link,
        a FIFO, a device), or the Dask cluster cannot be used.
    """
    if not isinstance(settings, SweepSettings):
        raise InvalidInputError(f"settings must be a SweepSettings, got {settings!r}")
    workers = check_workers(workers)
    out_dir = check_output_folder(out_dir, "out", is_sweep_output)
    store = PointStore(out_dir, settings.fixed())
    store.claim()
    points = settings.points()
    found = {key: store.read(key, values, run, s) for values, run, s, key in points}
    todo = [p for p in points if found[p[3]] is None]
    if todo:
        per_point = 1 + len(size_chunks(settings.protocol.sizes))
        total = len(todo) * per_point
        with open_executor(workers, dask_address, resident=RESIDENT_TASKS, tasks=total) as executor:
            found.update(_compute(executor, todo, store, total, progress))
    rows = []
    for values, run, _settings, key in points:
        for record in found[key]:
            rows.append({**values, "run": run, **{c: record[c] for c in TABLE_COLUMNS[1:]}})
    return SweepResult(rows=rows, computed=len(todo), reused=len(points) - len(todo), damaged=list(store.damaged),
                       damaged_why=dict(store.damaged))


def _compute(executor, todo: list, store: PointStore, total: int, progress) -> dict:
    """Run the points of ``todo``, as many at once as ``executor`` has slots, writing each as soon as it is finished.

    Few points in flight at once: a stop loses only those, and the maps waiting for their
    evaluation stay few.
    """
    queue = iter(todo)
    partial, finished = {}, {}

    def start() -> list:
        """The learning of the next point of the queue (none when it is empty)."""
        point = next(queue, None)
        if point is None:
            return []
        values, run, s, key = point
        partial[key] = {"began": time.perf_counter(), "records": [], "waiting": 0}
        return [Task(task_learn, (s, run, s.learning, 0), f"learned {SweepSettings.describe(values)}, run {run}",
                     ("learn", point))]

    def on_result(task, value) -> list:
        kind, point = task.key
        values, run, s, key = point
        state = partial[key]
        if kind == "learn":  # a map learned: its evaluations
            chunks = size_chunks(s.sizes)
            state["waiting"] += len(chunks)
            label = f"evaluated {SweepSettings.describe(values)}, run {run}"
            return [Task(task_eval_asmm, (s, run, value, chunk), label, ("eval", point)) for chunk in chunks]
        state["records"].extend(value)
        state["waiting"] -= 1
        if state["waiting"]:
            return []
        del partial[key]
        records = [{c: r[c] for c in ("n_samples", "n_targets", *TABLE_COLUMNS[2:])}
                   for r in sorted(state["records"], key=lambda r: r["n_samples"])]
        finished[key] = store.write(key, values, run, records, time.perf_counter() - state["began"])
        return start()

    first = [task for _ in range(max(1, executor.slots)) for task in start()]
    run_tasks(executor, first, on_result, progress=progress, total=total)
    return finished


# ---------------------------------------------------------------------- writing
#: The files :func:`sweep` writes at the top of its folder.
SWEEP_FILES = frozenset({"sweep.csv", "sweep.parquet", "sweep.json"})


def is_sweep_output(name: str) -> bool:
    """Whether a file name is one :func:`sweep` writes at the top of its folder (not ``points/``)."""
    return name in SWEEP_FILES or (name.startswith("sweep_error_rate") and name.endswith(".png"))


def sweep(settings: SweepSettings, out_dir, workers: int = 1, progress=None, command: str = "asmm sweep",
          dask_address: str | None = None) -> list[Path]:
    """Run a sweep (resuming what ``out_dir`` holds) and write its table, figures and ``sweep.json``.

    Parameters
    ----------
    settings : SweepSettings
    out_dir : path
        The output folder; created if missing.  See the module's notes on resuming.
    workers : int
        Processes to use (or the workers of ``dask_address="local"``); the results do not depend on it.
    progress : callable, optional
        ``progress(done, total, label)``.
    command : str
        The command line, written into ``sweep.json``.
    dask_address : str, optional
        A Dask scheduler's address or ``"local"``; by default a process pool.

    Returns
    -------
    list of Path
        ``sweep.csv``, ``sweep.parquet`` (when pyarrow is installed), the figures and ``sweep.json``.
    """
    from .sweep_figures import write_sweep_figures

    started = time.perf_counter()
    result = run_sweep(settings, out_dir, workers=workers, progress=progress, dask_address=dask_address)
    columns = [*settings.grid, *TABLE_COLUMNS]
    with fresh_folder(out_dir, is_sweep_output, "out") as work:
        written = [_write_csv(result.rows, columns, work / "sweep.csv")]
        parquet = _write_parquet(result.rows, columns, settings.grid, work / "sweep.parquet")
        written += [parquet] if parquet else []
        figures, skipped = write_sweep_figures(result.rows, settings, work)
        written += figures
        meta = {
            "command": command,
            "grid": plain({k: list(v) for k, v in settings.grid.items()}),
            "runs": settings.protocol.runs,
            "fixed": settings.fixed(),
            "points": settings.n_points,
            "computed": result.computed,
            "reused": result.reused,
            "damaged_points_recomputed": result.damaged,
            "damaged_points_why": result.damaged_why,
            "figures_skipped": skipped,
            "seconds": round(time.perf_counter() - started, 1),
            "executor": _executor_name(workers, dask_address),
            "versions": versions(),
            "files": [p.name for p in written],
        }
        path = work / "sweep.json"
        with atomic_write(path) as handle:
            handle.write(json.dumps(meta, indent=1, allow_nan=False) + "\n")
        written.append(path)
    return [Path(out_dir) / p.name for p in written]


def _executor_name(workers: int, dask_address: str | None) -> str:
    """Where the tasks ran, for ``sweep.json``."""
    if dask_address is None:
        return f"process pool of {workers}"
    if dask_address == "local":
        return f"local Dask cluster of {workers} worker{'s' if workers != 1 else ''}"
    return f"Dask cluster at {dask_address}"


def read_summary(out_dir) -> dict:
    """The ``sweep.json`` that :func:`sweep` wrote into ``out_dir``: its points computed, reused and damaged.

    Parameters
    ----------
    out_dir : path
        The output folder of a sweep.

    Returns
    -------
    dict
        The keys of ``sweep.json``: ``points``, ``computed``, ``reused``,
        ``damaged_points_recomputed`` (file names), ``damaged_points_why`` (file name: why),
        ``figures_skipped``, ...

    Raises
    ------
    InvalidInputError
        When ``sweep.json`` is not a regular file of at most ``MAX_STATE_BYTES`` bytes (a symbolic
        link, a FIFO) or does not hold a JSON object.
    FileNotFoundError
        When there is no ``sweep.json``.
    """
    data = read_regular_file(Path(out_dir) / "sweep.json", MAX_STATE_BYTES, "sweep.json")
    try:
        summary = json.loads(data.decode("utf-8"))
    except (ValueError, RecursionError) as exc:  # UnicodeDecodeError is a ValueError
        raise InvalidInputError(f"sweep.json must hold the JSON a sweep wrote, got text that is not JSON: {exc}") from None
    if not isinstance(summary, dict):
        raise InvalidInputError(f"sweep.json must hold a JSON object, got {type(summary).__name__}")
    return summary


def _cell(value) -> str:
    if value is None:
        return ""
    return value_label(value)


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
            values = [value_label(v) for v in values]
        data[c] = values
    table = pa.table(data)
    with atomic_write(path, "wb") as handle:
        pq.write_table(table, handle)
    return path

