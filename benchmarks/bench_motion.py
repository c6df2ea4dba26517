"""Motion quality of the character's reaches, and the accuracy of position and palm targets.

Plays, with the scheduler and the learned wrist maps of ``asmm demo`` (ASMM,
neutral expressivity, 50 Hz), and again with GSMM, a sequence of point-to-point reaches of the
right arm: every place of the signing space and random points in front of
the body, each reach starting at rest where the previous one ended.  For each
reach, from the hand-over of its target to the next one, it measures on the
wrist's speed profile:

* whether it has a single peak (``scipy.signal.find_peaks``, prominence 5 %
  of the maximum, on the profile padded with zeros);
* the time of peak speed as a fraction of the movement (movement = speed
  above 5 % of its peak);
* for Fitts' law, the movement time to first come within W of the target, for
  W in 1, 2, 4 and 8 cm, against the index of difficulty log2(2 D / W), D the
  distance at the hand-over; the R^2 of a least-squares line.

Then it plays targets with a palm orientation (every reachable place times
the six named orientations) and reports how near the wrist and the palm came,
one reach played with each expressivity preset, and the two-thirds power law
on an ellipse tracked as a path (``power_law``).

Last, the postures: the frames in which an upper arm or forearm is inside the
body's core (``asmm.motion.posture.intrusion_frames``) in ``asmm demo``, in
every file of ``examples/`` and in random two-hand gestures over the named
places, orientations and shapes (every other one a mirrored ``hand: both``
target, every tenth followed by a rest); the distance of the left elbow from
the mirror image of the right one at the end of each mirrored gesture; and the
largest distance of an arm joint from rest at the end of each rest.

    python benchmarks/bench_motion.py [--random 60] [--gestures 200] [--seed 0]
"""

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks

from asmm.animation import demo_program
from asmm.control.cache import wrist_maps
from asmm.control.controllers import ARM_PARAMETERS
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
from asmm.kinematics.body import Character
from asmm.motion.posture import elbow_asymmetry, intrusion_frames, rest_error

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

WIDTHS = (0.01, 0.02, 0.04, 0.08)
HOLD = 1.0


def places():
    return [f"{h} {s} {d}" for h in PLACE_HEIGHTS for s in PLACE_SIDES for d in PLACE_DEPTHS]


def reachable(character, point):
    """Whether ``point`` is within 95 % of the right wrist's full reach from the shoulder."""
    return np.linalg.norm(point - character.arm("right").base[:3, 3]) < 0.95 * character.arm_reach("right")


def reach_targets(character, n_random, rng):
    """Places reachable by the right wrist, then random points in the box they span."""
    points = [place_position(character, p) for p in places()]
    lo, hi = np.min(points, axis=0), np.max(points, axis=0)
    points += list(rng.uniform(lo, hi, size=(n_random, 3)))
    points = [p for p in points if reachable(character, p)]
    order = rng.permutation(len(points))
    return [points[i] for i in order]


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


def point_to_point(scheduler, targets):
    """Play the reaches one after the other; their speed profiles, Fitts' law and misses."""
    program = MotorProgram([Gesture(f"reach {i}", [HandTarget("right", position=p)], hold=HOLD) for i, p in enumerate(targets)])
    start = time.perf_counter()
    motion = scheduler.run(program)
    elapsed = time.perf_counter() - start
    single, fractions, fitts_id, fitts_mt, reached, misses = [], [], [], [], 0, []
    for mark, caption in zip(motion.targets, motion.captions):
        part = motion.slice(mark.start, caption.end)
        s = np.r_[0.0, part.speed("right_arm")]  # the hand is at rest at the hand-over
        peaks, _ = find_peaks(np.r_[0.0, s, 0.0], prominence=0.05 * s.max())
        single.append(len(peaks) == 1)
        above = np.flatnonzero(s > 0.05 * s.max())
        fractions.append((np.argmax(s) - above[0]) / max(1, above[-1] - above[0]))
        d = np.linalg.norm(wrist(part) - mark.position, axis=1)
        reached += mark.reached_at is not None
        if mark.reached_at is None:
            misses.append(d[-1])
        for w in WIDTHS:
            inside = np.flatnonzero(d < w)
            if inside.size and d[0] > w:
                fitts_id.append(np.log2(2 * d[0] / w))
                fitts_mt.append(inside[0] * motion.dt)
    fitts_id, fitts_mt = np.array(fitts_id), np.array(fitts_mt)
    slope, intercept = np.polyfit(fitts_id, fitts_mt, 1)
    residual = fitts_mt - (slope * fitts_id + intercept)
    r2 = 1 - residual.var() / fitts_mt.var()
    return {"scheduler": scheduler, "duration": motion.duration, "elapsed": elapsed, "reached": reached, "misses": misses,
            "single": single, "fractions": np.array(fractions), "fitts": (slope, intercept, r2, len(fitts_id))}


