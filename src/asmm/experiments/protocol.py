"""The protocol of paper section 6.3, regenerated (figures 6 to 9).

The chain is the paper's human arm, or any URDF robot (``urdf``, ``tip``, ``base``).
For each of ``runs`` learning runs, an ASMM map of the chain is grown to the
largest size of the sweep; since the memory only grows, its first ``N``
samples are the map learned up to ``N``, so one run serves every size.  Each
run draws ``n_targets`` random targets (end points of random configurations,
so every target is reachable) and initial configurations; the ASMM loop with
the map cut at each ``N``, and GSMM with the true gradient, reach for the
same targets from the same starts.  A target is reached when the end point
comes within ``loop.tolerance`` metres.

Work is split into independent tasks (:mod:`~asmm.experiments.tasks`: learning
runs, evaluations, the W sweep, the successive-target trials) whose random
streams are derived from the seed alone, so results are identical whether they
run in one process, in ``workers`` processes or on a Dask cluster
(:mod:`asmm.parallel`).
"""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass, replace

from ..chain_source import ChainSource
from ..control import LearningSettings, LoopParameters
from ..control.parametric import LEARNERS
from ..control.settings import MAX_SAMPLES
from ..errors import InvalidInputError
from ..fields import int_list, setting
from ..parallel import Task, check_workers, open_executor, run_tasks
from ..validation import check_int
from .tasks import task_eval_asmm, task_eval_gsmm, task_eval_sweep, task_fig9, task_learn, versions

__all__ = ["ReproduceSettings", "QUICK", "run_protocol", "ProtocolResult", "useful_workers", "size_chunks", "MAX_RUNS",
           "MAX_TARGETS"]

#: Most learning runs and targets per run of a protocol.
MAX_RUNS, MAX_TARGETS = 1000, 100_000

DEFAULT_SIZES = (1000, 2000, 3000, 5000, 7000, 9000, 12000, 15000, 20000, 30000, 40000, 50000, 60000, 70000, 80000, 85000)


