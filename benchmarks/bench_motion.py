"""Motion quality of the character: how human its reaches are, and the accuracy of position and palm targets.

Plays, with the scheduler and the learned wrist maps of ``asmm demo`` (ASMM, neutral expressivity,
50 Hz), gesture programs of several kinds and measures every movement of the wrists from the
motion's skeleton alone (``asmm.motion.quality``; the BVH file of a motion holds the same joint
positions, ``tests/test_bvh.py``; ``--from-bvh`` writes each program's BVH and reads the wrists back
with bvhio):

* ``asmm demo`` and every file of ``examples/``;
* random reaches of the right hand between the places of the signing space, a rest after every
  sixth; reaches of several distances (3 to 40 cm, four directions) from ``chest right far``;
  rests from high targets (head and chin places); mirrored two-hand gestures (``hand: both``,
  centre places included); co-articulated sequences (a new place every 0.4-0.6 s);
* the same random reaches with GSMM, for comparison.

For each movement (a target's hand-over to the next, ``asmm.motion.quality.movements``): the path
ratio and largest deviation from the straight line, the log dimensionless jerk against minimum
jerk, the peak acceleration, the time of peak speed, the share of a rest above 90 % of its peak
speed, and Fitts' law on durations (W = 2 cm).  Per frame: the distance between the wrists and
between the hands' capsules.  At the end of each gesture: the elbow's height over its shoulder and
the wrist's flexion.  Then, as before: targets with a palm orientation (every reachable place times
the six named orientations), one reach with each expressivity preset, and the postures (limbs
inside the body, mirror symmetry, rest) of the demo, the examples and random two-hand gestures.

    python benchmarks/bench_motion.py [--random 40] [--gestures 200] [--seed 0] [--figure docs/motion_paths.png]
    python benchmarks/bench_motion.py --only human --file my_gestures.yaml   # your own gesture files instead
"""

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks

from asmm.animation import demo_program
from asmm.character.body import Character
from asmm.character.cache import wrist_maps
from asmm.character.parameters import ARM_PARAMETERS
from asmm.gestures import load_gesture_file
from asmm.gestures.program import (
    EXPRESSIVITY_PRESETS,
    Gesture,
    HandTarget,
    MotorProgram,
)
from asmm.gestures.scheduler import Scheduler
from asmm.gestures.targets import (
    HAND_SHAPES,
    PALM_ORIENTATIONS,
    PLACE_DEPTHS,
    PLACE_HEIGHTS,
    PLACE_SIDES,
    hand_shape,
    palm_direction,
    place_position,
)
from asmm.motion.posture import elbow_asymmetry, hands_gap, intrusion_frames, rest_error
from asmm.motion.quality import fitts_fit, measure_movement, movements

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

HOLD = 1.0


def places():
    return [f"{h} {s} {d}" for h in PLACE_HEIGHTS for s in PLACE_SIDES for d in PLACE_DEPTHS]


def reachable(character, point):
    """Whether ``point`` is within 95 % of the right wrist's full reach from the shoulder."""
    return np.linalg.norm(point - character.arm("right").base[:3, 3]) < 0.95 * character.arm_reach("right")


def wrist(motion):
    return motion.control_points("right_arm")


def random_gestures(character, n, rng):
    """``n`` two-hand gestures (every other one mirrored), a rest after every tenth: the program and which is which."""
    sides = {side: [p for p in places() if reachable_by(character, side, place_position(character, p))] for side in ("right", "left")}
    gestures, kinds = [], []
    for i in range(n):
        targets = []
        for side in ("right", "left") if i % 2 else ("right",):
            place = sides[side][rng.integers(len(sides[side]))]
            orientation = list(PALM_ORIENTATIONS)[rng.integers(len(PALM_ORIENTATIONS))]
            shape = sorted(HAND_SHAPES)[rng.integers(len(HAND_SHAPES))]
            targets.append(HandTarget(side, position=place_position(character, place), palm=palm_direction(orientation, side),
                                      shape=hand_shape(shape), label=f"{place}, palm {orientation}, {shape}", sync="g"))
        if i % 2 == 0:
            targets.append(targets[0].mirrored())
        gestures.append(Gesture(f"gesture {i}", targets))
        kinds.append("mirrored" if i % 2 == 0 else "free")
        if i % 10 == 9:
            gestures.append(Gesture(f"rest {i}", [HandTarget(side, rest=True, sync="r") for side in ("right", "left")]))
            kinds.append("rest")
    return MotorProgram(gestures), kinds


