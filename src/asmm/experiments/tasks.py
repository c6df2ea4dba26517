"""The tasks of the protocol of paper section 6.3, run by :mod:`asmm.parallel` anywhere.

Each task is a pure function of its arguments, run with one BLAS/OpenMP thread, its random
streams derived from the seed alone (``SeedSequence([seed, *key])``), so that its floating-point
results do not depend on where it runs: in this process, in a worker process or on a Dask worker.
The protocol (:mod:`~asmm.experiments.protocol`) and the sweep (:mod:`~asmm.experiments.sweep`)
run the same tasks; :data:`RESIDENT_TASKS` are those whose results (learned maps, up to tens of MB)
stay on the Dask worker that computed them.
"""

from __future__ import annotations

import platform
import time

import numpy as np
from threadpoolctl import threadpool_limits

from .. import __version__
from ..control import ASMM, GSMM, learn_asmm_map
from ..control.parametric import fit_mlp
from ..parallel import core_count

__all__ = ["RESIDENT_TASKS", "draw_trials", "task_eval_asmm", "task_eval_gsmm", "task_eval_sweep", "task_fig9",
           "task_learn", "versions"]


def _stream(settings, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([settings.seed, *key]))


def draw_trials(chain, n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Random reachable targets and initial conditions.

    Returns
    -------
    targets : ndarray of shape (n, 3)
        End points of configurations drawn uniformly within the limits [m].
    q0 : ndarray of shape (n, n_dof)
        Initial configurations drawn uniformly within the limits [rad].
    """
    q_target = chain.random_configurations(n, rng)
    q0 = chain.random_configurations(n, rng)
    return chain.forward(q_target), q0


def _summary(result) -> dict:
    reached = result.reached
    steps = result.steps[reached]
    residual = result.residual[~reached]
    return {
        "n_targets": int(reached.size),
        "error_rate": float(1.0 - reached.mean()),
        "mean_time_to_target": float(steps.mean()) if steps.size else None,
        "mean_residual_distance": float(residual.mean()) if residual.size else None,
    }


def task_learn(settings, run: int, learning, key: int):
    """The map of one learning run.

    Parameters
    ----------
    settings : ReproduceSettings
        The chain and the seed.
    run : int
        The run: with ``key``, the random stream of the learning.
    learning : LearningSettings
        Its ``n_samples`` is the size of the map.
    key : int
        0 for the protocol's runs (and the sweep's points), 3 for its W sweep.

    Returns
    -------
    ASMMMap
    """
    with threadpool_limits(1):
        arm = settings.chain()
        return learn_asmm_map(arm, learning, rng=_stream(settings, key, run))


def task_eval_asmm(settings, run: int, m, sizes) -> list:
    """ASMM with the map ``m`` cut at each of ``sizes``, reaching for the targets of run ``run``.

    Parameters
    ----------
    settings : ReproduceSettings
    run : int
    m : ASMMMap
        The map of the run (its first N samples are the map learned up to N).
    sizes : sequence of int
        The sizes N evaluated.

    Returns
    -------
    list of dict
        One record per size (``controller "asmm"``; with ``learner="mlp"`` also one of the
        perceptron trained on the same samples, ``controller "mlp"``).
    """
    with threadpool_limits(1):
        arm = settings.chain()
        targets, q0 = draw_trials(arm, settings.n_targets, _stream(settings, 1, run))
        records = []
        for n in sizes:
            started = time.perf_counter()
            memory = m.regressor(n)
            inserted = time.perf_counter() - started
            result = ASMM(arm, memory, settings.loop).reach_batch(targets, q0)
            records.append({"controller": "asmm", "n_samples": int(n), "run": run, **_summary(result)})
            if settings.learner == "mlp":
                records[-1]["insert_seconds"] = inserted
                mlp, seconds = fit_mlp(m.inputs[:n], m.outputs[:n], seed=run)
                result = ASMM(arm, mlp, settings.loop).reach_batch(targets, q0)
                records.append({"controller": "mlp", "n_samples": int(n), "run": run, **_summary(result),
                                "train_seconds": seconds})
        return records


def task_eval_gsmm(settings, run: int) -> list:
    """GSMM (the true gradient) reaching for the targets of run ``run``: one record, ``n_samples`` 0."""
    with threadpool_limits(1):
        arm = settings.chain()
        targets, q0 = draw_trials(arm, settings.n_targets, _stream(settings, 1, run))
        result = GSMM(arm, settings.loop).reach_batch(targets, q0)
        return [{"controller": "gsmm", "n_samples": 0, "run": run, **_summary(result)}]


def task_eval_sweep(settings, weight: float, m) -> dict:
    """ASMM with the map ``m`` learned with the weight ``weight`` of ``da`` in ``W``, on run 0's targets."""
    with threadpool_limits(1):
        arm = settings.chain()
        targets, q0 = draw_trials(arm, settings.n_targets, _stream(settings, 1, 0))
        result = ASMM(arm, m.regressor(), settings.loop).reach_batch(targets, q0)
        return {"direction_weight": weight, "n_samples": m.n_samples, **_summary(result)}


