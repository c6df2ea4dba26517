"""Executors: where tasks run, behind one small interface.

An executor has

* ``submit(fn, *args)``, which runs ``fn(*args)`` and returns a :class:`concurrent.futures.Future`
  of its result (or of its error);
* ``slots``, how many tasks it runs at once;
* ``cancel()``, which drops the tasks not finished.

:class:`SerialExecutor` runs each task at once in this process, :class:`ProcessExecutor` in
worker processes that end with this one (:func:`~asmm.parallel.workers.watch_parent`), and
:class:`~asmm.parallel.cluster.DaskExecutor` on a Dask cluster.  :func:`open_executor` opens the
one a command asks for and closes it on leaving; on an error, Ctrl-C or SIGTERM the tasks still
running are ended at once, not waited for.

Examples
--------
>>> with open_executor(1) as executor:
...     executor.submit(pow, 2, 10).result()
1024
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os

from ..errors import InvalidInputError
from .workers import check_workers, stop_pool, watch_parent

__all__ = ["ProcessExecutor", "SerialExecutor", "open_executor"]


class SerialExecutor:
    """Runs each task at once, in this process, when it is submitted."""

    #: Tasks run at once.
    slots = 1

    def submit(self, fn, *args) -> cf.Future:
        """Run ``fn(*args)`` now; its result (or its error, Ctrl-C included) is in the future returned."""
        future = cf.Future()
        try:
            future.set_result(fn(*args))
        except BaseException as exc:  # noqa: BLE001 -- handed to the caller through the future
            future.set_exception(exc)
        return future

    def cancel(self) -> None:
        """Nothing to drop: every task ran when it was submitted."""


class ProcessExecutor:
    """Runs tasks in ``workers`` processes, each of which ends with this one.

    Parameters
    ----------
    workers : int
        Worker processes, from 1 to :data:`~asmm.parallel.workers.MAX_WORKERS`.

    Notes
    -----
    The task functions and their arguments are pickled, so they must be defined at the top level
    of a module.  Each worker runs :func:`~asmm.parallel.workers.watch_parent` first: it exits
    within a second of this process's end, however this process ends.
    """

    def __init__(self, workers: int):
        self.slots = check_workers(workers)
        self.pool = cf.ProcessPoolExecutor(max_workers=self.slots, initializer=watch_parent, initargs=(os.getpid(),))

    def submit(self, fn, *args) -> cf.Future:
        """Run ``fn(*args)`` in a worker."""
        return self.pool.submit(fn, *args)

    def cancel(self) -> None:
        """End the workers now, dropping the tasks not finished."""
        stop_pool(self.pool)

    def close(self) -> None:
        """Wait for the tasks submitted, then end the workers."""
        self.pool.shutdown(wait=True)


@contextlib.contextmanager
def open_executor(workers: int = 1, dask_address: str | None = None, *, resident=(), tasks: int | None = None):
    """The executor of ``workers`` processes (this process for 1), or of a Dask cluster.

    Parameters
    ----------
    workers : int
        Processes to run the tasks in (1: this one), or the worker processes of the local Dask
        cluster of ``dask_address="local"``.
    dask_address : str, optional
        A Dask scheduler's address like ``tcp://host:8786``, or ``"local"``: the tasks run on
        that cluster (:func:`~asmm.parallel.cluster.open_cluster`; needs ``asmm[cluster]``).
    resident : iterable of callable
        With ``dask_address``: the task functions whose results stay on the workers.
    tasks : int, optional
        How many tasks will run, when known: no more processes than that are started (more would
        only wait).  A Dask cluster's workers are not limited by it.

    Yields
    ------
    SerialExecutor, ProcessExecutor or DaskExecutor
        Closed on leaving; on an error, Ctrl-C or SIGTERM in the block, the tasks still running are
        ended at once.

    Raises
    ------
    InvalidInputError
        For a number of workers or tasks out of range, or a Dask address that cannot be used.
    """
    workers = check_workers(workers)
    if tasks is not None:
        if isinstance(tasks, bool) or not isinstance(tasks, int) or tasks < 0:
            raise InvalidInputError(f"tasks must be a number of tasks >= 0 or None, got {tasks!r}")
    if dask_address is not None:
        from .cluster import open_cluster

        with open_cluster(dask_address, workers, resident) as executor:
            yield executor
        return
    processes = workers if tasks is None else max(1, min(workers, tasks))
    if processes == 1:
        yield SerialExecutor()
        return
    executor = ProcessExecutor(processes)
    try:
        yield executor
    except BaseException:
        executor.cancel()
        raise
    finally:
        executor.close()