def power_law(character, scheduler):
    """The two-thirds power law on an ellipse tracked as a path: exponent of speed against radius of curvature.

    The target goes round an ellipse (12 x 6 cm, in the frontal plane in front of the right
    shoulder) at a steady phase rate, two laps of 2 s, as a path of points every 20 ms; the
    wrist's speed v and radius of curvature R on the second lap give log v = beta log R + c.
    """
    centre = place_position(character, "chest right far")
    t = np.arange(0.0, 4.0 + 1e-9, 0.02)
    phase = 2 * np.pi * t / 2.0
    path = np.c_[t, centre[0] + 0.12 * np.cos(phase), np.full_like(t, centre[1]), centre[2] + 0.06 * np.sin(phase)]
    program = MotorProgram([
        Gesture("start", [HandTarget("right", position=path[0, 1:])], hold=0.5),
        Gesture("ellipse", [HandTarget("right", path=path)], timeout=6.0),
    ])
    m = scheduler.run(program)
    start = m.targets[1].start
    lap = (m.times >= start + 2.0) & (m.times <= start + 4.0)
    x = wrist(m)[lap]
    v = np.gradient(x, m.dt, axis=0)
    acc = np.gradient(v, m.dt, axis=0)
    speed = np.linalg.norm(v, axis=1)
    radius = speed**3 / np.maximum(np.linalg.norm(np.cross(v, acc), axis=1), 1e-12)
    keep = (speed > 1e-3) & (radius < 1.0)
    beta, c = np.polyfit(np.log(radius[keep]), np.log(speed[keep]), 1)
    residual = np.log(speed[keep]) - (beta * np.log(radius[keep]) + c)
    return beta, 1 - residual.var() / np.log(speed[keep]).var(), int(keep.sum())