def reachable_by(character, side, point):
    """Whether ``point`` is within 95 % of the wrist's full reach of ``side``."""
    return np.linalg.norm(point - character.arm(side).base[:3, 3]) < 0.95 * character.arm_reach(side)


def human_programs(character, n_random, rng):
    """The gesture programs of the human-likeness measures: name -> MotorProgram."""
    right = [p for p in places() if reachable_by(character, "right", place_position(character, p))]
    programs = {"asmm demo": demo_program(character)}
    programs.update({f"examples/{f.name}": load_gesture_file(f, character)[0] for f in sorted(EXAMPLES.glob("*.yaml"))})
    gestures = []
    for i in range(n_random):
        p = right[rng.integers(len(right))]
        gestures.append(Gesture(f"reach {i}", [HandTarget("right", position=place_position(character, p), label=p)], hold=0.5))
        if i % 6 == 5:
            gestures.append(Gesture(f"rest {i}", [HandTarget("right", rest=True)], hold=0.5))
    programs["random reaches between places"] = MotorProgram(gestures)
    start = place_position(character, "chest right far")
    gestures = []
    for d in (0.03, 0.05, 0.1, 0.2, 0.3, 0.4):
        for direction in ((1, 0, 0), (0, 0, 1), (0, 0, -1), (-1, 0, 0)):
            goal = start + d * np.array(direction, dtype=float)
            if reachable_by(character, "right", goal):
                gestures.append(Gesture("start", [HandTarget("right", position=start)], hold=0.6))
                gestures.append(Gesture(f"{d * 100:g} cm", [HandTarget("right", position=goal, label=f"{d * 100:g} cm")], hold=0.6))
    programs["reaches of several distances"] = MotorProgram(gestures)
    high = [p for p in right if p.startswith(("head", "chin"))]
    gestures = []
    for i, p in enumerate(high):
        gestures.append(Gesture(p, [HandTarget("right", position=place_position(character, p), label=p)], hold=0.4))
        gestures.append(Gesture(f"rest {i}", [HandTarget("right", rest=True)], hold=0.5))
    programs["rests from high targets"] = MotorProgram(gestures)
    gestures = []
    for i in range(16):
        p = [q for q in right if "centre" in q][i % 5] if i % 2 else right[rng.integers(len(right))]
        target = HandTarget("right", position=place_position(character, p), label=p, sync="both")
        gestures.append(Gesture(f"both {i}", [target, target.mirrored()]))
        if i % 4 == 3:
            gestures.append(Gesture(f"rest {i}", [HandTarget(side, rest=True, sync="r") for side in ("right", "left")]))
    programs["mirrored two-hand gestures"] = MotorProgram(gestures)
    gestures = []
    for i in range(8):
        at, targets = 0.0, []
        for k in range(3):
            p = right[rng.integers(len(right))]
            targets.append(HandTarget("right", at=at, position=place_position(character, p), label=p))
            at += float(rng.uniform(0.4, 0.6))
        gestures.append(Gesture(f"sequence {i}", targets, hold=0.5))
    programs["co-articulated sequences"] = MotorProgram(gestures)
    return programs


