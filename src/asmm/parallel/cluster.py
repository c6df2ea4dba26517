"""Tasks on a Dask cluster (``--dask-address``; needs ``pip install 'asmm[cluster]'``).

:func:`open_cluster` connects to a ``dask.distributed`` scheduler, or starts a
:class:`~distributed.LocalCluster` on this machine, and yields a :class:`DaskExecutor`: the
interface of the executors of :mod:`asmm.parallel.executors` (``submit(fn, *args)`` returning a
:class:`concurrent.futures.Future`, ``slots``, ``cancel()``), so the experiments run the very same
task functions on it, with the same results as in one process (each of their tasks is a pure
function of its arguments, run with one BLAS thread, its random streams drawn from the seed alone).

Large results need not travel through this process: the task functions the caller names
*resident* (the experiments' learning, whose maps take up to tens of MB each) leave their result
in the memory of the worker that computed it, and this process gets only a handle,
:class:`OnWorkers`.  A task given the handle as an argument gets a dependency on the worker's copy,
which Dask resolves: it runs on that worker, or the result is copied once, worker to worker, to
the one that runs it.

Each worker needs asmm installed at the same version as this process (checked when connecting),
and any file a task reads (a URDF chain's, say) at the same path.  Nothing here knows what the
tasks are: the callers pass their task functions in.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import threading
import warnings
from functools import partial

from .. import __version__
from ..errors import InvalidInputError

__all__ = ["CONNECT_TIMEOUT_S", "INSTALL_HINT", "DaskExecutor", "OnWorkers", "check_dask_address", "open_cluster"]

#: How long connecting to a scheduler may take, its first worker included [s].
CONNECT_TIMEOUT_S = 10.0
#: How long closing the client and a local cluster may take [s].
CLOSE_TIMEOUT_S = 10.0
#: What to install for ``--dask-address``.
INSTALL_HINT = "pip install 'asmm[cluster]'"


class OnWorkers:
    """The result of a resident task, left on the worker that computed it.

    Given as an argument to :meth:`DaskExecutor.submit`, it becomes a dependency on that result:
    the task gets the object from the worker's memory, not through this process.

    Attributes
    ----------
    future : distributed.Future
    """

    __slots__ = ("future",)

    def __init__(self, future):
        self.future = future

    def __repr__(self):
        return f"OnWorkers({self.future.key!r})"


def _hand_over(cf_future: cf.Future, keep: bool, future) -> None:
    """Pass the outcome of the Dask ``future`` on to ``cf_future`` (in Dask's callback thread)."""
    status = future.status
    if status == "cancelled":
        cf_future.cancel()
        cf_future.set_running_or_notify_cancel()  # wakes cf.wait and as_completed
        return
    try:
        if status != "finished":
            raise future.exception()
        cf_future.set_result(OnWorkers(future) if keep else future.result())
    except BaseException as exc:  # noqa: BLE001 -- the task's error, handed to the caller through the future
        if not cf_future.done():
            cf_future.set_exception(exc)


class DaskExecutor:
    """``submit(fn, *args)`` on a Dask cluster, returning :class:`concurrent.futures.Future`.

    Parameters
    ----------
    client : distributed.Client
    resident : iterable of callable
        Task functions whose results stay on the workers: their futures give an
        :class:`OnWorkers` handle instead of the object.
    """

    def __init__(self, client, resident=()):
        self.client = client
        self.resident = _check_resident(resident)
        self._futures = []

    def submit(self, fn, *args) -> cf.Future:
        """Run ``fn(*args)`` on a worker; :class:`OnWorkers` arguments are taken from the workers."""
        args = tuple(a.future if isinstance(a, OnWorkers) else a for a in args)
        future = self.client.submit(fn, *args, pure=False)  # every task its own key, even on equal arguments
        self._futures = [f for f in self._futures if not f.done()]
        self._futures.append(future)
        cf_future = cf.Future()
        future.add_done_callback(partial(_hand_over, cf_future, fn in self.resident))
        return cf_future

    @property
    def slots(self) -> int:
        """How many tasks the cluster runs at once (its workers' threads)."""
        return max(1, sum(self.client.nthreads().values()))

    def cancel(self) -> None:
        """Cancel every task submitted and not finished."""
        pending = [f for f in self._futures if not f.done()]
        self._futures = []
        if pending:
            self.client.cancel(pending)


def _check_resident(resident) -> frozenset:
    """``resident`` as a frozenset of callables, or :class:`~asmm.errors.InvalidInputError`."""
    try:
        functions = frozenset(resident)
    except TypeError:  # not iterable, or a member that cannot be hashed
        raise InvalidInputError(f"resident must be an iterable of task functions, got {resident!r}") from None
    wrong = [f for f in functions if not callable(f)]
    if wrong:
        raise InvalidInputError(f"resident must be an iterable of task functions, got {wrong[0]!r} in it")
    return functions


def _worker_version() -> str:
    """On a worker: the asmm version it imports."""
    from asmm import __version__ as version

    return version


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise InvalidInputError(f"dask_address needs dask.distributed, which is not installed: {INSTALL_HINT}") from None
    return distributed


def _probe(address: str, timeout: float) -> dict:
    """The identity of the scheduler at ``address``, asked over Dask's protocol within ``timeout`` [s].

    Before any client is made: a peer that is not a Dask scheduler (one that accepts and says
    nothing, or answers something else) is refused here, in bounded time, instead of holding a
    client's handshake.
    """
    import asyncio

    from distributed.comm import connect

    async def ask():
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await asyncio.wait_for(comm.read(), timeout)
        finally:
            comm.abort()

    box = {}

    def run():
        try:
            box["reply"] = asyncio.run(ask())
        except BaseException as exc:  # noqa: BLE001 -- reported below, in the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=run, daemon=True, name="asmm-dask-probe")
    thread.start()
    thread.join(2 * timeout + 1.0)
    error = box.get("error")
    if thread.is_alive() or isinstance(error, (TimeoutError, asyncio.TimeoutError)):
        raise InvalidInputError(f"dask_address {address!r} could not be reached: no Dask scheduler answered within "
                                f"{timeout:g} s (is one running there, and reachable from here?)")
    if isinstance(error, (OSError, ValueError)):  # refused, a name that does not resolve, a malformed address
        raise InvalidInputError(f"dask_address {address!r} could not be reached: {error}") from None
    if error is not None:
        raise InvalidInputError(f"dask_address {address!r} could not be reached: what answered there does not speak "
                                f"Dask's protocol ({type(error).__name__}: {error})") from None
    reply = box["reply"]
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise InvalidInputError(f"dask_address {address!r} must be a Dask scheduler, got a peer that answers "
                                f"{str(reply)[:80]!r}")
    return reply


def _connect(distributed, address: str):
    """A client of the scheduler at ``address`` with at least one worker, whose workers run this asmm."""
    _probe(address, CONNECT_TIMEOUT_S)
    client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
    try:
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
        except Exception:  # noqa: BLE001 -- a timeout, or the scheduler gone: no workers either way
            raise InvalidInputError(f"dask_address {address!r} has no workers: none joined within {CONNECT_TIMEOUT_S:g} s "
                                    "(start some with 'dask worker ADDRESS --nthreads 1')") from None
        try:
            versions = client.run(_worker_version)
        except Exception as exc:  # noqa: BLE001 -- whatever a worker without asmm raises
            raise InvalidInputError(f"dask_address {address!r}: its workers must have asmm {__version__} installed, "
                                    f"got a worker that cannot run it ({type(exc).__name__}: {exc})") from None
        other = {w: v for w, v in versions.items() if v != __version__}
        if other:
            raise InvalidInputError(f"dask_address {address!r}: its workers must run asmm {__version__}, as this process, "
                                    f"got {other}")
    except BaseException:
        client.close(timeout=CLOSE_TIMEOUT_S)
        raise
    return client


def _check_address(address) -> str:
    if not isinstance(address, str) or not address.strip():
        raise InvalidInputError(f"dask_address must be 'local' or a Dask scheduler address like tcp://host:8786, got {address!r}")
    address = address.strip()
    if address != "local" and ":" not in address:
        raise InvalidInputError(f"dask_address must be 'local' or a Dask scheduler address with its port like "
                                f"tcp://host:8786, got {address!r}")
    return address


def check_dask_address(address) -> str:
    """``address`` checked for :func:`open_cluster` before any work: its form, and that Dask is installed.

    Raises
    ------
    InvalidInputError
        Saying what to install, or what an address looks like.
    """
    address = _check_address(address)
    _import_distributed()
    if address != "local":
        from distributed.comm.addressing import parse_address
        from distributed.comm.registry import get_backend

        try:
            get_backend(parse_address(address)[0])
        except ValueError as exc:  # an unknown scheme
            raise InvalidInputError(f"dask_address must be 'local' or a Dask scheduler address like tcp://host:8786, "
                                    f"got {address!r}: {exc}") from None
    return address


@contextlib.contextmanager
def open_cluster(address, workers: int = 1, resident=()):
    """The executor of a Dask cluster.

    Parameters
    ----------
    address : str
        A ``dask.distributed`` scheduler address (``tcp://host:8786``), or ``"local"`` to start a
        :class:`~distributed.LocalCluster` of ``workers`` processes of one thread each, bound to
        127.0.0.1, without a dashboard.
    workers : int
        Worker processes of the ``"local"`` cluster; unused for a scheduler's address.
    resident : iterable of callable
        Task functions whose results stay on the workers (see the module's notes).

    Yields
    ------
    DaskExecutor
        On leaving, the client (and the local cluster) is closed; on an error, Ctrl-C or SIGTERM the
        tasks still running are cancelled first.

    Raises
    ------
    InvalidInputError
        Without dask.distributed (saying what to install), or when the scheduler cannot be reached
        within :data:`CONNECT_TIMEOUT_S` s, has no workers or runs another asmm version.
    """
    address = check_dask_address(address)
    resident = _check_resident(resident)
    distributed = _import_distributed()
    cluster = None
    if address == "local":
        try:
            with warnings.catch_warnings():  # another local cluster's port 8787: this one takes another, and says so
                warnings.filterwarnings("ignore", message="Port .* is already in use")
                cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                   host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR)
            client = distributed.Client(cluster, set_as_default=False)
        except Exception as exc:  # noqa: BLE001 -- any failure to start is reported as such
            if cluster is not None:
                cluster.close(timeout=CLOSE_TIMEOUT_S)
            raise InvalidInputError(f"dask_address 'local': the local cluster of {workers} workers could not start: "
                                    f"{type(exc).__name__}: {exc}") from None
    else:
        client = _connect(distributed, address)
    executor = DaskExecutor(client, resident=resident)
    try:
        yield executor
    except BaseException:
        with contextlib.suppress(Exception):
            executor.cancel()
        raise
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=CLOSE_TIMEOUT_S)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=CLOSE_TIMEOUT_S)
