"""Running work: tasks in this process, in worker processes or on a Dask cluster, behind one interface.

* :mod:`~asmm.parallel.workers`: :func:`core_count` (the cores this process may use),
  :func:`check_workers`, and worker processes that end with their parent (:func:`watch_parent`,
  :func:`stop_pool`);
* :mod:`~asmm.parallel.executors`: the serial and process executors, and :func:`open_executor`,
  which opens the one a command asks for (a Dask cluster's too);
* :mod:`~asmm.parallel.cluster`: the Dask executor (``pip install 'asmm[cluster]'``);
* :mod:`~asmm.parallel.driver`: :func:`run_tasks`, the one driver of a set of tasks.

Nothing here knows what the tasks compute: the experiments pass their task functions in.
"""

from .driver import PASSED_ERRORS, Task, TaskError, run_tasks
from .executors import ProcessExecutor, SerialExecutor, open_executor
from .workers import MAX_WORKERS, PARENT_POLL_S, check_workers, core_count, stop_pool, watch_parent

__all__ = ["MAX_WORKERS", "PARENT_POLL_S", "PASSED_ERRORS", "ProcessExecutor", "SerialExecutor", "Task", "TaskError",
           "check_workers", "core_count", "open_executor", "run_tasks", "stop_pool", "watch_parent"]