def bvh_wrists(motion, folder):
    """The wrist positions of ``motion`` read back from its BVH file with bvhio: chain -> (T, 3) [m]."""
    import bvhio

    from asmm.export import write_bvh
    from asmm.export.bvh import BVH_FROM_WORLD

    scale = 100.0  # write_bvh's centimetres
    path = write_bvh(motion, Path(folder) / "motion.bvh", scale=scale)
    root = bvhio.readAsHierarchy(str(path))
    joints = {j.Name: j for j, _, _ in root.layout()}
    out = {f"{side}_arm": [] for side in ("right", "left")}
    for frame in range(motion.n_frames):
        root.loadPose(frame)
        for side in ("right", "left"):
            out[f"{side}_arm"].append(BVH_FROM_WORLD.T @ np.array(list(joints[f"{side}_wrist"].PositionWorld)) / scale)
    return {k: np.array(v) for k, v in out.items()}


def end_postures(motion):
    """At the end of each gesture, for each arm that had a position target: (elbow over shoulder [m], |wrist flexion| [deg])."""
    frames = motion.bone_frames()
    out = []
    for caption in motion.captions:
        i = int(np.searchsorted(motion.times, caption.end, side="right")) - 1
        for side in ("right", "left"):
            chain = f"{side}_arm"
            marks = [m for m in motion.targets if m.chain == chain and m.start <= caption.end and m.label != "rest"
                     and m.end >= caption.end - 1e-9]
            if not marks:
                continue
            rise = frames[f"{side}_elbow"][i, 2, 3] - frames[f"{side}_shoulder"][i, 2, 3]
            out.append((float(rise), float(abs(np.degrees(motion.q[chain][i, 5])))))
    return out


