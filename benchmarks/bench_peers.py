"""Benchmark: inverse-kinematics peers against GSMM and ASMM on the 7-DOF human arm.

What it measures
----------------
Every method gets the same trials: ``n`` targets ``arm.forward(q_target)``
with ``q_target`` drawn uniformly within the joint limits, and one start
configuration ``q0`` per target, drawn the same way (all from
``numpy.random.default_rng(seed)``).  For each method it reports

* the success rate: the share of targets whose final end point, computed with
  *our* forward kinematics (``arm.forward``), is nearer than 0.05 m
  (``LoopParameters().tolerance``).  Peer solutions are clipped to the joint
  limits first, and how many needed clipping is reported;
* the mean wall-clock time per target [ms].  Peers solve one target per call
  and each call is timed; GSMM and ASMM run all targets in one batched loop,
  so their time per target is the batch time divided by ``n``.

The peers are

* ikpy: ``Chain.inverse_kinematics`` (SciPy ``least_squares`` within the
  joint bounds) started from ``q0``, with its default settings;
* roboticstoolbox-python: ``Robot.ik_LM`` (the C++ Levenberg-Marquardt solver)
  for position only (``mask=[1, 1, 1, 0, 0, 0]``) with ``joint_limits=True``,
  its default ``ilimit``, ``slimit``, ``tol``, ``k`` and ``method`` otherwise,
  started from ``q0``.  Its default restarts from random configurations when a
  search fails, so a second row limits it to one search from ``q0``.

Before a peer solves anything, its forward kinematics is compared with
``arm.forward`` on random configurations; a difference above 1e-9 m stops the
run, since the peer would be solving a different arm.  A peer that cannot be
imported is skipped, with the reason in the output.

ASMM uses a map of 85,000 neurons, learned here with ``--seed`` (its learning
time is reported on its own) or read with ``--model FILE``.

How to run
----------
The peers are optional dependencies (the ``bench`` extra)::

    pip install ikpy roboticstoolbox-python      # or: pip install -e ".[bench]"
    python benchmarks/bench_peers.py
    python benchmarks/bench_peers.py --targets 100 --seed 3 --json out/peers.json
    python benchmarks/bench_peers.py --model arm_map.npz

The markdown table and the machine information go to stdout, progress to
stderr.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import json
import os
import platform
import sys
import time
from importlib import metadata

import numpy as np

from asmm import __version__ as ASMM_VERSION
from asmm import human_arm
from asmm.control import ASMM, GSMM, ASMMMap, LearningSettings, LoopParameters, learn_asmm_map
from asmm.experiments import draw_trials

# ---------------------------------------------------------------- constants
N_TARGETS = 250  # trials (default of --targets)
SEED = 0  # default of --seed
TOLERANCE = LoopParameters().tolerance  # success threshold [m], 0.05
ASMM_SAMPLES = 85_000  # neurons of the ASMM map
FK_CHECK_CONFIGS = 20  # configurations of the forward-kinematics check
FK_CHECK_TOL = 1e-9  # largest allowed FK difference with arm.forward [m]
LIMIT_EPS = 1e-9  # a peer joint angle beyond a limit by more than this counts as a violation [rad]

RTB_MASK = [1, 1, 1, 0, 0, 0]  # position only: x, y, z weighted, rotations ignored
# ik_LM keyword arguments of each roboticstoolbox row; everything else is the default
RTB_VARIANTS = {
    "roboticstoolbox ik_LM": {},
    "roboticstoolbox ik_LM, one search (slimit=1)": {"slimit": 1},
}

# peer -> (pip package, modules it needs)
PEER_PACKAGES = {
    "ikpy": ("ikpy", ("ikpy.chain", "ikpy.link")),
    "roboticstoolbox": ("roboticstoolbox-python", ("roboticstoolbox", "spatialmath")),
}


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def machine_info() -> dict:
    info = {
        "cpu_count": os.cpu_count(),
        "machine": platform.machine(),
        "processor": platform.processor() or "unknown",
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": version("scipy"),
        "pykdtree": version("pykdtree"),
        "memory_gib": round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1),
        "asmm": ASMM_VERSION,
        "ikpy": version("ikpy"),
        "roboticstoolbox-python": version("roboticstoolbox-python"),
        "spatialmath-python": version("spatialmath-python"),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "unset"),
    }
    try:
        from threadpoolctl import threadpool_info

        blas = [p for p in threadpool_info() if p.get("user_api") == "blas"]
        info["blas"] = ", ".join(
            f"{p['internal_api']} {p.get('version')} {p.get('architecture')} x{p['num_threads']}" for p in blas
        )
    except ImportError:
        info["blas"] = "unknown"
    return info


def import_failure(peer: str) -> str | None:
    """Why the modules of ``peer`` cannot be imported, or None when they can."""
    package, modules = PEER_PACKAGES[peer]
    for module in modules:
        try:
            importlib.import_module(module)
        except Exception as exc:  # not installed, or broken on this Python / numpy
            return f"cannot import {module} ({type(exc).__name__}: {exc}); install with: pip install {package}"
    return None


def check_fk(name: str, peer_forward, arm, q: np.ndarray) -> float:
    """Largest distance between the peer's end points and ``arm.forward`` on ``q``; raises above FK_CHECK_TOL."""
    peer = np.array([peer_forward(qi) for qi in q])
    error = float(np.max(np.linalg.norm(peer - arm.forward(q), axis=1)))
    print(f"FK check {name}: max |FK_peer - arm.forward| = {error:.3g} m over {len(q)} configurations")
    if not error <= FK_CHECK_TOL:
        raise AssertionError(f"{name} forward kinematics differs from arm.forward by {error:.3g} m: it models another arm")
    return error