def _successive(loop, starts: np.ndarray, goals: np.ndarray):
    """Reach goals (n, 3 targets, 3) one after the other; the next starts where the last ended, from rest."""
    q = starts
    all_reached = []
    curves = []
    for j in range(goals.shape[1]):
        result = loop.reach_batch(goals[:, j], q)
        all_reached.append(result.reached)
        curves.append(result)
        q = result.q_final
    return np.stack(all_reached, axis=1), curves


def task_fig9(settings, m) -> dict:
    """Figure 9: ``settings.fig9_tries`` tries of three successive targets, ASMM (map ``m``) against GSMM.

    Returns
    -------
    dict
        The counts of tries each completes, the try drawn and its squared distances [m^2] per step.
    """
    with threadpool_limits(1):
        arm = settings.chain()
        rng = _stream(settings, 2)
        n = settings.fig9_tries
        starts = arm.random_configurations(n, rng)
        goals = arm.forward(arm.random_configurations(3 * n, rng)).reshape(n, 3, 3)
        r_asmm, c_asmm = _successive(ASMM(arm, m.regressor(), settings.loop), starts, goals)
        r_gsmm, c_gsmm = _successive(GSMM(arm, settings.loop), starts, goals)
        asmm_only = np.flatnonzero(r_asmm.all(1) & ~r_gsmm.all(1))
        gsmm_only = np.flatnonzero(r_gsmm.all(1) & ~r_asmm.all(1))
        # the case drawn: the first try in which ASMM reaches all three targets while GSMM
        # misses the third one after reaching the first two (the paper's case), else any
        # try that only ASMM completes, else try 0
        paper_like = [i for i in asmm_only if r_gsmm[i, 0] and r_gsmm[i, 1] and not r_gsmm[i, 2]]
        chosen = int(paper_like[0]) if paper_like else int(asmm_only[0]) if asmm_only.size else 0

        def curve(curves):
            parts = [c.distance[chosen, : c.steps[chosen] + 1] ** 2 for c in curves]
            return [p.tolist() for p in parts]

        return {
            "tries": n,
            "asmm_all_gsmm_not": int(asmm_only.size),
            "gsmm_all_asmm_not": int(gsmm_only.size),
            "both_all": int((r_asmm.all(1) & r_gsmm.all(1)).sum()),
            "neither_all": int((~r_asmm.all(1) & ~r_gsmm.all(1)).sum()),
            "chosen": chosen,
            "chosen_rule": "paper-like" if paper_like else ("asmm-only" if asmm_only.size else "first try"),
            "asmm_reached": r_asmm[chosen].tolist(),
            "gsmm_reached": r_gsmm[chosen].tolist(),
            "E_asmm": curve(c_asmm),
            "E_gsmm": curve(c_gsmm),
            "dt": settings.loop.dt,
        }


#: The tasks whose results (learned maps) stay on the Dask worker that computed them.
RESIDENT_TASKS = frozenset({task_learn})


def versions() -> dict:
    """The versions of asmm, Python and the numerical libraries, and the machine, for a results file."""
    import scipy
    import sklearn

    return {
        "asmm": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "scikit-learn": sklearn.__version__,
        "machine": f"{platform.machine()}, {core_count()} cpus",
    }
