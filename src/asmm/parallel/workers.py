"""Worker processes: how many this process may use, how many it may start, and their ending with it.

:func:`core_count` is the one count of cores in asmm: the cores this process may run on
(``os.sched_getaffinity``, which a container's or a batch job's CPU set restricts), else
``os.cpu_count()``.  :func:`check_workers` bounds a number of worker processes.  Every process
pool of asmm (the experiments' tasks, the video's frames) starts its workers with
:func:`watch_parent`, so that a worker whose parent is gone (killed with SIGKILL, say) exits
within a second instead of running on; :func:`stop_pool` ends the workers of a pool at once when
its parent stops early (an error, Ctrl-C or SIGTERM).
"""

from __future__ import annotations

import os
import signal
import threading
import time

from ..validation import check_int

__all__ = ["MAX_WORKERS", "PARENT_POLL_S", "check_workers", "core_count", "stop_pool", "watch_parent"]

#: Most worker processes a set of tasks is run in.
MAX_WORKERS = 256
#: How often a worker checks that its parent is still there [s].
PARENT_POLL_S = 0.5


def core_count() -> int:
    """The cores this process may run on (at least 1).

    Returns
    -------
    int
        ``len(os.sched_getaffinity(0))`` where the system has it (Linux), else ``os.cpu_count()``.
    """
    if hasattr(os, "sched_getaffinity"):
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except OSError:
            pass
    return max(1, os.cpu_count() or 1)


def check_workers(workers) -> int:
    """``workers`` as an int from 1 to :data:`MAX_WORKERS`.

    Raises
    ------
    InvalidInputError
        Naming ``workers``, the bounds and what came.
    """
    return check_int(workers, "workers", minimum=1, maximum=MAX_WORKERS,
                     reason="each worker is a process of its own, and a protocol has at most a few dozen tasks at once")


def _watch(parent: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent:  # re-parented: the parent is gone
            os._exit(1)


def watch_parent(parent: int | None = None) -> None:
    """In a worker: exit as soon as the process ``parent`` (this one's parent by default) is gone.

    Parameters
    ----------
    parent : int, optional
        The pid of the parent, as the parent saw it (``os.getpid()`` there).
    """
    parent = os.getppid() if parent is None else int(parent)
    if os.getppid() != parent:
        os._exit(1)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler: a terminated worker just ends
    threading.Thread(target=_watch, args=(parent,), daemon=True, name="asmm-parent-watch").start()


def stop_pool(pool) -> None:
    """End the workers of a :class:`concurrent.futures.ProcessPoolExecutor` now, dropping pending tasks."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        try:
            process.terminate()
        except (OSError, ValueError, AttributeError):
            pass
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        try:
            process.join(timeout=2.0)
        except (OSError, ValueError, AttributeError, AssertionError):
            pass