def posture_report(character, scheduler, n_gestures, rng):
    """Print the posture measures: limbs inside the body, mirror asymmetry, rest error."""
    programs = {"asmm demo": demo_program(character)}
    programs.update({f"examples/{f.name}": load_gesture_file(f, character)[0] for f in sorted(EXAMPLES.glob("*.yaml"))})
    program, kinds = random_gestures(character, n_gestures, rng)
    programs[f"{n_gestures} random two-hand gestures"] = program
    print("## Postures")
    print("| program | frames | with an upper arm or forearm inside the body |")
    print("|---|---:|---:|")
    motions = {}
    for name, prog in programs.items():
        motions[name] = m = scheduler.run(prog)
        inside = intrusion_frames(m)
        print(f"| {name} | {m.n_frames} | {inside.sum()} ({inside.mean() * 100:.1f} %) |")
    m = motions[f"{n_gestures} random two-hand gestures"]
    ends = [c.end - m.dt for c in m.captions]
    asym = [elbow_asymmetry(m, t) for t, k in zip(ends, kinds) if k == "mirrored"]
    rest = [max(rest_error(m, t).values()) for t, k in zip(ends, kinds) if k == "rest"]
    print(f"elbows at the end of {len(asym)} mirrored two-hand gestures, distance from mirror symmetry: "
          f"median {np.median(asym) * 100:.1f} cm, largest {np.max(asym) * 100:.1f} cm, within 5 cm: {np.mean(np.array(asym) < 0.05) * 100:.0f} %")
    demo = motions["asmm demo"]
    demo_rest = [max(rest_error(demo, c.end - demo.dt).values()) for c in demo.captions if c.text == "back to rest"]
    print(f"largest arm joint distance from rest at the end of {len(rest)} rests: {np.degrees(max(rest)):.2f} deg "
          f"(asmm demo's {len(demo_rest)} rests: {np.degrees(max(demo_rest)):.2f} deg)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=60, help="random targets besides the places")
    parser.add_argument("--gestures", type=int, default=200, help="random two-hand gestures for the posture measures")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    character = Character()
    rng = np.random.default_rng(args.seed)
    maps, _ = wrist_maps(character)
    scheduler = Scheduler(character, maps)

    # ---------------------------------------------------------------- reaches
    targets = reach_targets(character, args.random, rng)
    laws = {name: point_to_point(s, targets) for name, s in (("ASMM", scheduler), ("GSMM", Scheduler(character)))}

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

    # ---------------------------------------------------------------- expressivity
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

    for name, law in laws.items():
        print(f"## Point-to-point reaches of the right wrist ({name}, {len(targets)} reaches, seed {args.seed})")
        print(f"simulated {law['duration']:.1f} s of motion in {law['elapsed']:.1f} s")
        print(f"reached within {ARM_PARAMETERS.tolerance:g} m: {law['reached']}/{len(targets)}"
              + (f"; the others stopped {', '.join(f'{m * 100:.1f}' for m in law['misses'])} cm away" if law['misses'] else ""))
        single, fractions = law["single"], law["fractions"]
        print(f"single-peaked speed profiles: {np.mean(single) * 100:.1f} % ({sum(single)}/{len(single)})")
        print(f"time of peak speed / movement time: median {np.median(fractions):.2f}, "
              f"quartiles {np.quantile(fractions, 0.25):.2f}-{np.quantile(fractions, 0.75):.2f}")
        slope, intercept, r2, n = law["fitts"]
        print(f"Fitts: MT = {intercept:.3f} s + {slope:.3f} s/bit * log2(2D/W), R^2 = {r2:.3f} "
              f"over {n} (reach, W) pairs, W in {WIDTHS} m")
        beta, r2_power, n_power = power_law(character, law["scheduler"])
        print(f"two-thirds power law, an ellipse tracked as a path: speed ~ R^{beta:.3f} (R^2 = {r2_power:.3f}, "
              f"{n_power} samples of the second lap; people: exponent 1/3)")
        print()
    print(f"## Position and palm targets ({len(palm_targets)}: the {len(reachable_places)} reachable places of "
          f"{len(places())} x {len(PALM_ORIENTATIONS)} palms, played in that order)")
    print(f"wrist error at the end of each gesture: median {np.median(pos_err) * 1000:.1f} mm, "
          f"90th percentile {np.quantile(pos_err, 0.9) * 1000:.1f} mm")
    print(f"palm error: median {np.median(palm_err):.1f} deg, 90th percentile {np.quantile(palm_err, 0.9):.1f} deg, "
          f"within 10 deg: {np.mean(palm_err < 10) * 100:.0f} %")
    print("median palm error by orientation: " + ", ".join(f"{o} {e:.1f} deg" for o, e in by_orientation.items()))
    print()
    print(f"## Expressivity: waist right near -> shoulder right far "
          f"({np.linalg.norm(goal_place - start_place):.2f} m)")
    for name, (peak, duration, n_peaks) in expressive.items():
        print(f"{name:10s} peak wrist speed {peak:.2f} m/s, within {ARM_PARAMETERS.tolerance:g} m after {duration:.2f} s, "
              f"{n_peaks} speed peak(s)")
    print()
    posture_report(character, scheduler, args.gestures, rng)


if __name__ == "__main__":
    main()
