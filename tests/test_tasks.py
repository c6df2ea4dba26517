"""asmm.experiments.tasks: the protocol's tasks, pure functions of their arguments."""

import numpy as np

from asmm.experiments import QUICK, ReproduceSettings, draw_trials
from asmm.experiments.tasks import RESIDENT_TASKS, task_eval_asmm, task_eval_gsmm, task_learn, versions

SMALL = ReproduceSettings(runs=1, n_targets=5, sizes=(50, 100), w_sweep=(), fig9_tries=0)


def test_the_trials_are_reachable_targets_and_starts_within_the_limits():
    arm = SMALL.chain()
    targets, q0 = draw_trials(arm, 6, np.random.default_rng(0))
    assert targets.shape == (6, 3) and q0.shape == (6, arm.n_dof)
    assert np.all(q0 >= arm.lower) and np.all(q0 <= arm.upper)
    again, _ = draw_trials(arm, 6, np.random.default_rng(0))
    assert np.array_equal(targets, again)


def test_a_task_gives_the_same_records_when_run_again():
    learned = task_learn(SMALL, 0, SMALL.learning, 0)
    assert learned.n_samples == 100
    first = task_eval_asmm(SMALL, 0, learned, SMALL.sizes)
    assert [r["n_samples"] for r in first] == [50, 100] and {r["controller"] for r in first} == {"asmm"}
    assert first == task_eval_asmm(SMALL, 0, task_learn(SMALL, 0, SMALL.learning, 0), SMALL.sizes)
    (gsmm,) = task_eval_gsmm(SMALL, 0)
    assert gsmm["controller"] == "gsmm" and gsmm["n_targets"] == 5 and 0.0 <= gsmm["error_rate"] <= 1.0


def test_the_learning_is_resident_and_the_versions_name_the_libraries():
    assert RESIDENT_TASKS == frozenset({task_learn})
    assert set(versions()) == {"asmm", "python", "numpy", "scipy", "scikit-learn", "machine"}
    assert ReproduceSettings(**QUICK).seed == 0
