"""Worker processes that end with their parent.

Every process pool of asmm (the protocol's tasks, the video's frames) starts its workers
with :func:`watch_parent`, so that a worker whose parent is gone (killed with SIGKILL, say)
exits within a second instead of running on; :func:`stop_pool` ends the workers of a pool
at once when its parent stops early (an error, Ctrl-C or SIGTERM).
"""

from __future__ import annotations

import os
import signal
import threading
import time

__all__ = ["watch_parent", "stop_pool", "PARENT_POLL_S"]

#: How often a worker checks that its parent is still there [s].
PARENT_POLL_S = 0.5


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