@dataclass(frozen=True)
class ReproduceSettings:
    """Every parameter of the protocol; written into ``results.json``.

    Parameters
    ----------
    runs : int
        Learning runs (paper: 5).
    n_targets : int
        Random targets and initial conditions per run (paper: 250).
    sizes : tuple of int
        Numbers of learning samples N evaluated, ascending (paper: 1,000 to 85,000).
    seed : int
        Seed of every random stream.
    height : float, optional
        Body height of the arm preset [m]; :data:`~asmm.character.arm.REFERENCE_HEIGHT` by
        default, and refused with ``urdf``.
    urdf : str, optional
        A URDF file: the protocol runs on this robot instead of the human arm.
    tip : str, optional
        With ``urdf`` (and required by it): the link whose origin is the end point.
    base : str, optional
        With ``urdf``: the link the chain starts from (the robot's root link by default).
        The four are checked and the chain loaded by :class:`~asmm.chain_source.ChainSource`.
    learning : LearningSettings, optional
        Learning settings; ``n_samples`` is set to ``max(sizes)``.  By default the chain's
        (:meth:`~asmm.chain_source.ChainSource.defaults`): the paper's for the arm, and
        :data:`~asmm.control.settings.ROBOT_LEARNING` for a URDF robot.
    loop : LoopParameters, optional
        The sensory-motor loop shared by ASMM and GSMM.  By default the chain's: the paper's (a
        tolerance of 0.05 m) for the arm, and :data:`~asmm.control.settings.ROBOT_LOOP` (5 % of
        the chain's workspace radius, joint-limit avoidance) for a URDF robot.
    w_sweep : tuple of float
        Weights of ``da`` in ``W`` for the sensitivity table.
    w_sweep_samples : int
        Map size N learned for each weight of the sweep (run 0's targets).
    fig9_tries : int
        Seeded tries of three successive targets for figure 9.
    learner : "grnn" or "mlp"
        ``"mlp"`` adds the parametric baseline of section 5.1: at every N a perceptron
        (:mod:`asmm.control.parametric`) trained on the same N samples as the GRNN drives the
        same loop to the same targets (records of controller ``"mlp"``, with ``train_seconds``;
        the ASMM records then carry the GRNN's ``insert_seconds``).
    """

    runs: int = setting(5, help="learning runs", flag="--runs")
    n_targets: int = setting(250, help="targets per run", flag="--targets")
    sizes: tuple = setting(DEFAULT_SIZES, help="comma-separated N values", flag="--sizes", parse=int_list,
                           shown=lambda sizes: f"{len(sizes)} sizes, {sizes[0]} to {sizes[-1]}")
    seed: int = setting(0, help="random seed", flag="--seed")
    # the chain's source (checked and loaded by ChainSource), kept flat in results.json
    height: float | None = None
    urdf: str | None = None
    tip: str | None = None
    base: str | None = None
    learning: LearningSettings | None = None
    loop: LoopParameters | None = None
    w_sweep: tuple = setting((0.005, 0.05, 0.5, 2.0, 8.0), help="weights of da in W of the sensitivity table")
    w_sweep_samples: int = setting(20000, help="map size N learned for each weight of the sensitivity table")
    fig9_tries: int = setting(100, help="seeded tries of three successive targets for figure 9")
    learner: str = setting("grnn", help="grnn, the paper's learner, or mlp: also a perceptron trained on the same "
                                        "samples at every N, side by side in the report and figure 6 (section 5.1)",
                           flag="--learner", choices=LEARNERS)

    def __post_init__(self):
        if self.learner not in LEARNERS:
            raise InvalidInputError(f"learner must be one of {LEARNERS}, got {self.learner!r}")
        self._resolve_chain()
        check_int(self.runs, "runs", minimum=1, maximum=MAX_RUNS, reason="200 times the paper's 5 runs")
        check_int(self.n_targets, "n_targets", minimum=1, maximum=MAX_TARGETS, reason="400 times the paper's 250 targets")
        check_int(self.seed, "seed", minimum=0)
        check_int(self.fig9_tries, "fig9_tries", minimum=0)
        sizes = tuple(self.sizes)
        if not sizes:
            raise InvalidInputError("sizes must list at least one number of samples, got none")
        for n in sizes:
            check_int(n, "sizes", minimum=1, maximum=MAX_SAMPLES,
                      reason="20 times the paper's largest map; the learning's time and memory grow with it")
        if list(sizes) != sorted(set(sizes)):
            raise InvalidInputError(f"sizes must be distinct and ascending, got {list(sizes)}")
        if sizes[0] < self.learning.n_neighbors:
            raise InvalidInputError(
                f"sizes must be >= n_neighbors={self.learning.n_neighbors}, got {sizes[0]}"
            )
        object.__setattr__(self, "sizes", sizes)
        object.__setattr__(self, "w_sweep", tuple(float(w) for w in self.w_sweep))
        if self.learning.n_samples != sizes[-1]:
            object.__setattr__(self, "learning", replace(self.learning, n_samples=sizes[-1]))
        check_int(self.w_sweep_samples, "w_sweep_samples", minimum=self.learning.n_neighbors)

    @property
    def source(self) -> ChainSource:
        """The chain's source, :class:`~asmm.chain_source.ChainSource` of ``urdf``, ``tip``, ``base`` and ``height``."""
        return ChainSource(urdf=self.urdf, tip=self.tip, base=self.base, height=self.height)

    def _resolve_chain(self):
        """Check the chain's source and fill in the defaults that depend on it."""
        source = self.source  # checked there
        object.__setattr__(self, "urdf", source.urdf)
        object.__setattr__(self, "height", source.arm_height)
        learning, loop = source.defaults()
        if self.learning is None:
            object.__setattr__(self, "learning", learning)
        if self.loop is None:
            object.__setattr__(self, "loop", loop)
        for name, kind in (("learning", LearningSettings), ("loop", LoopParameters)):
            if not isinstance(getattr(self, name), kind):
                raise InvalidInputError(f"{name} must be a {kind.__name__}, got {getattr(self, name)!r}")
        self.chain()  # a bad file or link is refused here, not in a worker

    def chain(self):
        """The chain the protocol drives: the URDF robot, or the human arm preset.

        Loaded once per process (every task of a run asks for it).

        Returns
        -------
        KinematicChain
        """
        return _load_chain(self.source)

    def as_dict(self) -> dict:
        return asdict(self)


@functools.lru_cache(maxsize=8)
def _load_chain(source: ChainSource):
    return source.load()


#: The reduced protocol of ``asmm reproduce --quick`` (a smoke test, seconds).
QUICK = dict(runs=2, n_targets=40, sizes=(500, 1000, 2000), w_sweep=(0.005, 2.0), w_sweep_samples=1000, fig9_tries=10)