def human_report(character, scheduler, gsmm, n_random, rng, from_bvh=False, figure=None, files=()):
    """Print the human-likeness measures of every program (or of the gesture ``files`` only), pooled, with the
    human reference beside them."""
    import tempfile

    programs = ({Path(f).name: load_gesture_file(f, character)[0] for f in files} if files
                else human_programs(character, n_random, rng))
    pooled, motions = [], {}
    print("## Human-likeness of the reaches (ASMM, neutral expressivity)")
    print("| program | movements (reach/rest/flowing/path) | path ratio p50 / p90 | jerk gap p50 / p10 | "
          "peak acc p90 [m/s^2] | wrists < 4 cm [frames] | hands' capsules overlapping [frames] |")
    print("|---|---|---|---|---|---:|---:|")
    for name, program in programs.items():
        m = motions[name] = scheduler.run(program)
        wrists = None
        if from_bvh:
            with tempfile.TemporaryDirectory() as folder:
                wrists = bvh_wrists(m, folder)
        moves = movements(m, wrists=wrists)
        pooled += [(name, x) for x in moves]
        kinds = [sum(x.kind == k for x in moves) for k in ("reach", "rest", "flowing", "path")]
        reach = [x.measures for x in moves if x.kind == "reach"]
        gap = np.linalg.norm(m.control_points("right_arm") - m.control_points("left_arm"), axis=1)
        ratio = f"{np.median([r.path_ratio for r in reach]):.3f} / {np.quantile([r.path_ratio for r in reach], 0.9):.3f}" if reach else "-"
        jerk = f"{np.median([r.jerk_gap for r in reach]):.2f} / {np.quantile([r.jerk_gap for r in reach], 0.1):.2f}" if reach else "-"
        acc = np.quantile([x.measures.peak_acceleration for x in moves], 0.9) if moves else float("nan")
        print(f"| {name} | {'/'.join(map(str, kinds))} | {ratio} | {jerk} | {acc:.1f} | {int((gap < 0.04).sum())} | "
              f"{int((hands_gap(m) < 0).sum())} |")
    reach = [x.measures for _, x in pooled if x.kind == "reach"]
    rests = [x.measures for _, x in pooled if x.kind == "rest"]
    every = [x.measures for _, x in pooled]
    q = lambda values, share: float(np.quantile(values, share))  # noqa: E731
    ratio = [r.path_ratio for r in reach]
    slope, intercept, r2 = fitts_fit([r.distance for r in reach], [r.duration for r in reach], width=0.02)
    postures = [p for m in motions.values() for p in end_postures(m)]
    print()
    print(f"pooled over {len(pooled)} movements ({len(reach)} reaches from rest to rest, {len(rests)} rests):")
    print("| measure | asmm | people |")
    print("|---|---|---|")
    print(f"| hand path length / straight distance (reaches) | median {np.median(ratio):.3f}, 90th percentile {q(ratio, 0.9):.3f} | 1.0-1.1 (Morasso 1981) |")
    print(f"| largest deviation from the straight line / distance | median {np.median([r.largest_deviation for r in reach]):.3f} | |")
    print(f"| log dimensionless jerk minus minimum jerk's | median {np.median([r.jerk_gap for r in reach]):.2f}, "
          f"10th percentile {q([r.jerk_gap for r in reach], 0.1):.2f} | 0 is minimum jerk (Flash & Hogan 1985) |")
    print(f"| peak wrist acceleration (every movement) | 90th percentile {q([r.peak_acceleration for r in every], 0.9):.1f} m/s^2, "
          f"largest {max(r.peak_acceleration for r in every):.1f} | |")
    print(f"| time of peak speed / movement | median {np.median([r.peak_time for r in reach]):.2f}, "
          f"10th percentile {q([r.peak_time for r in reach], 0.1):.2f} | 0.4-0.5; minimum jerk 0.5 |")
    if rests:
        print(f"| rests: share of the movement above 90 % of peak speed | median {np.median([r.flat_share for r in rests]):.2f} | "
              f"minimum jerk 0.26, the bell of order 3.5 0.24 |")
        print(f"| rests: path ratio | median {np.median([r.path_ratio for r in rests]):.3f} | |")
    neutral = [x.measures for _, x in pooled if x.kind == "reach" and abs(x.time_scale - 1.0) < 1e-6]
    n_slope, n_intercept, n_r2 = fitts_fit([r.distance for r in neutral], [r.duration for r in neutral], width=0.02)
    print(f"| Fitts' law on durations, W = 2 cm, the {len(neutral)} reaches at neutral speed (not scaled by an "
          f"expressivity or a synchronisation) | {n_intercept:.3f} s + {n_slope:.3f} s/bit x log2(2D/W), R^2 = {n_r2:.2f} | "
          f"slope about 0.1 s/bit |")
    print(f"| Fitts' law on durations, W = 2 cm, every reach | {intercept:.3f} s + {slope:.3f} s/bit x log2(2D/W), "
          f"R^2 = {r2:.2f} | |")
    if postures:
        rise, flexion = np.array(postures).T
        print(f"| elbow over its shoulder at the end of gestures | largest {rise.max() * 100:.1f} cm "
              f"({int((rise > 0.05).sum())} of {rise.size} above 5 cm) | |")
        print(f"| wrist flexion at the end of gestures | 95th percentile {np.quantile(flexion, 0.95):.0f} deg | |")
    print()
    worst = sorted(((n, x) for n, x in pooled if x.kind == "reach"), key=lambda t: t[1].measures.jerk_gap)[:5]
    print("jerkiest reaches: " + "; ".join(f"{n}, {x.chain} to {x.label or 'a position'} "
                                           f"(jerk gap {x.measures.jerk_gap:.2f}, ratio {x.measures.path_ratio:.2f})" for n, x in worst))
    if files:  # the user's own files: no built-in program to compare with
        print()
        return motions
    g = [x.measures for x in movements(gsmm.run(programs["random reaches between places"])) if x.kind == "reach"]
    print(f"GSMM, the random reaches ({len(g)}): path ratio median {np.median([r.path_ratio for r in g]):.3f}, "
          f"90th percentile {q([r.path_ratio for r in g], 0.9):.3f}; jerk gap median {np.median([r.jerk_gap for r in g]):.2f}; "
          f"peak acceleration 90th percentile {q([r.peak_acceleration for r in g], 0.9):.1f} m/s^2")
    print()
    power_law_report(motions["examples/drawing.yaml"], programs["examples/drawing.yaml"])
    out_of_reach_report(character, scheduler)
    leaving_rest_report(character, scheduler)
    if figure is not None:
        draw_paths(motions["asmm demo"], figure)
        print(f"figure: {figure}")
        print()
    return motions


