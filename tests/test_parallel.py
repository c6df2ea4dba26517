"""asmm.parallel: the executors, the one driver of a set of tasks, core counting and the worker checks."""

import math
import operator
import os

import pytest

from asmm import parallel
from asmm.errors import InvalidInputError
from asmm.parallel import (
    MAX_WORKERS,
    ProcessExecutor,
    SerialExecutor,
    Task,
    TaskError,
    check_workers,
    core_count,
    open_executor,
    run_tasks,
)


def _cubes_plus_one(executor, progress=None):
    """A tiny task set: the cubes of 0..5, each followed by a task adding one; ``{i: i**3 + 1}``."""
    results = {}

    def on_result(task, value):
        kind, i = task.key
        if kind == "cube":
            return [Task(operator.add, (value, 1), f"plus one {i}", ("plus", i))]
        results[i] = value
        return None

    first = [Task(pow, (i, 3), f"cube {i}", ("cube", i)) for i in range(6)]
    done = run_tasks(executor, first, on_result, progress=progress, total=12)
    assert done == 12
    return results


def test_serial_and_process_executors_give_the_same_results():
    serial = _cubes_plus_one(SerialExecutor())
    with open_executor(2) as executor:
        assert isinstance(executor, ProcessExecutor) and executor.slots == 2
        in_processes = _cubes_plus_one(executor)
    assert serial == in_processes == {i: i ** 3 + 1 for i in range(6)}


def test_open_executor_runs_one_worker_in_this_process_and_no_more_processes_than_tasks():
    with open_executor(1) as executor:
        assert isinstance(executor, SerialExecutor) and executor.slots == 1
        assert executor.submit(os.getpid).result() == os.getpid()
    with open_executor(4, tasks=1) as executor:  # one task: more processes would only wait
        assert isinstance(executor, SerialExecutor)
    with open_executor(4, tasks=3) as executor:
        assert isinstance(executor, ProcessExecutor) and executor.slots == 3
        assert executor.submit(os.getpid).result() != os.getpid()
    with pytest.raises(InvalidInputError, match="tasks must be a number of tasks >= 0 or None, got -1"):
        with open_executor(2, tasks=-1):
            pass


def test_core_counting_gives_at_least_one_core(monkeypatch):
    assert core_count() >= 1
    if hasattr(os, "sched_getaffinity"):
        assert core_count() == len(os.sched_getaffinity(0))
        monkeypatch.delattr(os, "sched_getaffinity")
    monkeypatch.setattr(os, "cpu_count", lambda: None)  # a system that does not say
    assert core_count() == 1


def test_the_workers_are_checked():
    assert check_workers(3) == 3
    for bad, message in ((0, "workers must be >= 1, got 0"), (MAX_WORKERS + 1, f"workers must be <= {MAX_WORKERS}"),
                         (2.5, "workers must be an integer"), ("2", "workers must be an integer")):
        with pytest.raises(InvalidInputError, match=message):
            check_workers(bad)
    with pytest.raises(InvalidInputError, match="workers must be >= 1, got 0"):
        with open_executor(0):
            pass


def test_the_driver_reports_progress_with_each_tasks_label():
    calls = []
    _cubes_plus_one(SerialExecutor(), progress=lambda done, total, label: calls.append((done, total, label)))
    assert [c[0] for c in calls] == list(range(1, 13)) and {c[1] for c in calls} == {12}
    assert {c[2] for c in calls} == {f"cube {i}" for i in range(6)} | {f"plus one {i}" for i in range(6)}
    # without a total given, the total is the tasks submitted so far
    seen = []
    run_tasks(SerialExecutor(), [Task(abs, (-i,), f"abs {i}") for i in range(3)],
              progress=lambda done, total, label: seen.append((done, total)))
    assert seen == [(1, 3), (2, 3), (3, 3)]


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_task_raises_an_error_naming_the_task(workers):
    tasks = [Task(math.sqrt, (4.0,), "square root of 4"), Task(math.sqrt, (-1.0,), "square root of -1")]
    with open_executor(workers) as executor:
        with pytest.raises(TaskError, match=r"task 'square root of -1' \(sqrt\) failed: ValueError: math domain error") as caught:
            run_tasks(executor, tasks)
    assert caught.value.task is tasks[1] and isinstance(caught.value.error, ValueError)
    assert isinstance(caught.value.__cause__, ValueError)


def test_errors_of_bad_input_and_of_files_pass_as_they_are():
    missing = Task(os.stat, ("/nonexistent/asmm",), "stat a missing file")
    with pytest.raises(FileNotFoundError) as caught:
        run_tasks(SerialExecutor(), [missing])
    if hasattr(caught.value, "add_note"):  # Python 3.11 and later: the traceback names the task
        assert caught.value.__notes__ == ["in task 'stat a missing file'"]
    with pytest.raises(InvalidInputError, match="workers must be >= 1"):
        run_tasks(SerialExecutor(), [Task(check_workers, (0,), "check")])


def test_ctrl_c_in_a_task_is_not_wrapped():
    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_tasks(SerialExecutor(), [Task(interrupted, (), "interrupted")])


def test_what_is_not_a_task_is_refused():
    with pytest.raises(InvalidInputError, match="fn must be a callable task function, got 3"):
        Task(3)
    with pytest.raises(InvalidInputError, match="args must be a tuple of the task's arguments, got list"):
        Task(abs, [1])
    with pytest.raises(InvalidInputError, match="tasks must be Task objects, got"):
        run_tasks(SerialExecutor(), [abs])
    with pytest.raises(InvalidInputError, match="on_result must be callable or None"):
        run_tasks(SerialExecutor(), [], on_result="x")
    with pytest.raises(InvalidInputError, match="tasks must be Task objects, got 2"):
        run_tasks(SerialExecutor(), [Task(abs, (-1,))], on_result=lambda task, value: [2])


def test_an_error_in_a_block_ends_the_workers_at_once():
    with pytest.raises(RuntimeError, match="stop"):
        with open_executor(2) as executor:
            pool = executor.pool
            executor.submit(pow, 2, 2).result()
            raise RuntimeError("stop")
    assert not any(p.is_alive() for p in (getattr(pool, "_processes", None) or {}).values())


def test_the_package_imports_nothing_from_the_experiments():
    import ast
    import pathlib

    for path in pathlib.Path(parallel.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                module = "." * node.level + (node.module or "")
                assert "experiments" not in module, f"{path.name} imports {module}"