# ---------------------------------------------------------------------- driver
@dataclass(frozen=True)
class ProtocolResult:
    """What :func:`run_protocol` measured.

    Attributes
    ----------
    settings : dict
        Every parameter, the seed and the versions.
    records : list of dict
        One per (controller, n_samples, run), with the keys of ``results.json``.
    w_sweep : list of dict
        Error rate against the weight of ``da`` in ``W``.
    fig9 : dict or None
        The successive-target experiment.
    chain : dict or None
        The chain driven: ``name``, ``n_dof``, ``joint_names``, ``reach``, its workspace radius [m]
        (:meth:`~asmm.kinematics.base.ChainBase.workspace_radius`), and the ``tolerance`` in metres
        it was given.
    """

    settings: dict
    records: list
    w_sweep: list
    fig9: dict | None
    chain: dict | None = None

    def to_json(self) -> dict:
        return {"settings": self.settings, "chain": self.chain, "records": self.records, "w_sweep": self.w_sweep,
                "fig9": self.fig9}


def run_protocol(settings: ReproduceSettings, workers: int = 1, progress=None, executor=None) -> ProtocolResult:
    """Run the whole protocol.

    Parameters
    ----------
    settings : ReproduceSettings
    workers : int
        Processes to run tasks in (1: this process). The results do not depend on it.
    progress : callable, optional
        Called as ``progress(done, total, label)`` as tasks finish.
    executor : object, optional
        Runs the tasks instead of a pool of ``workers`` processes: an executor of
        :mod:`asmm.parallel` (``submit(fn, *args)`` returning a :class:`concurrent.futures.Future`),
        such as a Dask cluster's (:class:`asmm.parallel.cluster.DaskExecutor`). Its owner ends it;
        the results do not depend on it.

    Returns
    -------
    ProtocolResult
    """
    workers = check_workers(workers)
    if not isinstance(settings, ReproduceSettings):
        raise InvalidInputError(f"settings must be a ReproduceSettings, got {settings!r}")
    s = settings
    chunks = size_chunks(s.sizes)
    records, sweep_rows, fig9_box = [], [], [None]

    def on_result(task, value):
        """Collect a result; a learned map gives its evaluations."""
        kind, key = task.key
        if kind == "learn":
            more = [Task(task_eval_asmm, (s, key, value, chunk), f"evaluated asmm run {key}", ("asmm", key))
                    for chunk in chunks]
            if key == 0 and s.fig9_tries:
                more.append(Task(task_fig9, (s, value), "successive targets", ("fig9", 0)))
            return more
        if kind == "learn_sweep":
            return [Task(task_eval_sweep, (s, key, value), f"evaluated W sweep {key:g}", ("sweep", key))]
        if kind in ("asmm", "gsmm"):
            records.extend(value)
        elif kind == "sweep":
            sweep_rows.append(value)
        else:
            fig9_box[0] = value
        return None

    first = []
    for run in range(s.runs):
        first.append(Task(task_learn, (s, run, s.learning, 0), f"learned run {run}", ("learn", run)))
        first.append(Task(task_eval_gsmm, (s, run), f"evaluated gsmm run {run}", ("gsmm", run)))
    for i, w in enumerate(s.w_sweep):
        learning = replace(s.learning, n_samples=s.w_sweep_samples, direction_weight=w)
        first.append(Task(task_learn, (s, i, learning, 3), f"learned W sweep {w:g}", ("learn_sweep", w)))
    total = useful_workers(s)  # one tick per task
    if executor is not None:
        run_tasks(executor, first, on_result, progress=progress, total=total)
    else:
        with open_executor(workers, tasks=total) as pool:  # no more processes than tasks: more would only wait
            run_tasks(pool, first, on_result, progress=progress, total=total)
    fig9 = fig9_box[0]
    records.sort(key=lambda r: (r["controller"], r["n_samples"], r["run"]))
    sweep_rows.sort(key=lambda r: r["direction_weight"])
    meta = s.as_dict()
    meta["versions"] = versions()
    return ProtocolResult(settings=meta, records=records, w_sweep=sweep_rows, fig9=fig9, chain=_describe(s))


def size_chunks(sizes) -> list:
    """A run's ASMM evaluations as tasks: two of alternate ``sizes`` (one for a single size), so that the workers stay busy."""
    return [sizes[0::2], sizes[1::2]] if len(sizes) > 1 else [sizes]


def useful_workers(settings: ReproduceSettings) -> int:
    """The number of tasks of the protocol of ``settings``: more workers than that would only wait."""
    s = settings
    return s.runs * (2 + len(size_chunks(s.sizes))) + 2 * len(s.w_sweep) + (1 if s.fig9_tries else 0)


def _describe(settings: ReproduceSettings) -> dict:
    """What the report says of the chain: its name, joints, workspace radius (``reach``) [m] and tolerance [m]."""
    chain = settings.chain()
    radius = chain.workspace_radius()
    return {
        "name": chain.name,
        "n_dof": int(chain.n_dof),
        "joint_names": list(chain.joint_names),
        "reach": radius,
        "tolerance": float(settings.loop.resolved(radius).tolerance),
    }
