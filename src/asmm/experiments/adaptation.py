"""Adaptation to a change of the body: plasticity, measured the way motor-control research does.

A map of the 7-DOF arm is learned on the normal arm (ASMM, paper section 5);
then the body changes (:mod:`asmm.character.changes`: a 30 deg visuomotor
rotation, a longer forearm, a tool, a stiff elbow) and, as in the
visuomotor-rotation paradigm of Krakauer et al. (J. Neurosci. 20(23), 2000),
a sequence of centre-out reaches follows: ``before`` the change, ``after``
it, and a ``washout`` with the change removed.  Each reach starts from rest
near one posture (the centre, jittered a little) towards a target at a fixed
distance in one of eight horizontal directions, taken in a shuffled order
in every cycle of eight.

Four controllers reach for the same targets from the same starts:

* ``asmm-online``: ASMM learning online (:mod:`asmm.control.online`), one
  memory carried through the three phases;
* ``asmm-frozen``: ASMM with the map of the normal arm, never changed;
* ``gsmm-nominal``: GSMM with the Jacobian of the normal arm and the error
  the sensors see (:class:`~asmm.control.direction.InternalModelGradient`);
* ``asmm-relearned``: a map learned from scratch, with as many samples, on
  the body in effect (the changed one after the change, the normal one
  before and in the washout, where it is the frozen map): the upper bound.

Per reach: whether it reached, the time to target [s], the initial-direction
error (the angle between the direction to the target and the sensed hand's
displacement over the first ``initial_window`` seconds) [deg], and the path
length over the straight distance to the target.

With ``learner="mlp"`` the three learned controllers use a perceptron
(:mod:`asmm.control.parametric`) trained on exactly the samples of the GRNN
maps, the online one trained further on the stream of samples the online
GRNN memory stores.

Tasks are (change, run) pairs whose random streams come from the seed alone,
each run with one BLAS thread: results are identical in one process or in
``workers`` processes (:mod:`asmm.parallel`).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from threadpoolctl import threadpool_limits

from ..character.arm import human_arm
from ..character.changes import BODY_CHANGES, changed_arm
from ..control import ASMM, LearningSettings, LoopParameters, OnlineLearning, SensoryMotorLoop, learn_asmm_map
from ..control.direction import InternalModelGradient
from ..control.online import OnlineDirection
from ..control.parametric import LEARNERS, OnlineMLP, fit_mlp
from ..errors import InvalidInputError
from ..fields import setting
from ..parallel import Task, check_workers, open_executor, run_tasks
from ..validation import check_int, check_positive
from .protocol import MAX_RUNS
from .tasks import versions

__all__ = ["AdaptSettings", "ADAPT_QUICK", "CONTROLLERS", "PHASES", "RECORD_KEYS", "run_adaptation", "reach_metrics", "signed_direction_deg"]

#: The controllers compared, in the order of the records.
CONTROLLERS = ("asmm-online", "asmm-frozen", "gsmm-nominal", "asmm-relearned")
#: The phases of a sequence.
PHASES = ("before", "after", "washout")
#: The keys of every record of ``adapt.json``.
RECORD_KEYS = ("controller", "change", "run", "phase", "reach", "reached", "time_to_target",
               "initial_direction_error_deg", "initial_direction_signed_deg", "path_ratio")


#: Most reaches in one phase of :class:`AdaptSettings` (the human experiments use a few hundred).
MAX_REACHES = 10_000


@dataclass(frozen=True)
class AdaptSettings:
    """Every parameter of the adaptation experiment; written into ``adapt.json``.

    Parameters
    ----------
    changes : tuple of str
        Body changes (:data:`~asmm.character.changes.BODY_CHANGES`).
    reaches : tuple of int
        Reaches before the change, after it and in the washout (50, 300, 100).
    runs : int
        Runs per change, each with its own learned maps and order of targets.
    n_samples : int
        Size N of the learned maps (the normal arm's and the relearned one).
    seed : int
    learner : "grnn" or "mlp"
        What holds the learned maps: the GRNN memory or a perceptron trained on its samples.
    online : OnlineLearning
        Online learning of ``asmm-online``.
    learning : LearningSettings, optional
        Offline learning of the maps (``n_samples`` set from above).
    loop : LoopParameters
        The loop of every controller (a 2 cm tolerance).
    start_deg : tuple of float
        The centre posture the reaches start near [deg].
    start_jitter : float
        Largest offset of each joint from the centre posture at a start [rad].
    reach_distance : float
        Distance of the targets from the sensed start [m].
    initial_window : float
        Time over which the initial direction of the hand is measured [s].
    mlp_replay : int
        With ``learner="mlp"``: samples of the online memory replayed per new sample when the
        perceptron trains online (:class:`~asmm.control.parametric.OnlineMLP`; 0: the stream alone).
    """

    changes: tuple = setting(BODY_CHANGES, help="the body change: a 30 deg rotation of the sensed hand, a forearm 20% "
                                                "longer, a 15 cm tool, the elbow's range halved", flag="--change",
                             choices=BODY_CHANGES, shown=lambda changes: "all of them")
    reaches: tuple = setting((50, 300, 100), help="reaches after the change (N), or before, after and in the washout "
                                                  "(B,A,W)", flag="--reaches", metavar="N|B,A,W")
    runs: int = setting(2, help="runs per change", flag="--runs")
    n_samples: int = setting(10_000, help="size N of the learned maps", flag="--samples")
    seed: int = setting(0, help="random seed", flag="--seed")
    learner: str = setting("grnn", help="grnn or mlp: a perceptron trained on the GRNN's samples (and online on its "
                                        "stream)", flag="--learner", choices=LEARNERS)
    online: OnlineLearning = field(default_factory=OnlineLearning)
    learning: LearningSettings | None = None
    loop: LoopParameters = field(default_factory=lambda: LoopParameters(tolerance=0.02))
    start_deg: tuple = (40.0, 10.0, 0.0, 80.0, 0.0, 0.0, 0.0)
    start_jitter: float = 0.05
    reach_distance: float = 0.2
    initial_window: float = 0.1
    mlp_replay: int = 3

    def __post_init__(self):
        changes = tuple(self.changes) if not isinstance(self.changes, str) else (self.changes,)
        if not changes:
            raise InvalidInputError("change must name at least one body change, got none")
        for c in changes:
            if c not in BODY_CHANGES:
                raise InvalidInputError(f"change must be one of {BODY_CHANGES}, got {c!r}")
        object.__setattr__(self, "changes", changes)
        reaches = tuple(self.reaches)
        if len(reaches) != 3:
            raise InvalidInputError(f"reaches must be 3 numbers (before, after, washout), got {list(reaches)}")
        for n in reaches:
            check_int(n, "reaches", minimum=1, maximum=MAX_REACHES,
                      reason="reaches per phase; each is a simulated movement of every controller")
        object.__setattr__(self, "reaches", reaches)
        check_int(self.runs, "runs", minimum=1, maximum=MAX_RUNS, reason="each run repeats every controller and change")
        check_int(self.seed, "seed", minimum=0)
        if self.learner not in LEARNERS:
            raise InvalidInputError(f"learner must be one of {LEARNERS}, got {self.learner!r}")
        learning = LearningSettings() if self.learning is None else self.learning
        if not isinstance(learning, LearningSettings):
            raise InvalidInputError(f"learning must be a LearningSettings, got {self.learning!r}")
        check_int(self.n_samples, "n_samples", minimum=learning.n_neighbors)
        object.__setattr__(self, "learning", replace(learning, n_samples=self.n_samples))
        if not isinstance(self.online, OnlineLearning):
            raise InvalidInputError(f"online must be an OnlineLearning, got {self.online!r}")
        if not isinstance(self.loop, LoopParameters) or self.loop.relative_tolerance is not None:
            raise InvalidInputError(f"loop must be a LoopParameters with a tolerance in metres, got {self.loop!r}")
        start = tuple(float(v) for v in self.start_deg)
        if len(start) != 7:
            raise InvalidInputError(f"start_deg must have 7 angles, got {len(start)}")
        object.__setattr__(self, "start_deg", start)
        for name in ("start_jitter", "reach_distance", "initial_window"):
            check_positive(getattr(self, name), name)
        check_int(self.mlp_replay, "mlp_replay", minimum=0)

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def n_reaches(self) -> int:
        """The reaches simulated in all: every phase's, of every controller, change and run."""
        return sum(self.reaches) * self.runs * len(self.changes) * len(CONTROLLERS)


#: The reduced experiment of ``asmm adapt --quick`` (a smoke test, seconds).
ADAPT_QUICK = dict(changes=("rotation",), reaches=(4, 16, 4), runs=1, n_samples=1500)


def _stream(settings: AdaptSettings, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([settings.seed, *key]))


def _sequence(settings: AdaptSettings, body, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Starts (n, 7) [rad] near the centre posture and targets (n, 3) [m] around each sensed start."""
    centre = np.radians(settings.start_deg)
    q0 = np.clip(centre + rng.uniform(-settings.start_jitter, settings.start_jitter, size=(n, 7)), body.lower, body.upper)
    cycles = -(-n // 8)
    order = np.concatenate([rng.permutation(8) for _ in range(cycles)])[:n]
    angle = order * (2 * np.pi / 8)
    offsets = settings.reach_distance * np.stack([np.cos(angle), np.sin(angle), np.zeros(n)], axis=1)
    return q0, body.forward(q0) + offsets


def reach_metrics(body, result, targets: np.ndarray, window: float) -> list[dict]:
    """The measures of each reach of a batch (recorded joint angles needed).

    Parameters
    ----------
    body : chain
        The body driven: its ``forward`` is the sensed end point.
    result : BatchReachResult
        With ``q`` recorded.
    targets : ndarray of shape (n, 3) [m]
    window : float
        The initial direction is that of the displacement over the first ``window`` seconds [s].

    Returns
    -------
    list of dict
        ``reached``, ``time_to_target`` [s] (None when not reached), ``initial_direction_error_deg``
        (None when the hand did not move), ``initial_direction_signed_deg`` (:func:`signed_direction_deg`;
        None when the hand did not move across the horizontal plane) and ``path_ratio`` (path length over
        the straight distance from the start to the target).
    """
    k = max(1, int(round(window / result.dt)))
    out = []
    for i in range(len(result)):
        n = int(result.steps[i])
        hand = body.forward(result.q[i, : n + 1])
        to_target = targets[i] - hand[0]
        moved = hand[min(k, n)] - hand[0]
        size = np.linalg.norm(moved)
        angle = None
        if size > 1e-12:
            cos = float(moved @ to_target / (size * np.linalg.norm(to_target)))
            angle = float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
        path = float(np.sum(np.linalg.norm(np.diff(hand, axis=0), axis=1)))
        reached = bool(result.reached[i])
        out.append({
            "reached": reached,
            "time_to_target": float(n * result.dt) if reached else None,
            "initial_direction_error_deg": angle,
            "initial_direction_signed_deg": signed_direction_deg(to_target, moved),
            "path_ratio": path / float(np.linalg.norm(to_target)),
        })
    return out


def signed_direction_deg(to_target, moved) -> float | None:
    """The angle [deg] from the direction to the target to the hand's displacement, both projected on the
    horizontal plane, positive counter-clockwise seen from above (``+z`` up: the sense of the rotation of
    :func:`~asmm.character.changes.changed_arm`), in -180..180; None when either has no horizontal part.

    Examples
    --------
    >>> round(signed_direction_deg([1.0, 0.0, 0.0], [1.0, 1.0, 0.3]), 1)   # turned left, seen from above
    45.0
    >>> round(signed_direction_deg([0.0, 1.0, 0.0], [1.0, 1.0, 0.0]), 1)
    -45.0
    """
    a = np.asarray(to_target, dtype=float)[:2]
    b = np.asarray(moved, dtype=float)[:2]
    if np.linalg.norm(a) < 1e-12 or np.linalg.norm(b) < 1e-12:
        return None
    return float(np.degrees(np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b)))


def _learned(settings: AdaptSettings, learned_map, seed: int):
    """The memory of a map for the chosen learner: (GRNN memory, perceptron or None, training time [s])."""
    memory = learned_map.regressor()
    if settings.learner == "grnn":
        return memory, None, 0.0
    mlp, seconds = fit_mlp(learned_map.inputs, learned_map.outputs, seed=seed)
    return memory, mlp, seconds


def _task(settings: AdaptSettings, change: str, run: int) -> dict:
    """One (change, run): learn the maps, run the four controllers through the three phases."""
    with threadpool_limits(1):
        started = time.perf_counter()
        arm = human_arm()
        changed = changed_arm(arm, change)
        ci = BODY_CHANGES.index(change)
        nominal_map = learn_asmm_map(arm, settings.learning, rng=_stream(settings, 0, run))
        relearned_map = learn_asmm_map(changed, settings.learning, rng=_stream(settings, 1, ci, run))
        nominal, nominal_mlp, t_nominal = _learned(settings, nominal_map, run)
        relearned, relearned_mlp, t_relearned = _learned(settings, relearned_map, run)
        online_memory = nominal_map.regressor()  # its own copy: the frozen one is never changed
        online_mlp = None
        trainer = None
        if settings.learner == "mlp":
            online_mlp, _ = fit_mlp(nominal_map.inputs, nominal_map.outputs, seed=run)
            trainer = OnlineMLP(online_mlp, memory=online_memory, replay=settings.mlp_replay, seed=run)
        rng = _stream(settings, 2, ci, run)
        records, stats = [], {"online": {}, "reach_seconds": {}}
        p = settings.loop
        for phase, n in zip(PHASES, settings.reaches):
            body = changed if phase == "after" else arm
            q0, targets = _sequence(settings, body, n, rng)
            frozen = nominal if nominal_mlp is None else nominal_mlp
            upper = (relearned if relearned_mlp is None else relearned_mlp) if phase == "after" else frozen
            loops = {}
            online = OnlineDirection(body, online_memory, settings.online, driver=online_mlp)
            if trainer is not None:
                online.listeners.append(trainer)
            loops["asmm-online"] = SensoryMotorLoop(online, p)  # the memory carried over from the last phase
            loops["asmm-frozen"] = ASMM(body, frozen, p)
            loops["gsmm-nominal"] = SensoryMotorLoop(InternalModelGradient(body, arm), p)
            if phase == "after":
                loops["asmm-relearned"] = ASMM(body, upper, p)
            results = {}
            for name in CONTROLLERS:
                if name not in loops:  # before and washout: the relearned controller has the normal arm's map
                    results[name] = results["asmm-frozen"]
                    continue
                t0 = time.perf_counter()
                loop = loops[name]
                results[name] = loop.reach_batch(targets, q0, record=True)  # the online one: reach after reach
                stats["reach_seconds"][name] = stats["reach_seconds"].get(name, 0.0) + time.perf_counter() - t0
            for name in CONTROLLERS:
                for i, m in enumerate(reach_metrics(body, results[name], targets, settings.initial_window)):
                    records.append({"controller": name, "change": change, "run": run, "phase": phase, "reach": i, **m})
            for key, value in online.stats.items():
                stats["online"][key] = stats["online"].get(key, 0) + value
            stats["online"]["steps"] = stats["online"].get("steps", 0) + int(results["asmm-online"].steps.sum())
        stats["online"]["memory_after"] = int(online_memory.n_samples_fit_)
        stats["train_seconds"] = {"nominal": t_nominal, "relearned": t_relearned,
                                  "online": trainer.seconds if trainer is not None else 0.0}
        stats["seconds"] = time.perf_counter() - started
        return {"change": change, "run": run, "records": records, "stats": stats}


@dataclass(frozen=True)
class AdaptResult:
    """What :func:`run_adaptation` measured.

    Attributes
    ----------
    settings : dict
        Every parameter, the versions, the wall-clock time and the online learning's counts.
    records : list of dict
        One per controller, change, run, phase and reach, with exactly :data:`RECORD_KEYS`.
    """

    settings: dict
    records: list

    def to_json(self) -> dict:
        return {"settings": self.settings, "records": self.records}


def run_adaptation(settings: AdaptSettings, workers: int = 1, progress=None) -> AdaptResult:
    """Run the adaptation experiment.

    Parameters
    ----------
    settings : AdaptSettings
    workers : int
        Processes to run the (change, run) tasks in; the results do not depend on it.
    progress : callable, optional
        ``progress(done, total, label)`` as tasks finish.

    Returns
    -------
    AdaptResult
    """
    workers = check_workers(workers)
    if not isinstance(settings, AdaptSettings):
        raise InvalidInputError(f"settings must be an AdaptSettings, got {settings!r}")
    started = time.perf_counter()
    tasks = [Task(_task, (settings, c, r), f"{c} run {r}") for c in settings.changes for r in range(settings.runs)]
    outputs = []
    with open_executor(workers, tasks=len(tasks)) as pool:  # workers that end with this process
        run_tasks(pool, tasks, lambda task, output: outputs.append(output), progress=progress)
    outputs.sort(key=lambda o: (BODY_CHANGES.index(o["change"]), o["run"]))
    order = {name: i for i, name in enumerate(CONTROLLERS)}
    records = sorted((r for o in outputs for r in o["records"]),
                     key=lambda r: (BODY_CHANGES.index(r["change"]), r["run"], order[r["controller"]],
                                    PHASES.index(r["phase"]), r["reach"]))
    meta = settings.as_dict()
    meta["versions"] = versions()
    meta["tasks"] = [{"change": o["change"], "run": o["run"], **o["stats"]} for o in outputs]
    meta["seconds"] = time.perf_counter() - started
    meta["workers"] = workers
    return AdaptResult(settings=meta, records=records)