def power_law_report(motion, program):
    """The two-thirds power law on ``examples/drawing.yaml``: the exponent of the target's and of the wrist's speed."""
    from asmm.motion.quality import power_law_fit

    target = next(t for g in program.gestures for t in g.targets if t.path is not None)
    mark = next(m for m in motion.targets if m.moving)
    part = motion.slice(mark.start, mark.end)
    wrist = part.control_points("right_arm")
    t = np.arange(0.0, target.path[-1, 0] + 1e-9, motion.dt)
    planned = np.column_stack([np.interp(t, target.path[:, 0], target.path[:, k]) for k in (1, 2, 3)])
    print("## The two-thirds power law (examples/drawing.yaml: an ellipse 30 x 15 cm through 8 via-points, no times)")
    print("| | exponent beta of v = K R^beta | R^2 | width x height [cm] |")
    print("|---|---:|---:|---|")
    for name, points in (("the target (the plan)", planned), ("the wrist", wrist)):
        beta, r2 = power_law_fit(points, motion.dt)
        size = f"{np.ptp(points[:, 0]) * 100:.1f} x {np.ptp(points[:, 2]) * 100:.1f}"
        print(f"| {name} | {beta:.3f} | {r2:.2f} | {size} |")
    print("| people (Lacquaniti et al. 1983; Viviani & Flash 1995) | about 1/3 | | |")
    print()


def out_of_reach_report(character, scheduler):
    """Targets the right hand cannot reach (beyond its arm, across or into the body): how far the wrist stays, and
    whether it comes to rest there (its motion above 5 Hz, and its mean speed, over the last second of the gesture)."""
    from asmm.motion.quality import tremor

    far = [p for p in places() if not reachable(character, place_position(character, p))]
    gestures = []
    for p in far + [p for p in ("chest left near", "waist left near", "chin left near") if p not in far]:
        gestures += [Gesture("ready", [HandTarget("right", position=place_position(character, "chest right far"))], hold=0.5),
                     Gesture(p, [HandTarget("right", position=place_position(character, p), label=p)], hold=1.0, timeout=4.0)]
    m = scheduler.run(MotorProgram(gestures))
    wrists = wrist(m)
    rows = []
    for g, caption in zip(gestures, m.captions):
        if g.name == "ready":
            continue
        last = (m.times > caption.end - 1.0) & (m.times <= caption.end)
        points = wrists[last]
        stayed = float(np.linalg.norm(points[-1] - place_position(character, g.name)))
        speed = float(np.linalg.norm(points[-1] - points[0]) / (m.dt * (len(points) - 1)))
        rows.append((g.name, stayed, tremor(points, m.dt), speed))
    shake = np.array([r[2] for r in rows])
    print(f"## Targets out of reach of the right hand ({len(rows)}: {len(far)} places beyond the arm or into the body, and the other places across the body)")
    print(f"how far the wrist stays: median {np.median([r[1] for r in rows]) * 100:.1f} cm, largest {max(r[1] for r in rows) * 100:.1f} cm; "
          f"over the last second of each: motion above 5 Hz median {np.median(shake) * 1000:.2f} mm RMS, largest "
          f"{shake.max() * 1000:.2f} mm ({int((shake >= 0.001).sum())} of {len(rows)} at 1 mm or more), mean speed largest "
          f"{max(r[3] for r in rows) * 1000:.1f} mm/s")
    shaking = [f"{p} ({t * 1000:.1f} mm, {v * 1000:.0f} mm/s)" for p, _, t, v in rows if t >= 0.001]
    if shaking:
        print("at 1 mm or more: " + ", ".join(shaking))
    print()


