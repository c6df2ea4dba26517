"""What one insertion and one removal of a sample cost a GRNN memory of the arm's map.

Learns the arm's map (N = 85,000 by default, seed 0), makes its GRNN memory, then stores
``--updates`` new samples one at a time (``GRNNRegressor.partial_fit`` of one row: the stored
samples jittered) and forgets as many, one at a time (``GRNNRegressor.remove`` of one row), as
online learning does, with one BLAS/OpenMP thread. Prints the median, the mean (every tree
rebuild and compaction included, spread over the calls) and the longest call of each, and, for
comparison, the time to make the memory from the N samples.

    python benchmarks/bench_grnn_update.py [--samples 85000] [--updates 5000] [--seed 0]
"""

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from asmm import human_arm
from asmm.control import LearningSettings, learn_asmm_map


def _line(name: str, seconds: list) -> str:
    ms = 1000 * np.asarray(seconds)
    return f"| {name} | {len(ms)} | {np.median(ms):.3f} | {ms.mean():.3f} | {ms.max():.1f} |"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=85_000)
    parser.add_argument("--updates", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    with threadpool_limits(1):
        learned = learn_asmm_map(human_arm(), LearningSettings(n_samples=args.samples), rng=args.seed)
        started = time.perf_counter()
        memory = learned.regressor()
        made = time.perf_counter() - started
        rows = rng.integers(0, args.samples, size=args.updates)
        x_new = learned.inputs[rows] + rng.normal(0.0, 1e-3, size=(args.updates, learned.inputs.shape[1]))
        y_new = learned.outputs[rows]
        inserted = []
        for i in range(args.updates):
            x, y = x_new[i:i + 1], y_new[i:i + 1]
            t0 = time.perf_counter()
            memory.partial_fit(x, y)
            inserted.append(time.perf_counter() - t0)
        removed = []
        for _ in range(args.updates):
            row = int(rng.integers(0, memory.n_samples_fit_))  # a row number as kneighbors gives them
            t0 = time.perf_counter()
            memory.remove([row])
            removed.append(time.perf_counter() - t0)
    print(f"GRNN memory of the arm's map, N = {args.samples:,} (k = {learned.settings.n_neighbors}), one thread; "
          f"making it from the N samples: {1000 * made:.1f} ms")
    print()
    print("| one sample | calls | median [ms] | mean, rebuilds included [ms] | longest [ms] |")
    print("|---|---:|---:|---:|---:|")
    print(_line("stored (`partial_fit` of one row)", inserted))
    print(_line("forgotten (`remove` of one row)", removed))


if __name__ == "__main__":
    main()