def evaluate(arm, q_solutions: np.ndarray, targets: np.ndarray) -> dict:
    """Success at TOLERANCE with our FK after clipping to the limits, and the limit violations."""
    below = np.maximum(arm.lower - q_solutions, 0.0)
    above = np.maximum(q_solutions - arm.upper, 0.0)
    excess = np.max(np.maximum(below, above), axis=1)
    residual = np.linalg.norm(arm.forward(arm.clip(q_solutions)) - targets, axis=1)
    return {
        "success": residual < TOLERANCE,
        "residual": residual,
        "limit_violations": int(np.sum(excess > LIMIT_EPS)),
        "max_violation_rad": float(excess.max()),
    }


def row(method: str, success: np.ndarray, mean_ms: float, notes: str, **extra) -> dict:
    return {
        "method": method,
        "success_rate": float(np.mean(success)),
        "n_success": int(np.sum(success)),
        "n": int(success.size),
        "mean_ms_per_target": float(mean_ms),
        "notes": notes,
        **extra,
    }


def peer_notes(ev: dict, times: np.ndarray) -> str:
    return (
        f"median {1e3 * np.median(times):.2f} ms; median residual {1e3 * np.median(ev['residual']):.3g} mm; "
        f"{ev['limit_violations']} solutions outside limits (max {ev['max_violation_rad']:.2g} rad)"
    )


# ---------------------------------------------------------------- ikpy
def run_ikpy(arm, targets: np.ndarray, q0: np.ndarray, q_check: np.ndarray) -> list[dict]:
    from ikpy.chain import Chain
    from ikpy.link import URDFLink
    from scipy.spatial.transform import Rotation

    # ikpy's first link is the origin link and its last link must be inactive: here the
    # first one carries the base transform and the last one the tool offset, both fixed.
    links = [
        URDFLink(
            "base",
            origin_translation=arm.base[:3, 3],
            origin_orientation=Rotation.from_matrix(arm.base[:3, :3]).as_euler("xyz"),  # URDF rpy
            joint_type="fixed",
        )
    ]
    for name, axis, offset, lo, hi in zip(arm.joint_names, arm.axes, arm.offsets, arm.lower, arm.upper):
        links.append(
            URDFLink(
                name,
                origin_translation=offset,
                origin_orientation=np.zeros(3),
                rotation=axis,
                bounds=(float(lo), float(hi)),
            )
        )
    links.append(URDFLink("tool", origin_translation=arm.tool_offset, origin_orientation=np.zeros(3), joint_type="fixed"))
    chain = Chain(links, active_links_mask=[False] + [True] * arm.n_dof + [False], name=arm.name)

    def full(q):
        return np.concatenate([[0.0], q, [0.0]])

    fk_error = check_fk("ikpy", lambda q: chain.forward_kinematics(full(q))[:3, 3], arm, q_check)

    chain.inverse_kinematics(targets[0], initial_position=full(q0[0]))  # warm-up, not timed
    solutions = np.empty_like(q0)
    times = np.empty(len(targets))
    for i, (target, start) in enumerate(zip(targets, q0)):
        t0 = time.perf_counter()
        sol = chain.inverse_kinematics(target, initial_position=full(start))
        times[i] = time.perf_counter() - t0
        solutions[i] = np.asarray(sol, dtype=float)[1:-1]
    ev = evaluate(arm, solutions, targets)
    notes = "least_squares (trf, finite-difference Jacobian), ikpy/SciPy defaults, from q0; " + peer_notes(ev, times)
    return [
        row(
            "ikpy inverse_kinematics", ev["success"], 1e3 * times.mean(), notes,
            fk_check_max_error_m=fk_error,
            limit_violations=ev["limit_violations"],
            median_ms_per_target=float(1e3 * np.median(times)),
        )
    ]


