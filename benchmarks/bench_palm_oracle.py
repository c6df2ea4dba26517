"""The palm errors the arm's joint ranges impose: the palm oracle over the places and orientations of bench_motion.py.

For each of the 120 palm targets of ``benchmarks/bench_motion.py`` (the 20
places within 95 % of the right wrist's reach times the six named palm
orientations) it asks :func:`asmm.experiments.palm_oracle.palm_oracle` for
the smallest palm error any posture of the right arm within the AAOS joint
ranges (:data:`asmm.character.arm.ARM_RANGES_DEG`) reaches with the
wrist centre at the place, and which joint limits that best posture presses
against.  It prints

* the table: oracle error, wrist error and the limits pressed, per pair;
* a summary per orientation: median oracle error, how many pairs the oracle
  itself cannot bring within 5 deg, and the limits pressed in those;
* for each limit pressed in those pairs, the anatomical range behind it and
  what widening that one range by ``--widen`` degrees would give (the oracle
  run again with the wider limit), then every limit a pair presses widened
  together;
* the places the wrist cannot reach at all within the ranges;
* with ``--play``, the character against the oracle: the 120 targets played
  as ``bench_motion.py`` plays them (scheduler, learned wrist maps, body
  volumes, in that order, each from where the previous one ended), the palm
  error at the end of each gesture, and how many pairs come within 5 deg of
  the oracle; with, for the pairs that do not, the *swivel oracle*
  (:func:`asmm.experiments.palm_oracle.swivel_oracle`: the best the palm
  sub-loop can reach from the arm's final posture by the swivel and the
  distal joints, the wrist where it is), which tells a miss of the palm
  sub-loop from a posture the wrist's path decided (the other decomposition
  of the shoulder) and from the body's volumes (the oracles consider only the
  joint ranges);
* the runtime.

Body volumes are not considered, only the joint ranges: an error of the
controllers above the oracle's is theirs, not the arm's.

    python benchmarks/bench_palm_oracle.py [--starts 24] [--seed 0] [--widen 10] [--play]
"""

import argparse
import time
from collections import Counter

import numpy as np

from asmm.character.arm import ARM_JOINT_NAMES, ARM_RANGES_DEG
from asmm.character.body import Character
from asmm.experiments.palm_oracle import WRIST_TOLERANCE, oracle_table, palm_oracle, reachable_places, swivel_oracle
from asmm.gestures.targets import PALM_ORIENTATIONS, palm_direction, place_position

#: A pair the oracle cannot bring within this palm error [deg] is "unreachable".
THRESHOLD = 5.0
#: The motion that reaches each end of a joint's range (negative end, positive end), as in presets.py.
MOTIONS = {
    "shoulder_flexion": ("extension", "flexion"),
    "shoulder_abduction": ("adduction", "abduction"),
    "shoulder_rotation": ("external rotation", "internal rotation"),
    "elbow_flexion": ("full extension", "flexion"),
    "forearm_pronation": ("supination", "pronation"),
    "wrist_flexion": ("extension", "flexion"),
    "wrist_deviation": ("ulnar deviation", "radial deviation"),
}


def describe(limit) -> str:
    """``"forearm_pronation at its upper limit (pronation 80 deg, AAOS range -80..80)"``."""
    name, which = limit
    lo, hi = ARM_RANGES_DEG[ARM_JOINT_NAMES.index(name)]
    motion = MOTIONS[name][which == "upper"]
    return f"{name} at its {which} limit ({motion} {abs(hi if which == 'upper' else lo):g} deg, AAOS range {lo:g}..{hi:g})"


def short(limits) -> str:
    return ", ".join(f"{name} {which}" for name, which in limits) or "-"


def widened(arm, limits, degrees):
    """(lower, upper) of ``arm`` with each of ``limits`` ((joint name, "lower" or "upper")) moved ``degrees`` outwards."""
    lower, upper = arm.lower.copy(), arm.upper.copy()
    for name, which in limits:
        i = arm.joint_names.index(name)
        if which == "lower":
            lower[i] -= np.radians(degrees)
        else:
            upper[i] += np.radians(degrees)
    return lower, upper


