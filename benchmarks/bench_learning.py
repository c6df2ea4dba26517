"""CPU time of learning the arm's ASMM map of N = 85,000 (seed 0, one thread).

    python benchmarks/bench_learning.py [--samples 85000] [--repeats 2]

Prints the CPU time of each repetition of
``learn_asmm_map(human_arm(), LearningSettings(n_samples=N), rng=0)``.  To
compare two versions, run it with each back to back (the machine's speed
varies from run to run).
"""

import argparse
import time

from threadpoolctl import threadpool_limits

from asmm import human_arm
from asmm.control import LearningSettings, learn_asmm_map


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=85_000)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    arm = human_arm()
    with threadpool_limits(1):
        for _ in range(args.repeats):
            start = time.process_time()
            learned = learn_asmm_map(arm, LearningSettings(n_samples=args.samples), rng=0)
            print(f"learning N = {len(learned.inputs):,}: {time.process_time() - start:.2f} s of CPU")


if __name__ == "__main__":
    main()