# ---------------------------------------------------------------- roboticstoolbox
def run_rtb(arm, targets: np.ndarray, q0: np.ndarray, q_check: np.ndarray) -> list[dict]:
    from roboticstoolbox import ET, ETS, Robot
    from spatialmath import SE3

    # The base goes into the ETS itself: Robot(base=...) is used by fkine but not by ik_LM,
    # which solves in the frame of robot.ets().
    elements = [ET.SE3(SE3(np.array(arm.base)))]
    for axis, offset, lo, hi in zip(arm.axes, arm.offsets, arm.lower, arm.upper):
        elements += [make(float(v)) for make, v in zip((ET.tx, ET.ty, ET.tz), offset) if v != 0.0]
        k = int(np.argmax(np.abs(axis)))
        if not np.isclose(abs(axis[k]), 1.0):
            raise ValueError(f"roboticstoolbox needs axes along x, y or z, got {axis}")
        elements.append((ET.Rx, ET.Ry, ET.Rz)[k](flip=bool(axis[k] < 0), qlim=[float(lo), float(hi)]))
    elements += [make(float(v)) for make, v in zip((ET.tx, ET.ty, ET.tz), arm.tool_offset) if v != 0.0]
    robot = Robot(ETS(elements), name=arm.name)
    if not (np.allclose(robot.qlim[0], arm.lower) and np.allclose(robot.qlim[1], arm.upper)):
        raise AssertionError(f"roboticstoolbox joint limits {robot.qlim} differ from the arm's")

    fk_error = max(
        check_fk("roboticstoolbox fkine", lambda q: robot.fkine(q).t, arm, q_check),
        check_fk("roboticstoolbox ets().fkine (what ik_LM solves)", lambda q: robot.ets().fkine(q).A[:3, 3], arm, q_check),
    )

    rows = []
    for method, overrides in RTB_VARIANTS.items():
        kwargs = {"mask": RTB_MASK, "joint_limits": True, **overrides}
        robot.ik_LM(SE3(targets[0]), q0=q0[0], **kwargs)  # warm-up, not timed
        solutions = np.empty_like(q0)
        times = np.empty(len(targets))
        searches = np.empty(len(targets), dtype=int)
        own_success = np.empty(len(targets), dtype=bool)
        for i, (target, start) in enumerate(zip(targets, q0)):
            Tep = SE3(target)
            t0 = time.perf_counter()
            sol = robot.ik_LM(Tep, q0=start, **kwargs)
            times[i] = time.perf_counter() - t0
            solutions[i] = sol.q
            searches[i] = sol.searches
            own_success[i] = sol.success
        ev = evaluate(arm, solutions, targets)
        defaults = {
            key: p.default
            for key, p in inspect.signature(robot.ik_LM).parameters.items()
            if key in ("ilimit", "slimit", "tol", "method", "k") and key not in kwargs
        }
        settings = ", ".join(f"{k}={v}" for k, v in kwargs.items())
        first_search = float(np.mean(own_success & (searches == 1)))
        notes = [
            f"{settings}; defaults {', '.join(f'{k}={v}' for k, v in defaults.items())}; from q0",
            f"its own success flag {own_success.sum()}/{len(targets)}, {first_search:.0%} in the first search from q0",
        ]
        if kwargs.get("slimit", defaults.get("slimit")) > 1:
            notes.append(
                f"{searches[own_success].mean():.1f} searches on average when solved; "
                "restarts are random and unseeded, so this row varies between runs"
            )
        notes.append(peer_notes(ev, times))
        rows.append(
            row(
                method, ev["success"], 1e3 * times.mean(), "; ".join(notes),
                fk_check_max_error_m=fk_error,
                ik_lm_kwargs=kwargs,
                ik_lm_defaults=defaults,
                limit_violations=ev["limit_violations"],
                first_search_success_rate=first_search,
                mean_searches_when_solved=float(searches[own_success].mean()) if own_success.any() else None,
                median_ms_per_target=float(1e3 * np.median(times)),
            )
        )
    return rows


