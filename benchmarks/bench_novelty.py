"""What the novelty test keeps, and how well the map it grows points: the paper's test against the sensory one.

For the Franka Panda of pybullet's files (tip ``panda_link8``), maps of N = 20,000 samples with the
per-joint metric are learned with the paper's novelty test (``novelty="joint"``) and with the
sensory one (``novelty="sensory"``) at two thresholds. For each: the share of the candidates
stored, the learning time, and the map's direction error: from 5,000 random states and random unit
directions ``da``, the chain is moved by the probing step along the map's estimate and the angle
between the end point's motion and ``da`` measured (median and mean, degrees).

    python benchmarks/bench_novelty.py [--samples 20000] [--seed 0]
"""

import argparse
import os
import time

import numpy as np

from asmm import load_urdf
from asmm.control import LearningSettings, learn_asmm_map
from asmm.control.learning import _sensory_miss

TESTS = (("paper (joint), epsilon 0.1", dict(novelty="joint", epsilon=0.1)),
         ("sensory, epsilon 0.2", dict(novelty="sensory", epsilon=0.2)),
         ("sensory, epsilon 0.4", dict(novelty="sensory", epsilon=0.4)))


def main():
    import pybullet_data

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    chain = load_urdf(os.path.join(pybullet_data.getDataPath(), "franka_panda/panda.urdf"), tip="panda_link8")
    rng = np.random.default_rng(args.seed)
    q = chain.random_configurations(5000, rng)
    da = rng.standard_normal((5000, 3))
    da /= np.linalg.norm(da, axis=1, keepdims=True)
    x = np.hstack([q, da])
    print("| novelty test | stored / candidates | learning [s] | direction error, median [deg] | mean [deg] |")
    print("|---|---:|---:|---:|---:|")
    for label, fields in TESTS:
        settings = LearningSettings(n_samples=args.samples, joint_scale="sensitivity", **fields)
        begin = time.perf_counter()
        learned = learn_asmm_map(chain, settings, rng=args.seed + 1)
        learning = time.perf_counter() - begin
        miss = _sensory_miss(chain, x, learned.regressor().predict(x), settings.step)
        angle = np.degrees(2 * np.arcsin(np.clip(miss / 2, 0, 1)))
        print(f"| {label} | {args.samples / learned.n_candidates * 100:.0f} % | {learning:.1f} | "
              f"{np.median(angle):.1f} | {angle.mean():.1f} |", flush=True)


if __name__ == "__main__":
    main()
