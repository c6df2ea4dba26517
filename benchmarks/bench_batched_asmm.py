"""ASMM batched over 250 targets at N = 85,000, with and without the neighbours kept between queries.

Learns the arm's map (N = 85,000, seed 0), then runs the paper protocol's
batched reach of 250 random targets (seed 5) twice per mode, with one
BLAS/OpenMP thread: once as the library does it (each row keeps the m nearest
points about a centre, :mod:`asmm.memory.neighbours`) and once with that
turned off (``NEAR_FACTOR = 1``: every query asked of the kd-tree), and, where
the C search was built, once with its numpy version; and checks that all give
the same reaches.  Prints the CPU time per target, the share of
rows answered from kept points, and the learning's own time.

    python benchmarks/bench_batched_asmm.py [--samples 85000] [--targets 250] [--factors 2,3,6,8]

``--factors`` also times other numbers of kept points, ``m = factor * k``.
"""

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

import asmm.memory.neighbours as neighbours
from asmm import human_arm
from asmm.control import ASMM, LearningSettings, learn_asmm_map
from asmm.experiments.protocol import draw_trials

REPEATS = 2


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=85_000)
    parser.add_argument("--targets", type=int, default=250)
    parser.add_argument("--factors", default="", help="other NEAR_FACTOR values to time, comma separated")
    args = parser.parse_args()
    factors = [int(f) for f in args.factors.split(",") if f.strip()]
    with threadpool_limits(1):
        arm = human_arm()
        start = time.process_time()
        learned = learn_asmm_map(arm, LearningSettings(n_samples=args.samples), rng=0)
        learning = time.process_time() - start
        targets, q0 = draw_trials(arm, args.targets, np.random.default_rng(5))
        kept_factor, compiled = neighbours.NEAR_FACTOR, neighbours._kept_knn_c
        results, times, reused = {}, {}, {}
        for _ in range(REPEATS):
            modes = [("kept points", kept_factor, compiled), ("every query asked of the tree", 1, compiled)]
            if compiled is not None:
                modes.append(("kept points, numpy search", kept_factor, None))
            modes += [(f"kept points, m = {f}k", f, compiled) for f in factors]
            for mode, factor, search in modes:
                neighbours.NEAR_FACTOR, neighbours._kept_knn_c = factor, search
                model = learned.regressor()
                start = time.process_time()
                results[mode] = ASMM(arm, model).reach_batch(targets, q0)
                times.setdefault(mode, []).append((time.process_time() - start) / args.targets * 1e3)
                reused[mode] = model._index.rows_reused / max(model._index.rows_asked, 1)
        neighbours.NEAR_FACTOR, neighbours._kept_knn_c = kept_factor, compiled
    a, *others = results.values()
    same = all(np.array_equal(a.distance, b.distance, equal_nan=True) and np.array_equal(a.q_final, b.q_final)
               for b in others)
    print(f"N = {args.samples}, {args.targets} targets, {int(a.steps.sum())} row-steps, success {a.reached.mean():.1%}, "
          f"the map learned in {learning:.2f} s of CPU")
    for mode in results:
        print(f"{mode:32s} {min(times[mode]):6.2f} ms of CPU per target (best of {REPEATS}), "
              f"{reused[mode]:.1%} of rows from kept points")
    print(f"same reaches, bit for bit: {same}")


if __name__ == "__main__":
    main()