# ---------------------------------------------------------------- ours
def run_ours(arm, targets: np.ndarray, q0: np.ndarray, model_path: str | None, seed: int) -> tuple[list[dict], dict]:
    n = len(targets)
    rows = []

    gsmm = GSMM(arm)
    gsmm.reach_batch(targets[:2], q0[:2])  # warm-up, not timed
    t0 = time.perf_counter()
    res = gsmm.reach_batch(targets, q0)
    elapsed = time.perf_counter() - t0
    rows.append(row("GSMM (ours)", res.reached, 1e3 * elapsed / n,
                    f"batched: {elapsed:.2f} s for all {n} targets, divided by {n}; mean {res.steps.mean():.0f} loop steps; "
                    f"median residual {1e3 * np.median(res.residual):.3g} mm", batch_seconds=elapsed))

    t0 = time.perf_counter()
    if model_path:
        asmm_map = ASMMMap.load(model_path)
        source = f"loaded from {model_path} (chain {asmm_map.chain_name})"
    else:
        log(f"learning the ASMM map (N={ASMM_SAMPLES}, rng={seed}) ...")
        asmm_map = learn_asmm_map(arm, LearningSettings(n_samples=ASMM_SAMPLES), rng=seed)
        source = f"learned with rng={seed}"
    learn_seconds = time.perf_counter() - t0
    t0 = time.perf_counter()
    asmm = ASMM(arm, asmm_map)
    build_seconds = time.perf_counter() - t0
    asmm.reach_batch(targets[:2], q0[:2])  # warm-up, not timed
    t0 = time.perf_counter()
    res = asmm.reach_batch(targets, q0)
    elapsed = time.perf_counter() - t0
    n_samples = asmm_map.n_samples
    setup = {
        "asmm_map_source": source,
        "asmm_n_samples": int(n_samples),
        "asmm_learn_or_load_seconds": learn_seconds,
        "asmm_build_regressor_seconds": build_seconds,
    }
    rows.append(row(f"ASMM N={n_samples:,} (ours)", res.reached, 1e3 * elapsed / n,
                    f"batched: {elapsed:.2f} s for all {n} targets, divided by {n}; mean {res.steps.mean():.0f} loop steps; "
                    f"median residual {1e3 * np.median(res.residual):.3g} mm; map {source} in {learn_seconds:.1f} s "
                    f"(kd-tree {build_seconds:.2f} s), not in the time per target", batch_seconds=elapsed, **setup))
    return rows, setup


# ---------------------------------------------------------------- output
def markdown(rows: list[dict], skipped: dict, info: dict, args) -> str:
    lines = [
        f"## IK peers vs GSMM/ASMM: human arm (7 DOF), {args.targets} random targets, seed {args.seed}",
        "",
        f"| method | success at {TOLERANCE:g} m | mean time per target [ms] | notes |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        success = f"{r['success_rate']:.1%} ({r['n_success']}/{r['n']})"
        lines.append(f"| {r['method']} | {success} | {r['mean_ms_per_target']:.3f} | {r['notes']} |")
    for name, reason in skipped.items():
        lines.append(f"| {name} | skipped | - | skipped: {reason} |")
    lines += ["", "Machine:", ""]
    lines += [f"- {key}: {value}" for key, value in info.items()]
    return "\n".join(lines)


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--targets", type=int, default=N_TARGETS, help=f"number of random targets (default {N_TARGETS})")
    parser.add_argument("--seed", type=int, default=SEED, help=f"seed of the trials and of the ASMM learning (default {SEED})")
    parser.add_argument("--model", metavar="FILE", help="load the ASMM map from FILE instead of learning it")
    parser.add_argument("--json", metavar="FILE", help="also write the numbers to FILE as JSON")
    args = parser.parse_args(argv)
    if args.targets < 1:
        parser.error("--targets must be >= 1")
    if args.model and not os.path.isfile(args.model):
        parser.error(f"--model: no such file {args.model!r}")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    arm = human_arm()
    rng = np.random.default_rng(args.seed)
    targets, q0 = draw_trials(arm, args.targets, rng)
    q_check = arm.random_configurations(FK_CHECK_CONFIGS, rng)  # drawn after the trials, which it leaves unchanged

    rows, skipped = [], {}
    for name, runner in (("ikpy", run_ikpy), ("roboticstoolbox", run_rtb)):
        failure = import_failure(name)
        if failure:
            skipped[name] = failure
            log(f"skipping {name}: {failure}")
            continue
        log(f"running {name} ...")
        rows += runner(arm, targets, q0, q_check)
    log("running GSMM and ASMM ...")
    our_rows, setup = run_ours(arm, targets, q0, args.model, args.seed)
    rows += our_rows

    info = machine_info()
    print()
    print(markdown(rows, skipped, info, args))
    if args.json:
        report = {
            "targets": args.targets,
            "seed": args.seed,
            "tolerance_m": TOLERANCE,
            "fk_check": {"configurations": FK_CHECK_CONFIGS, "tolerance_m": FK_CHECK_TOL},
            "rows": rows,
            "skipped": skipped,
            "setup": setup,
            "machine": info,
        }
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(report, handle, indent=2)
        log(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
