"""One driver for a set of tasks: :func:`run_tasks`.

The caller gives the first tasks and a function ``on_result(task, value)`` called in this
process as each task finishes (in the order they finish), which may give the tasks that follow
from that result (an evaluation of a map once it is learned, the next point of a sweep once one is
written).  The driver submits them to an executor (:mod:`asmm.parallel.executors`), waits, reports
progress and names the task in the error of a task that failed.  It knows nothing of what the
tasks compute: the callers pass their task functions in.

Examples
--------
>>> from asmm.parallel import SerialExecutor
>>> squares = []
>>> def keep(task, value):
...     squares.append(value)
...     return [Task(pow, (value, 2), label="square again")] if value < 10 else None
>>> run_tasks(SerialExecutor(), [Task(pow, (3, 2), label="square")], keep)
2
>>> squares
[9, 81]
"""

from __future__ import annotations

import concurrent.futures as cf
from dataclasses import dataclass

from ..errors import ASMMError, InvalidInputError

__all__ = ["PASSED_ERRORS", "Task", "TaskError", "run_tasks"]

#: Errors of a task raised as they are (the commands report them): bad input, a file, memory.
#: Any other error is raised as a :class:`TaskError` naming the task; Ctrl-C and SIGTERM are
#: raised as they are.
PASSED_ERRORS = (ASMMError, OSError, MemoryError)


@dataclass(frozen=True)
class Task:
    """One call ``fn(*args)`` to run.

    Parameters
    ----------
    fn : callable
        The task function; defined at the top level of a module, to run in worker processes.
    args : tuple
        Its arguments (pickled for worker processes and Dask).
    label : str
        What the task is, in progress reports and errors: ``"learned run 0"``.
    key : object, optional
        Whatever the caller needs to place the result; not sent to the workers.
    """

    fn: object
    args: tuple = ()
    label: str = ""
    key: object = None

    def __post_init__(self):
        if not callable(self.fn):
            raise InvalidInputError(f"fn must be a callable task function, got {self.fn!r}")
        if not isinstance(self.args, tuple):
            raise InvalidInputError(f"args must be a tuple of the task's arguments, got {type(self.args).__name__}")
        if not isinstance(self.label, str):
            raise InvalidInputError(f"label must be a str, got {self.label!r}")

    @property
    def name(self) -> str:
        """The label, or the task function's name without one."""
        return self.label or getattr(self.fn, "__qualname__", repr(self.fn))


class TaskError(RuntimeError):
    """A task failed with an error the commands do not report themselves; names the task.

    Attributes
    ----------
    task : Task
    error : BaseException
        The task's own error (also the ``__cause__``).
    """

    def __init__(self, task: Task, error: BaseException):
        self.task, self.error = task, error
        function = getattr(task.fn, "__qualname__", repr(task.fn))
        super().__init__(f"task {task.name!r} ({function}) failed: {type(error).__name__}: {error}")


def _value(future: cf.Future, task: Task):
    """The result of ``task``, or its error: as it is for :data:`PASSED_ERRORS`, else a :class:`TaskError`."""
    try:
        return future.result()
    except PASSED_ERRORS as exc:
        if hasattr(exc, "add_note"):
            exc.add_note(f"in task {task.name!r}")
        raise
    except Exception as exc:  # noqa: BLE001 -- named and handed on; Ctrl-C and SIGTERM pass untouched
        raise TaskError(task, exc) from exc


def run_tasks(executor, tasks, on_result=None, *, progress=None, total: int | None = None) -> int:
    """Run ``tasks`` and the tasks that follow from their results on ``executor``.

    Parameters
    ----------
    executor : object
        With ``submit(fn, *args)`` returning a :class:`concurrent.futures.Future`
        (:mod:`asmm.parallel.executors`, :class:`~asmm.parallel.cluster.DaskExecutor`).
    tasks : iterable of Task
        The tasks to start with, submitted at once.
    on_result : callable, optional
        ``on_result(task, value)``, called in this process as each task finishes: returns the tasks
        to run next (an iterable of :class:`Task`), or None.
    progress : callable, optional
        ``progress(done, total, label)`` after each task (and its ``on_result``), ``label`` being
        the task's.
    total : int, optional
        The total reported to ``progress``, when known beforehand; by default the number of
        tasks submitted so far.

    Returns
    -------
    int
        The number of tasks run.

    Raises
    ------
    TaskError
        When a task fails with an error other than :data:`PASSED_ERRORS` (those are raised as they
        are, Ctrl-C and SIGTERM too); the tasks still running are the executor owner's to end.
    InvalidInputError
        When ``tasks`` or what ``on_result`` gives are not tasks, or a callback is not callable.
    """
    for name, function in (("on_result", on_result), ("progress", progress)):
        if function is not None and not callable(function):
            raise InvalidInputError(f"{name} must be callable or None, got {function!r}")
    pending = {}
    submitted = 0

    def submit(more):
        nonlocal submitted
        for task in more:
            if not isinstance(task, Task):
                raise InvalidInputError(f"tasks must be Task objects, got {task!r}")
            pending[executor.submit(task.fn, *task.args)] = task
            submitted += 1

    submit(tasks)
    done = 0
    while pending:
        finished, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
        for future in finished:
            task = pending.pop(future)
            value = _value(future, task)
            more = on_result(task, value) if on_result is not None else None
            if more is not None:
                submit(more)
            done += 1
            if progress is not None:
                progress(done, submitted if total is None else total, task.label)
    return done
