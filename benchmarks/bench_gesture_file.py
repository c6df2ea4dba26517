"""How long a large legal gesture file takes to read: many two-hand gestures, with libyaml and without.

Writes a gesture file of ``--gestures`` gestures, each with a target for both hands (``hand: both``,
the right hand's target as written and the left hand's mirrored) at one of the named places, palm
orientations and hand shapes in turn, and reads it with :func:`asmm.gestures.load_gesture_file`
(the checks of every value and the warnings included) ``--repeat`` times: with libyaml's composer,
as the library does when PyYAML has it, and with PyYAML's own, the one used where libyaml is missing.
Prints the file's size and the median read time of each.

    python benchmarks/bench_gesture_file.py [--gestures 20000] [--repeat 3]
"""

import argparse
import itertools
import statistics
import tempfile
import time
from pathlib import Path

import asmm.gestures.yaml_nodes as yaml_nodes
from asmm.gestures import load_gesture_file
from asmm.gestures.targets import HAND_SHAPES, PALM_ORIENTATIONS, PLACE_DEPTHS, PLACE_HEIGHTS


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gestures", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    places = [f"{h} right {d}" for h in PLACE_HEIGHTS for d in PLACE_DEPTHS]
    targets = itertools.cycle(itertools.product(places, PALM_ORIENTATIONS, HAND_SHAPES))
    lines = ["name: many two-hand gestures", "gestures:"]
    for i, (place, palm, shape) in zip(range(args.gestures), targets):
        lines.append(f"  - {{name: g{i}, targets: [{{hand: both, place: {place}, palm: {palm}, shape: {shape}}}]}}")
    with tempfile.TemporaryDirectory(prefix="asmm-bench-gestures-") as tmp:
        path = Path(tmp) / "many.yaml"
        path.write_text("\n".join(lines) + "\n")
        print(f"{args.gestures:,} two-hand gestures, {path.stat().st_size:,} bytes; "
              f"libyaml {'available' if yaml_nodes._FAST_LOADER is not None else 'missing'}")
        print()
        print("| composer | gestures read | median read time [s] |")
        print("|---|---:|---:|")
        fast = yaml_nodes._FAST_LOADER
        for label, loader in (("libyaml (`yaml.CSafeLoader`)", fast), ("PyYAML's own", None)):
            if label.startswith("libyaml") and fast is None:
                continue
            yaml_nodes._FAST_LOADER = loader
            try:
                times = []
                for _ in range(args.repeat):
                    started = time.perf_counter()
                    program, _warnings = load_gesture_file(path)
                    times.append(time.perf_counter() - started)
            finally:
                yaml_nodes._FAST_LOADER = fast
            print(f"| {label} | {len(program.gestures):,} | {statistics.median(times):.2f} |", flush=True)


if __name__ == "__main__":
    main()
