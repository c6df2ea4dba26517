"""ASMM and GSMM on robot arms loaded from URDF files, and on the human arm.

For each chain: the KUKA LBR iiwa and the Franka Panda of the URDF files pybullet ships
(``pybullet_data``; nothing is downloaded) and the 7-DOF human arm; 250 random reachable targets
(the end points of random states) from random starts, a tolerance of 5 % of the chain's reach
(the largest distance of the end point from the first joint over 2,000 random states); ASMM with
maps of N samples learned by the paper's naive algorithm, with the uniform metric and with the
per-joint metric measured from probes (``joint_scale="sensitivity"``); GSMM on the same targets.

    python benchmarks/bench_chains.py [--sizes 5000,20000,85000] [--seed 0]
"""

import argparse
import os
import time

import numpy as np

from asmm import human_arm, load_urdf
from asmm.control import ASMM, GSMM, LearningSettings, LoopParameters, learn_asmm_map

ROBOTS = (("kuka_iiwa/model.urdf", "lbr_iiwa_link_7"), ("franka_panda/panda.urdf", "panda_link8"))


def chains():
    import pybullet_data

    for name, tip in ROBOTS:
        yield load_urdf(os.path.join(pybullet_data.getDataPath(), name), tip=tip)
    yield human_arm()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="5000,20000,85000", help="comma-separated N")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    print("| chain | DOF | reach [m] | tolerance [m] | N | metric | ASMM reached | learning [s] | reaching [ms/target] |")
    print("|---|---:|---:|---:|---:|---|---:|---:|---:|")
    for chain in chains():
        rng = np.random.default_rng(args.seed)
        states = rng.uniform(chain.lower, chain.upper, size=(2000, chain.n_dof))
        reach = float(np.max(np.linalg.norm(chain.forward(states) - chain.joint_positions(np.zeros(chain.n_dof))[0], axis=1)))
        targets = chain.forward(rng.uniform(chain.lower, chain.upper, size=(250, chain.n_dof)))
        starts = rng.uniform(chain.lower, chain.upper, size=(250, chain.n_dof))
        params = LoopParameters(tolerance=0.05 * reach)
        for n in sizes:
            for metric in ("uniform", "sensitivity"):
                start = time.perf_counter()
                learned = learn_asmm_map(chain, LearningSettings(n_samples=n, joint_scale=metric), rng=args.seed + 1)
                learning = time.perf_counter() - start
                start = time.perf_counter()
                result = ASMM(chain, learned, params).reach_batch(targets, starts)
                reaching = (time.perf_counter() - start) / len(targets) * 1000
                print(f"| {chain.name} | {chain.n_dof} | {reach:.2f} | {0.05 * reach:.3f} | {n:,} | {metric} | "
                      f"{result.reached.mean() * 100:.1f} % | {learning:.1f} | {reaching:.1f} |")
        start = time.perf_counter()
        result = GSMM(chain, params).reach_batch(targets, starts)
        reaching = (time.perf_counter() - start) / len(targets) * 1000
        print(f"| {chain.name} | {chain.n_dof} | {reach:.2f} | {0.05 * reach:.3f} | - | GSMM (true gradient) | "
              f"{result.reached.mean() * 100:.1f} % | - | {reaching:.1f} |")


if __name__ == "__main__":
    main()