def leaving_rest_report(character, scheduler):
    """Reaches from the rest posture to every reachable place, with and without the joint-space way out of rest.

    Without it (``ArmController(leave_rest=False)``) the wrist tracks the straight line from rest; also printed:
    how closely its first 0.3 s follow the direction asked (the cosine between the direction to the target and
    the wrist's displacement over each step), and the time a hand-over from rest takes with the copy run ahead.
    """
    from asmm.character.arm_controller import ArmController
    from asmm.character.hand import PALM_NORMALS

    arm = character.arm("right")
    reachable_places = [p for p in places() if reachable(character, place_position(character, p))]
    rows = {}
    for leave in (False, True):
        measures, cosines, seconds = [], [], []
        for p in reachable_places:
            ctrl = ArmController(arm, scheduler.wrist_maps.get("right"), PALM_NORMALS["right"], body=scheduler.body,
                                 height=character.height, leave_rest=leave)
            goal = place_position(character, p)
            start = time.perf_counter()
            ctrl.set_position(goal)
            seconds.append(time.perf_counter() - start)
            wrists = [ctrl.wrist_position().copy()] * 5
            for _ in range(100):
                ctrl.step()
                wrists.append(ctrl.wrist_position().copy())
            w = np.array(wrists)
            steps = np.diff(w[4:20], axis=0)  # the first 0.3 s
            towards = goal - w[4:19]
            moving = np.linalg.norm(steps, axis=1) > 1e-5
            cosines += list(np.einsum("ij,ij->i", steps[moving], towards[moving])
                            / (np.linalg.norm(steps[moving], axis=1) * np.linalg.norm(towards[moving], axis=1)))
            m = measure_movement(w, scheduler.dt)
            if m is not None:
                measures.append(m)
        rows[leave] = (measures, cosines, seconds)
    print(f"## Reaches from the rest posture ({len(reachable_places)} places, ASMM, the right arm alone)")
    print("| way | path ratio p50 / max | jerk gap p50 / min | peak acc max [m/s^2] | cosine, direction to the target vs "
          "the wrist's step, first 0.3 s (median) | hand-over [ms] (median / max) |")
    print("|---|---|---|---|---|---|")
    for leave, name in ((False, "the straight line tracked"), (True, "the joint-space way out of rest")):
        measures, cosines, seconds = rows[leave]
        ratio = [m.path_ratio for m in measures]
        jerk = [m.jerk_gap for m in measures]
        print(f"| {name} | {np.median(ratio):.3f} / {max(ratio):.3f} | {np.median(jerk):.2f} / {min(jerk):.2f} | "
              f"{max(m.peak_acceleration for m in measures):.1f} | {np.median(cosines):.2f} | "
              f"{np.median(seconds) * 1000:.0f} / {max(seconds) * 1000:.0f} |")
    print()



