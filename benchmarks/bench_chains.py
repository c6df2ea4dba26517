"""ASMM, GSMM, ikpy and roboticstoolbox-python on robot arms loaded from URDF files, and on the human arm.

The chains: the KUKA LBR iiwa (tip ``lbr_iiwa_link_7``) and the Franka Panda (tip ``panda_link8``)
of the URDF files pybullet ships (``pybullet_data``; nothing is downloaded), and the 7-DOF human
arm, written as a URDF file by ``asmm.write_urdf`` so that the peers read it as they read the
robots. For each chain, 250 random reachable targets (the end points of random states) from random
starts (``asmm.experiments.draw_trials``), the same for every method, and a tolerance of 5 % of
the chain's workspace radius (``LoopParameters(tolerance="5%")``, which the loop resolves with
``chain.workspace_radius()``: the largest distance of the end point from its workspace's centroid over 2,000
random states).

* ASMM with maps of N samples learned by the paper's naive algorithm, with the uniform metric and
  with the per-joint metric measured from probes (``joint_scale="sensitivity"``), driving the
  paper's loop and the loop with joint-limit avoidance (``ROBOT_LOOP``: ``limit_avoidance=0.5``);
  at the sizes of ``--novelty-sizes``, also the maps grown with the novelty test in the sensory
  space (``novelty="sensory", epsilon=0.2``), with k = 40 and with the robots' k = 80
  (``ROBOT_LEARNING``), with their acceptance rates; all targets in one batch
  (time per target: the batch's time over 250); the learning time on its own.
* GSMM (the chain's true Jacobian), the same batch, with both loops.
* ikpy: ``Chain.from_urdf_file`` along the links from the base to the tip, then
  ``inverse_kinematics(target, initial_position=start)`` (position only; SciPy ``least_squares``
  within the joint bounds), its default settings.
* roboticstoolbox-python: the URDF read by ``URDF_read``, the ETS from the base to the tip, then
  ``ik_LM(target, q0=start, mask=[1, 1, 1, 0, 0, 0], joint_limits=True)`` (position only), its
  default settings: up to 100 searches, restarting from random states it draws itself (unseeded);
  a second row allows one search from the start (``slimit=1``).

A peer succeeds when its answer, put through the chain's own forward map, is within the tolerance
of the target and within the joint limits (1e-9 rad). Before a peer solves anything its forward
kinematics is compared with the chain's on 20 random states; more than 1e-6 m apart stops the run.
Peers solve one target per call, and each call is timed (one untimed call first).

    python benchmarks/bench_chains.py [--chains kuka,panda,human] [--sizes 5000,20000,85000]
                                      [--novelty-sizes 5000,20000] [--targets 250] [--seed 0]

The markdown table goes to stdout, progress and the forward-kinematics checks to stderr.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import warnings

import numpy as np

from asmm import human_arm, load_urdf, write_urdf
from asmm.control import ASMM, GSMM, ROBOT_LEARNING, ROBOT_LOOP, LearningSettings, LoopParameters, learn_asmm_map
from asmm.experiments import draw_trials

from bench_peers import import_failure, log, machine_info

#: chain key -> label, URDF file in pybullet_data and tip link (no file: the human arm, written here)
CHAINS = {
    "kuka": ("KUKA LBR iiwa", "kuka_iiwa/model.urdf", "lbr_iiwa_link_7"),
    "panda": ("Franka Panda", "franka_panda/panda.urdf", "panda_link8"),
    "human": ("human arm", None, "tip"),
}
TOLERANCE = "5%"  # of each chain's workspace radius
FK_CHECK_TOL = 1e-6  # largest allowed distance between a peer's forward kinematics and the chain's [m]
LIMIT_EPS = 1e-9  # a joint beyond its limit by more than this [rad] is outside the limits
#: the loops compared: the paper's, and the one with joint-limit avoidance (both at 5 % of the workspace radius)
LOOPS = {"paper loop": LoopParameters(tolerance=TOLERANCE), "limit avoidance": ROBOT_LOOP}
#: the learnings compared: (label, LearningSettings fields)
LEARNINGS = (("uniform `W`", dict(joint_scale="uniform")), ("per-joint `W`", dict(joint_scale="sensitivity")),
             ("per-joint `W`, sensory novelty", dict(joint_scale="sensitivity", novelty="sensory", epsilon=0.2)),
             ("per-joint `W`, sensory novelty, k = 80 (`ROBOT_LEARNING`)",
              dict(joint_scale=ROBOT_LEARNING.joint_scale, novelty=ROBOT_LEARNING.novelty, epsilon=ROBOT_LEARNING.epsilon,
                   n_neighbors=ROBOT_LEARNING.n_neighbors)))
RTB_VARIANTS = {"roboticstoolbox ik_LM": {}, "roboticstoolbox ik_LM, one search": {"slimit": 1}}


def load_chain(key: str, folder: str):
    """The chain of ``key`` and its URDF file (the human arm's is written into ``folder``)."""
    _, name, tip = CHAINS[key]
    if name is None:
        chain = human_arm()
        return chain, str(write_urdf(chain, os.path.join(folder, "human_arm.urdf"), tip_link=tip))
    import pybullet_data

    path = os.path.join(pybullet_data.getDataPath(), name)
    return load_urdf(path, tip=tip), path


def urdf_path(path: str, tip: str) -> list[str]:
    """Link and joint names from the URDF's root link to ``tip``: ``[link, joint, link, ..., tip]``."""
    import yourdfpy

    robot = yourdfpy.URDF.load(path, build_scene_graph=False, load_meshes=False,
                               build_collision_scene_graph=False, load_collision_meshes=False).robot
    parent = {joint.child: joint for joint in robot.joints}
    elements, link = [tip], tip
    while link in parent:
        elements[:0] = [parent[link].parent, parent[link].name]
        link = parent[link].parent
    return elements


def check_fk(name: str, forward, chain, q: np.ndarray) -> float:
    """Largest distance between ``forward`` and ``chain.forward`` on ``q``; raises above FK_CHECK_TOL."""
    error = float(max(np.linalg.norm(forward(qi) - chain.forward(qi)) for qi in q))
    log(f"  FK check {name}: max |FK_peer - chain.forward| = {error:.2g} m over {len(q)} states")
    if not error <= FK_CHECK_TOL:
        raise AssertionError(f"{name}'s forward kinematics differs from {chain.name}'s by {error:.3g} m")
    return error


def solve_each(solve, targets: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``solve(target, start)`` for every trial (one untimed call first): the answers and the times [s]."""
    solve(targets[0], starts[0])
    answers, times = np.empty_like(starts), np.empty(len(targets))
    for i, (target, start) in enumerate(zip(targets, starts)):
        begin = time.perf_counter()
        answers[i] = solve(target, start)
        times[i] = time.perf_counter() - begin
    return answers, times


def judged(chain, answers: np.ndarray, targets: np.ndarray, tolerance: float) -> tuple[np.ndarray, int]:
    """Which answers are within ``tolerance`` of their target and within the limits; how many are outside them."""
    outside = np.any((answers < chain.lower - LIMIT_EPS) | (answers > chain.upper + LIMIT_EPS), axis=1)
    near = np.linalg.norm(chain.forward(answers) - targets, axis=1) < tolerance
    return near & ~outside, int(outside.sum())


def ikpy_rows(chain, path, tip, targets, starts, tolerance, q_check):
    from ikpy.chain import Chain

    elements = urdf_path(path, tip)
    with warnings.catch_warnings():  # ikpy warns about the fixed joints it keeps inactive
        warnings.simplefilter("ignore")
        full = Chain.from_urdf_file(path, base_elements=list(elements))
        # ikpy follows the file past the tip (the Panda's hand and fingers): keep its origin link and
        # one link per URDF joint up to the tip
        links = full.links[: 1 + len(elements) // 2]
        mask = [link.joint_type != "fixed" and link.name in chain.joint_names for link in links]
        peer = Chain(links, active_links_mask=mask, name=chain.name)
    if [link.name for link, active in zip(links, mask) if active] != list(chain.joint_names):
        raise AssertionError(f"ikpy's joints {[link.name for link in links]} are not {chain.joint_names}")

    def full_q(q):
        return peer.active_to_full(q, np.zeros(len(links)))

    check_fk("ikpy", lambda q: peer.forward_kinematics(full_q(q))[:3, 3], chain, q_check)
    answers, times = solve_each(
        lambda target, start: peer.active_from_full(peer.inverse_kinematics(target, initial_position=full_q(start))),
        targets, starts)
    success, outside = judged(chain, answers, targets, tolerance)
    yield "ikpy inverse_kinematics", success, times, f"{outside} outside the limits"


def rtb_rows(chain, path, tip, targets, starts, tolerance, q_check):
    import xacrodoc.packages
    from roboticstoolbox import Robot
    from roboticstoolbox.models.URDF.URDFRobot import URDF_read
    from spatialmath import SE3

    # the Panda's meshes are named package://meshes/...: the folder beside the file
    xacrodoc.packages.update_package_cache({"meshes": os.path.join(os.path.dirname(path), "meshes")})
    links, name, _ = URDF_read(path)
    ets = Robot(links, name=name).ets(start=urdf_path(path, tip)[0], end=tip)  # what Robot.ik_LM solves
    if ets.n != chain.n_dof or not np.allclose(ets.qlim, [chain.lower, chain.upper]):
        raise AssertionError(f"roboticstoolbox's joints ({ets.n}, limits {ets.qlim}) are not {chain.name}'s")
    check_fk("roboticstoolbox", lambda q: ets.fkine(q).t, chain, q_check)
    for method, overrides in RTB_VARIANTS.items():
        solved = []  # its own success flag, and how many searches it took

        def solve(target, start):
            answer = ets.ik_LM(SE3(target), q0=start, mask=[1, 1, 1, 0, 0, 0], joint_limits=True, **overrides)
            solved.append((answer.success, answer.searches))
            return answer.q

        answers, times = solve_each(solve, targets, starts)
        success, outside = judged(chain, answers, targets, tolerance)
        flags, searches = np.array(solved[1:]).T  # without the untimed call
        notes = f"{outside} outside the limits; solved by its own test: {int(flags.sum())}"
        if not overrides:
            notes += f", in {searches[flags == 1].mean():.1f} searches on average"
        yield method, success, times, notes


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chains", default=",".join(CHAINS), help=f"comma-separated, of {', '.join(CHAINS)}")
    parser.add_argument("--sizes", default="5000,20000,85000", help="comma-separated N")
    parser.add_argument("--novelty-sizes", default="5000,20000", help="comma-separated N also learned with the sensory novelty test")
    parser.add_argument("--targets", type=int, default=250)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    keys = [key.strip() for key in args.chains.split(",") if key.strip()]
    if not keys or any(key not in CHAINS for key in keys):
        parser.error(f"--chains must name some of {', '.join(CHAINS)}, got {args.chains!r}")
    try:
        sizes = [int(size) for size in args.sizes.split(",")]
        novelty_sizes = {int(size) for size in args.novelty_sizes.split(",") if size.strip()}
    except ValueError:
        parser.error(f"--sizes and --novelty-sizes must be comma-separated integers, got {args.sizes!r}, {args.novelty_sizes!r}")
    if args.targets < 1:
        parser.error("--targets must be >= 1")

    params = LOOPS["paper loop"]
    lines = ["| chain | DOF | radius [m] | tolerance [m] | method | N | reached | learning [s] | reaching [ms/target] | notes |",
             "|---|---:|---:|---:|---|---:|---:|---:|---:|---|"]
    with tempfile.TemporaryDirectory() as folder:
        for key in keys:
            label, _, tip = CHAINS[key]
            chain, path = load_chain(key, folder)
            radius = chain.workspace_radius()
            tolerance = params.resolved(radius).tolerance
            log(f"{chain.name}: {chain.n_dof} DOF, workspace radius {radius:.3f} m, tolerance {TOLERANCE} = {tolerance:.4f} m")
            rng = np.random.default_rng(args.seed)
            targets, starts = draw_trials(chain, args.targets, rng)
            q_check = chain.random_configurations(20, rng)  # drawn after the trials, which it leaves unchanged
            head = f"| {label} | {chain.n_dof} | {radius:.2f} | {tolerance:.3f}"

            def line(method, n, success, learning, ms, notes=""):
                lines.append(f"{head} | {method} | {n} | {success.mean() * 100:.1f} % | {learning} | {ms:.2f} | {notes} |")
                print(lines[-1], file=sys.stderr, flush=True)

            for n in sizes:
                for label, fields in LEARNINGS:
                    if "novelty" in fields and n not in novelty_sizes:
                        continue
                    log(f"  ASMM {label}, N = {n:,}: learning ...")
                    begin = time.perf_counter()
                    learned = learn_asmm_map(chain, LearningSettings(n_samples=n, **fields), rng=args.seed + 1)
                    learning = time.perf_counter() - begin
                    notes = f"{n / learned.n_candidates * 100:.0f} % of the candidates stored"
                    for loop_name, loop in LOOPS.items():
                        if fields["joint_scale"] == "uniform" and loop is not params:
                            continue  # the paper's metric with the paper's loop only
                        begin = time.perf_counter()
                        result = ASMM(chain, learned, loop).reach_batch(targets, starts)
                        line(f"ASMM, {label}, {loop_name}", f"{n:,}", result.reached, f"{learning:.1f}",
                             (time.perf_counter() - begin) / len(targets) * 1000, notes)
            for loop_name, loop in LOOPS.items():
                begin = time.perf_counter()
                result = GSMM(chain, loop).reach_batch(targets, starts)
                line(f"GSMM (true gradient), {loop_name}", "-", result.reached, "-", (time.perf_counter() - begin) / len(targets) * 1000)
            for peer, rows in (("ikpy", ikpy_rows), ("roboticstoolbox", rtb_rows)):
                failure = import_failure(peer)
                if failure:
                    log(f"  skipping {peer}: {failure}")
                    lines.append(f"{head} | {peer} | - | skipped | - | - | {failure} |")
                    continue
                log(f"  {peer} ...")
                for method, success, times, notes in rows(chain, path, tip, targets, starts, tolerance, q_check):
                    line(method, "-", success, "-", times.mean() * 1000, f"{notes}; median {np.median(times) * 1000:.2f} ms")
    print("\n".join(lines))
    info = machine_info()
    print(f"\nMachine: {info['cpu_count']} CPUs ({info['machine']}), Python {info['python']}, numpy {info['numpy']}, "
          f"ikpy {info['ikpy']}, roboticstoolbox-python {info['roboticstoolbox-python']}; BLAS {info['blas']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
