"""What a worker of ``asmm reproduce`` or ``asmm sweep`` needs: memory, bytes sent, and Dask's own costs.

1. **Memory.** Runs in this process, one after the other, the tasks a worker runs for one run of
   the default protocol (``ReproduceSettings()``: the learning to N = 85,000, then both of the run's
   ASMM evaluation tasks, 250 targets at the sizes up to 85,000), with one BLAS/OpenMP thread, and
   prints the peak resident memory (``ru_maxrss``) after the imports (``dask.distributed``'s too,
   when installed, as a Dask worker has them), after the learning and after the evaluations.
2. **Bytes.** The pickled size of the learning task's arguments, of the map it returns (what a
   copy between workers carries) and of an evaluation task's results.
3. **Dask** (when ``dask.distributed`` is installed; ``--no-dask`` to skip): the time to start
   and close the ``LocalCluster`` of ``asmm ... --dask-address local --workers 1``
   (:func:`asmm.parallel.cluster.open_cluster`), and the time per task of ``--tasks`` tasks that do
   nothing, submitted together and one after the other (each waited for before the next).

    python benchmarks/bench_worker.py [--samples 85000] [--tasks 1000] [--no-dask]
"""

import argparse
import pickle
import resource
import time
from dataclasses import replace


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e6  # kB on Linux


def _nothing(i):
    return i


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=85_000, help="largest N of the protocol")
    parser.add_argument("--tasks", type=int, default=1000, help="empty tasks timed on the local Dask cluster")
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args()
    from asmm.experiments import ReproduceSettings
    from asmm.experiments.tasks import task_eval_asmm, task_learn

    try:
        import distributed  # noqa: F401 -- a Dask worker imports it before any task
        have_dask = True
    except ImportError:
        have_dask = False
    s = ReproduceSettings()
    if args.samples != max(s.sizes):
        s = replace(s, sizes=tuple(n for n in s.sizes if n < args.samples) + (args.samples,))
    print(f"one run of the protocol: learning to N = {max(s.sizes):,}, evaluations of {s.n_targets} targets at "
          f"{len(s.sizes)} sizes; dask.distributed {'imported' if have_dask else 'not installed'}")
    print()
    print("| after | peak resident memory [MB] | time [s] |")
    print("|---|---:|---:|")
    print(f"| the imports | {_peak_mb():.0f} | |", flush=True)
    started = time.perf_counter()
    learn_args = (s, 0, s.learning, 0)
    learned = task_learn(*learn_args)
    print(f"| the learning (`task_learn`) | {_peak_mb():.0f} | {time.perf_counter() - started:.1f} |", flush=True)
    records = []
    for chunk in (s.sizes[0::2], s.sizes[1::2]):  # the run's two evaluation tasks, as run_protocol makes them
        started = time.perf_counter()
        records.append(task_eval_asmm(s, 0, learned, chunk))
        print(f"| an evaluation (`task_eval_asmm`, {len(chunk)} sizes) | {_peak_mb():.0f} | "
              f"{time.perf_counter() - started:.1f} |", flush=True)
    print()
    print("| pickled | bytes |")
    print("|---|---:|")
    print(f"| the learning task's arguments (settings, run, learning settings, key) | {len(pickle.dumps(learn_args)):,} |")
    print(f"| the map of N = {learned.n_samples:,} it returns | {len(pickle.dumps(learned)):,} |")
    print(f"| an evaluation task's results ({len(records[0])} records) | {len(pickle.dumps(records[0])):,} |")
    if not have_dask or args.no_dask:
        return
    from asmm.experiments.tasks import RESIDENT_TASKS
    from asmm.parallel.cluster import open_cluster

    print()
    print("| local Dask cluster, 1 worker of one thread | time |")
    print("|---|---:|")
    started = time.perf_counter()
    with open_cluster("local", workers=1, resident=RESIDENT_TASKS) as executor:
        print(f"| start (cluster, worker process, client) | {time.perf_counter() - started:.2f} s |", flush=True)
        client = executor.client
        client.submit(_nothing, -1, pure=False).result()  # the worker has unpickled this module's function
        started = time.perf_counter()
        client.gather(client.map(_nothing, range(args.tasks), pure=False))
        print(f"| {args.tasks:,} empty tasks submitted together | "
              f"{1000 * (time.perf_counter() - started) / args.tasks:.2f} ms a task |", flush=True)
        started = time.perf_counter()
        for i in range(args.tasks):
            client.submit(_nothing, i, pure=False).result()
        print(f"| {args.tasks:,} empty tasks one after the other | "
              f"{1000 * (time.perf_counter() - started) / args.tasks:.2f} ms a task |", flush=True)
        started = time.perf_counter()
    print(f"| close | {time.perf_counter() - started:.2f} s |")

if __name__ == "__main__":
    main()
