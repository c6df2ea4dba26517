"""Wall time of the full default ``asmm reproduce`` (5 runs, 250 targets, 16 sizes up to 85,000).

    python benchmarks/bench_reproduce.py [--workers 2] [--out DIR]
    python benchmarks/bench_reproduce.py --tasks

Runs the protocol exactly as the command does and prints the wall time and
the headline numbers.  ``--tasks`` runs it in this process instead, one task
after the other, and prints the CPU time of each kind of task (the learning
runs, the ASMM and GSMM evaluations, the W sweep, figure 9).
"""

import argparse
import json
import os
import tempfile
import time

from asmm.experiments import ReproduceSettings, reproduce
from asmm.experiments.paper_figures import aggregate
from asmm.parallel import core_count


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=core_count())
    parser.add_argument("--out")
    parser.add_argument("--tasks", action="store_true", help="CPU time per kind of task, run serially")
    args = parser.parse_args()
    if args.tasks:
        return tasks()
    out = args.out or tempfile.mkdtemp(prefix="asmm-reproduce-")
    start = time.perf_counter()
    reproduce(ReproduceSettings(), out, workers=args.workers)
    elapsed = time.perf_counter() - start
    with open(os.path.join(out, "results.json"), encoding="utf-8") as handle:
        result = json.load(handle)
    sizes, _, mean, _, gsmm = aggregate(result["records"], "error_rate")
    print(f"full default reproduce, {args.workers} workers, {os.cpu_count()} cpus: {elapsed:.1f} s wall")
    print(f"ASMM error rate at N={sizes[-1]}: {100 * mean[-1]:.1f} % (mean of {result['settings']['runs']} runs)")
    print(f"GSMM error rate: {100 * gsmm['mean']:.1f} %")
    print(f"outputs in {out}")


def tasks():
    import collections

    from threadpoolctl import threadpool_limits

    from asmm.experiments import protocol

    spent = collections.defaultdict(float)
    for name in ("task_learn", "task_eval_asmm", "task_eval_gsmm", "task_eval_sweep", "task_fig9"):
        task = getattr(protocol, name)

        def timed(*args, task=task, name=name):
            start = time.process_time()
            out = task(*args)
            spent[name] += time.process_time() - start
            return out
        setattr(protocol, name, timed)
    with threadpool_limits(1):
        start = time.process_time()
        protocol.run_protocol(ReproduceSettings(), workers=1)
        total = time.process_time() - start
    print(f"full default protocol in one process: {total:.1f} s of CPU")
    for name, seconds in sorted(spent.items(), key=lambda item: -item[1]):
        print(f"  {name[len('task_'):]:10s} {seconds:6.1f} s")


if __name__ == "__main__":
    main()
