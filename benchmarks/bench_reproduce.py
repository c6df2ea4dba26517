"""Wall time of the full default ``asmm reproduce`` (5 runs, 250 targets, 16 sizes up to 85,000).

    python benchmarks/bench_reproduce.py [--workers 2] [--out DIR]

Runs the protocol exactly as the command does and prints the wall time and
the headline numbers.
"""

import argparse
import json
import os
import tempfile
import time

from asmm.experiments import ReproduceSettings, reproduce
from asmm.experiments.figures import aggregate


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out")
    args = parser.parse_args()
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


if __name__ == "__main__":
    main()