def oracle_with(character, pairs, limits_of, degrees, starts, seed):
    """Oracle errors [deg] of ``pairs`` (rows) with the limits ``limits_of(row)`` widened by ``degrees``."""
    arm = character.arm("right")
    errors = []
    for k, r in enumerate(pairs):
        best = palm_oracle(character, "right", place_position(character, r.place), palm_direction(r.orientation),
                           starts=starts, rng=seed + k, limits=widened(arm, limits_of(r), degrees))
        errors.append(best.palm_error)
    return errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--starts", type=int, default=24, help="random starts of each oracle call, besides the zero pose")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--widen", type=float, default=10.0, help="how far to widen a pressed limit [deg]")
    parser.add_argument("--play", action="store_true", help="also play the targets with the character and compare")
    args = parser.parse_args()
    character = Character()
    places = reachable_places(character, "right")

    start = time.perf_counter()
    rows = oracle_table(character, "right", places, list(PALM_ORIENTATIONS), starts=args.starts, rng=args.seed)
    oracle_time = time.perf_counter() - start

    print(f"## Palm oracle, right arm: {len(places)} reachable places x {len(PALM_ORIENTATIONS)} orientations "
          f"({args.starts} random starts + the zero pose each, seed {args.seed})")
    print()
    print("| place | palm | oracle error [deg] | wrist error [mm] | limits pressed |")
    print("| --- | --- | ---: | ---: | --- |")
    for r in rows:
        flag = "" if r.wrist_error < WRIST_TOLERANCE else " (wrist out of reach)"
        print(f"| {r.place} | {r.orientation} | {r.palm_error:.1f} | {r.wrist_error * 1000:.3f}{flag} | {short(r.limiting)} |")

    print()
    print(f"## Summary by orientation (unreachable: oracle error > {THRESHOLD:g} deg)")
    print()
    print("| palm | median oracle error [deg] | unreachable | of which wrist out of reach "
          "| limits pressed in the unreachable pairs (pairs) |")
    print("| --- | ---: | ---: | ---: | --- |")
    unreachable = [r for r in rows if r.palm_error > THRESHOLD]
    for name in PALM_ORIENTATIONS:
        mine = [r for r in rows if r.orientation == name]
        bad = [r for r in mine if r.palm_error > THRESHOLD]
        counts = Counter(limit for r in bad for limit in r.limiting)
        pressed = "; ".join(f"{n} at its {w} limit ({k})" for (n, w), k in counts.most_common()) or "-"
        out = sum(r.wrist_error >= WRIST_TOLERANCE for r in bad)
        print(f"| {name} | {np.median([r.palm_error for r in mine]):.1f} | {len(bad)}/{len(mine)} | {out} | {pressed} |")
    print(f"all: median {np.median([r.palm_error for r in rows]):.1f} deg, "
          f"90th percentile {np.quantile([r.palm_error for r in rows], 0.9):.1f} deg, unreachable {len(unreachable)}/{len(rows)} "
          f"({sum(r.wrist_error >= WRIST_TOLERANCE for r in unreachable)} of them at places the wrist cannot reach)")

    print()
    print(f"## The ranges that limit the {len(unreachable)} unreachable pairs, and widening each by {args.widen:g} deg")
    print()
    start = time.perf_counter()
    counts = Counter(limit for r in unreachable for limit in r.limiting)
    print(f"| limit | pairs | median oracle error [deg] | with the range {args.widen:g} deg wider: median [deg] "
          f"| within {THRESHOLD:g} deg then |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for n, (limit, k) in enumerate(counts.most_common()):
        mine = [r for r in unreachable if limit in r.limiting]
        after = oracle_with(character, mine, lambda r, limit=limit: [limit], args.widen, args.starts, args.seed + 1000 * (n + 1))
        print(f"| {describe(limit)} | {k} | {np.median([r.palm_error for r in mine]):.1f} | {np.median(after):.1f} "
              f"| {sum(e <= THRESHOLD for e in after)}/{k} |")
    after = oracle_with(character, unreachable, lambda r: r.limiting, args.widen, args.starts,
                        args.seed + 1000 * (len(counts) + 1))
    print(f"| every limit a pair presses, together | {len(unreachable)} | "
          f"{np.median([r.palm_error for r in unreachable]):.1f} | {np.median(after):.1f} "
          f"| {sum(e <= THRESHOLD for e in after)}/{len(unreachable)} |")
    widen_time = time.perf_counter() - start
    print("the ranges that stop the palm, most often first: " + "; ".join(
        f"{MOTIONS[name][which == 'upper']} of {name} {abs(ARM_RANGES_DEG[ARM_JOINT_NAMES.index(name)][which == 'upper']):g} deg "
        f"({k} of {len(unreachable)} pairs)" for (name, which), k in counts.most_common()))
    without = [r for r in unreachable if not r.limiting]
    if without:
        print(f"pairs above {THRESHOLD:g} deg with no limit pressed: " + ", ".join(f"{r.place} / {r.orientation}" for r in without))

    out = sorted({r.place for r in rows if r.wrist_error >= WRIST_TOLERANCE})
    print()
    if out:
        print("## Places the wrist cannot reach within the joint ranges (the palm errors above are then with the wrist "
              "as near as the ranges allow)")
        print()
        for place in out:
            mine = [r for r in rows if r.place == place]
            common = set.intersection(*(set(r.limiting) for r in mine))
            print(f"- {place}: {min(r.wrist_error for r in mine) * 1000:.1f} mm short; "
                  f"held by {'; '.join(describe(limit) for limit in sorted(common)) or 'no single limit'}")
    else:
        print("The wrist reaches every place within the joint ranges.")
    play_time = play(character, rows) if args.play else 0.0
    print()
    print(f"runtime: oracle table {oracle_time:.1f} s ({oracle_time / len(rows) * 1000:.0f} ms a pair), "
          f"widened ranges {widen_time:.1f} s" + (f", playing and swivel oracles {play_time:.1f} s" if args.play else ""))


def play(character, rows):
    """Play the pairs of ``rows`` with the character (as bench_motion.py) and print how near the oracle it comes."""
    from asmm.character.cache import wrist_maps
    from asmm.gestures.program import Gesture, HandTarget, MotorProgram
    from asmm.character.swivel import SwivelPosture
    from asmm.gestures.scheduler import Scheduler
    from asmm.character.volumes import OBSTACLE_PARTS, body_ellipsoids

    start = time.perf_counter()
    maps, _ = wrist_maps(character)
    program = MotorProgram([
        Gesture(f"{r.place}, palm {r.orientation}", [HandTarget("right", position=place_position(character, r.place),
                                                                 palm=palm_direction(r.orientation), sync="t")], hold=1.0)
        for r in rows
    ])
    motion = Scheduler(character, maps).run(program)
    palms, angles = motion.palm_normals("right"), motion.q["right_arm"]
    errors, finals = [], []
    for r, caption in zip(rows, motion.captions):
        i = int(np.searchsorted(motion.times, caption.end, side="right")) - 1  # the gesture's last sample
        errors.append(float(np.degrees(np.arccos(np.clip(palms[i] @ palm_direction(r.orientation), -1.0, 1.0)))))
        finals.append(angles[i])
    errors = np.array(errors)
    oracle = np.array([r.palm_error for r in rows])
    near = errors <= oracle + THRESHOLD
    print()
    print(f"## The character against the oracle ({len(rows)} targets played in the order above, as bench_motion.py)")
    print()
    print(f"| palm | character (median) [deg] | oracle (median) [deg] | within {THRESHOLD:g} deg of the oracle |")
    print("| --- | ---: | ---: | ---: |")
    for name in PALM_ORIENTATIONS:
        mine = [k for k, r in enumerate(rows) if r.orientation == name]
        print(f"| {name} | {np.median(errors[mine]):.1f} | {np.median(oracle[mine]):.1f} | {near[mine].sum()}/{len(mine)} |")
    print(f"all: within {THRESHOLD:g} deg of the oracle {near.sum()}/{len(rows)} ({near.mean() * 100:.1f} %), "
          f"palm within 10 deg {np.mean(errors < 10.0) * 100:.1f} %, median {np.median(errors):.1f} deg")
    print()
    print("| place | palm | character [deg] | oracle [deg] | swivel oracle from the character's posture [deg] | why |")
    print("| --- | --- | ---: | ---: | ---: | --- |")
    arm = character.arm("right")
    posture = SwivelPosture(arm, body_ellipsoids(character.height, OBSTACLE_PARTS), character.height)
    for k in np.flatnonzero(~near):
        r = rows[k]
        mine = swivel_oracle(character, "right", finals[k], palm_direction(r.orientation)).palm_error
        crowded = posture.clearance(finals[k], arm.frames(finals[k])) < posture.clearance_margin
        why = (("the body: a limb within its clearance, the swivel kept off" if crowded else "the palm sub-loop")
               if errors[k] > mine + THRESHOLD else
               "the shoulder's decomposition (the wrist's path)" if mine > r.palm_error + THRESHOLD else "-")
        print(f"| {r.place} | {r.orientation} | {errors[k]:.1f} | {r.palm_error:.1f} | {mine:.1f} | {why} |")
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