def draw_paths(motion, path):
    """The demo's wrist paths (side and top views) beside the straight lines, and its speed profiles beside minimum jerk."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from asmm.motion.quality import minimum_jerk_path

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    side, top, speed = axes
    dt = motion.dt
    for x in movements(motion):
        if x.kind not in ("reach", "rest"):
            continue
        m = x.measures
        w = motion.control_points(x.chain)[m.start:m.end + 1]
        colour = "tab:red" if x.chain.startswith("right") else "tab:blue"
        for ax, (i, j) in ((side, (1, 2)), (top, (0, 1))):
            ax.plot(w[:, i], w[:, j], color=colour, lw=1.5)
            ax.plot(w[[0, -1], i], w[[0, -1], j], color="grey", lw=0.8, ls="--")
        v = np.linalg.norm(np.diff(w, axis=0), axis=1) / dt
        tau = np.linspace(0.0, 1.0, v.size)
        speed.plot(tau, v / max(v.max(), 1e-9), color=colour, lw=1, alpha=0.7)
    mj = np.linalg.norm(np.diff(minimum_jerk_path(np.zeros(3), np.ones(3), 200), axis=0), axis=1)
    speed.plot(np.linspace(0, 1, mj.size), mj / mj.max(), color="black", lw=2.5, label="minimum jerk")
    side.set(title="side view (right: red, left: blue; straight lines dashed)", xlabel="forward [m]", ylabel="up [m]")
    top.set(title="top view", xlabel="right [m]", ylabel="forward [m]")
    speed.set(title="wrist speed / its peak, over each movement", xlabel="time / movement", ylabel="speed / peak")
    speed.legend()
    for ax in (side, top):
        ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def posture_report(character, scheduler, n_gestures, rng, played):
    """Print the posture measures: limbs inside the body, mirror asymmetry, rest error.

    ``played`` holds the motions of ``asmm demo`` and of the examples, already played by :func:`human_report`.
    """
    program, kinds = random_gestures(character, n_gestures, rng)
    print("## Postures")
    print("| program | frames | with an upper arm or forearm inside the body |")
    print("|---|---:|---:|")
    motions = {name: m for name, m in played.items() if name == "asmm demo" or name.startswith("examples/")}
    motions[f"{n_gestures} random two-hand gestures"] = scheduler.run(program)
    for name, m in motions.items():
        inside = intrusion_frames(m)
        print(f"| {name} | {m.n_frames} | {inside.sum()} ({inside.mean() * 100:.1f} %) |")
    m = motions[f"{n_gestures} random two-hand gestures"]
    ends = [c.end - m.dt for c in m.captions]
    asym = [elbow_asymmetry(m, t) for t, k in zip(ends, kinds) if k == "mirrored"]
    rest = [max(rest_error(m, t).values()) for t, k in zip(ends, kinds) if k == "rest"]
    gap = hands_gap(m)
    print(f"the {n_gestures} random two-hand gestures: {int((gap < 0).sum())} frames with the hands' capsules inside each "
          f"other (deepest {max(0.0, -gap.min()) * 100:.1f} cm)")
    print(f"elbows at the end of {len(asym)} mirrored two-hand gestures, distance from mirror symmetry: "
          f"median {np.median(asym) * 100:.1f} cm, largest {np.max(asym) * 100:.1f} cm, within 5 cm: {np.mean(np.array(asym) < 0.05) * 100:.0f} %")
    line = f"largest arm joint distance from rest at the end of {len(rest)} rests: {np.degrees(max(rest)):.2f} deg"
    if "asmm demo" in motions:  # played by the human section
        demo = motions["asmm demo"]
        demo_rest = [max(rest_error(demo, c.end - demo.dt).values()) for c in demo.captions if c.text == "back to rest"]
        line += f" (asmm demo's {len(demo_rest)} rests: {np.degrees(max(demo_rest)):.2f} deg)"
    print(line)


SECTIONS = ["human", "palm", "expressivity", "postures"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=40, help="random reaches between places")
    parser.add_argument("--gestures", type=int, default=200, help="random two-hand gestures for the posture measures")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--from-bvh", action="store_true", help="measure the wrists read back from each program's BVH file")
    parser.add_argument("--figure", default=None, help="draw the demo's hand paths and speed profiles into this PNG")
    parser.add_argument("--file", action="append", default=[],
                        help="measure this gesture file instead of the built-in programs in the human section (repeatable; "
                             "only read with --only human or all sections)")
    parser.add_argument("--only", choices=SECTIONS, nargs="+", default=SECTIONS,
                        help="the sections to run (default: all; the postures' mirror test reuses the human programs' motions)")
    args = parser.parse_args()
    character = Character()
    rng = np.random.default_rng(args.seed)
    maps, _ = wrist_maps(character)
    scheduler = Scheduler(character, maps)

    # ---------------------------------------------------------------- human-likeness
    played = {}
    if "human" in args.only:
        played = human_report(character, scheduler, Scheduler(character), args.random, rng, args.from_bvh, args.figure,
                              args.file)
    if "palm" in args.only:
        palm_report(character, scheduler)
    if "expressivity" in args.only:
        expressivity_report(character, scheduler)
    if "postures" in args.only:
        posture_report(character, scheduler, args.gestures, rng, played)


def palm_report(character, scheduler):
    """Wrist and palm errors at the end of the 120 palm gestures, and their end postures."""

    # ---------------------------------------------------------------- palm accuracy
    reachable_places = [p for p in places() if reachable(character, place_position(character, p))]
    palm_targets = [(p, o) for p in reachable_places for o in PALM_ORIENTATIONS]
    palm_program = MotorProgram([
        Gesture(f"{p}, palm {o}", [HandTarget("right", position=place_position(character, p), palm=palm_direction(o), sync="t")],
                hold=HOLD) for p, o in palm_targets
    ])
    palm_motion = scheduler.run(palm_program)
    wrists, palms = wrist(palm_motion), palm_motion.palm_normals("right")
    pos_err, palm_err = [], []
    for (p, o), caption in zip(palm_targets, palm_motion.captions):
        i = int(np.searchsorted(palm_motion.times, caption.end, side="right")) - 1  # the gesture's last sample
        pos_err.append(np.linalg.norm(wrists[i] - place_position(character, p)))
        palm_err.append(np.degrees(np.arccos(np.clip(palms[i] @ palm_direction(o), -1, 1))))
    pos_err, palm_err = np.array(pos_err), np.array(palm_err)
    by_orientation = {o: np.median([e for (p, oo), e in zip(palm_targets, palm_err) if oo == o]) for o in PALM_ORIENTATIONS}
    print(f"## Position and palm targets ({len(palm_targets)}: the {len(reachable_places)} reachable places of "
          f"{len(places())} x {len(PALM_ORIENTATIONS)} palms, played in that order)")
    print(f"wrist error at the end of each gesture: median {np.median(pos_err) * 1000:.1f} mm, "
          f"90th percentile {np.quantile(pos_err, 0.9) * 1000:.1f} mm")
    print(f"palm error: median {np.median(palm_err):.1f} deg, 90th percentile {np.quantile(palm_err, 0.9):.1f} deg, "
          f"within 10 deg: {np.mean(palm_err < 10) * 100:.0f} %")
    print("median palm error by orientation: " + ", ".join(f"{o} {e:.1f} deg" for o, e in by_orientation.items()))
    rise, flexion = np.array(end_postures(palm_motion)).T
    high = [(p, o, r) for (p, o), r in zip(palm_targets, rise) if r > 0.05]
    print(f"end postures of these gestures: elbow over its shoulder largest {rise.max() * 100:.1f} cm "
          f"({len(high)} of {rise.size} above 5 cm" + (": " + ", ".join(f"{p} palm {o} {r * 100:.0f} cm" for p, o, r in high) if high else "")
          + f"); wrist flexion 95th percentile {np.quantile(flexion, 0.95):.0f} deg, largest {flexion.max():.0f} deg")
    print()


def expressivity_report(character, scheduler):
    """One reach played with each expressivity preset: peak speed, time to the target, speed peaks."""
    expressive = {}
    start_place, goal_place = place_position(character, "waist right near"), place_position(character, "shoulder right far")
    for name, expressivity in EXPRESSIVITY_PRESETS.items():
        program = MotorProgram([
            Gesture("start", [HandTarget("right", position=start_place)], hold=1.0),
            Gesture(name, [HandTarget("right", position=goal_place)], expressivity=expressivity, hold=1.0),
        ])
        m = scheduler.run(program)
        mark, caption = m.targets[1], m.captions[1]
        part = m.slice(mark.start, caption.end)
        v = part.speed("right_arm")
        peaks, _ = find_peaks(np.r_[0.0, v, 0.0], prominence=0.05 * v.max())
        d = np.linalg.norm(wrist(part) - goal_place, axis=1)
        tol = ARM_PARAMETERS.tolerance
        expressive[name] = (v.max(), np.argmax(d < tol) * part.dt if (d < tol).any() else float("nan"), len(peaks))
    print(f"## Expressivity: waist right near -> shoulder right far "
          f"({np.linalg.norm(goal_place - start_place):.2f} m)")
    for name, (peak, duration, n_peaks) in expressive.items():
        print(f"{name:10s} peak wrist speed {peak:.2f} m/s, within {ARM_PARAMETERS.tolerance:g} m after {duration:.2f} s, "
              f"{n_peaks} speed peak(s)")
    peak = {name: values[0] for name, values in expressive.items()}
    print(f"energetic / calm peak speed: {peak['energetic'] / peak['calm']:.2f}")
    print()


if __name__ == "__main__":
    main()
