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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out")
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="asmm-reproduce-")
    start = time.perf_counter()
    reproduce(ReproduceSettings(), out, workers=args.workers)
    elapsed = time.perf_counter() - start
    result = json.load(open(os.path.join(out, "results.json")))
    recs = result["records"]
    last = max(r["n_samples"] for r in recs)
    asmm = [r["error_rate"] for r in recs if r["controller"] == "asmm" and r["n_samples"] == last]
    gsmm = [r["error_rate"] for r in recs if r["controller"] == "gsmm"]
    print(f"full default reproduce, {args.workers} workers, {os.cpu_count()} cpus: {elapsed:.1f} s wall")
    print(f"ASMM error rate at N={last}: {100 * sum(asmm) / len(asmm):.1f} % (mean of {len(asmm)} runs)")
    print(f"GSMM error rate: {100 * sum(gsmm) / len(gsmm):.1f} %")
    print(f"outputs in {out}")


if __name__ == "__main__":
    main()
