"""How fast, and in how much memory, the command refuses a render too long and a zip-bomb map file.

Runs the installed ``asmm`` command (process start-up and imports included), ``--repeat`` times
each, and prints its exit status, wall time and peak resident memory, measured as the test
measures them (``ru_maxrss`` from ``os.wait4`` in a small starter process: measured from this one,
the command's peak would include this process's, as an exec keeps the high-water mark of the
process it replaces):

* ``asmm animate long.yaml --gsmm --fps 120 --size 4096x4096``: a file of 100 gestures held 5 s
  each, refused from the gestures' holds before the motion is played (as in
  ``tests/test_hardening.py::test_a_long_render_is_refused_before_any_work_without_yes``);
* ``asmm reach --model bomb.npz --target 0.3 0.2 0.1``: a 3 MB map file whose ``inputs.npy`` is a
  deflate stream of 3 GiB of zeros, a well-formed archive with the right CRC, built by the builder
  of ``test_a_3_mb_zip_bomb_through_the_command_is_refused_in_bounded_time_and_memory``
  (``tests/test_hardening.py``; the zeros never held in memory);
* the same reach on the valid 100-sample map the bomb is made from, for comparison.

Then, for the bound on a map file's declared size (``asmm.control.learned_map.MAX_COMPRESSION``),
how much learned maps of the arm compress: the bytes their entries declare uncompressed against
the file's size, for each size of ``--sizes``.

    python benchmarks/bench_refusals.py [--repeat 3] [--sizes 100,10000,85000]
"""

import argparse
import sys
import tempfile
import zipfile
from pathlib import Path

from asmm import human_arm
from asmm.control import LearningSettings, learn_asmm_map

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_hardening import _measured, _zip_bomb  # noqa: E402 -- the test's own bomb and starter process


def measured(command: list, stderr_path: Path) -> tuple[int, float, float]:
    """Exit status, wall time [s] and peak resident memory [MB] of ``command``, as the test measures it."""
    status, took, peak = _measured(command, stderr_path)
    return status, took, peak / 1e6


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", default="100,10000,85000", help="map sizes N whose compression is measured")
    args = parser.parse_args()
    asmm = Path(sys.executable).with_name("asmm")
    command = [str(asmm)] if asmm.exists() else [sys.executable, "-m", "asmm.cli"]
    with tempfile.TemporaryDirectory(prefix="asmm-bench-refusals-") as tmp:
        tmp = Path(tmp)
        long = tmp / "long.yaml"
        lines = ["name: long", "gestures:"]
        lines += [f"  - {{name: g{i}, hold: 5, targets: [{{hand: right, place: chin}}]}}" for i in range(100)]
        long.write_text("\n".join(lines) + "\n")
        valid = learn_asmm_map(human_arm(), LearningSettings(n_samples=100), rng=0).save(tmp / "m.npz")
        bomb = tmp / "bomb.npz"
        declared = _zip_bomb(bomb, valid)
        print(f"bomb.npz: {bomb.stat().st_size:,} bytes declaring {declared:,} bytes uncompressed")
        cases = [
            ("render refused: 100 gestures held 5 s, 120 frames/s, 4096x4096",
             ["animate", str(long), "--gsmm", "--fps", "120", "--size", "4096x4096", "--out", str(tmp / "out")]),
            ("zip bomb refused: asmm reach --model bomb.npz", ["reach", "--model", str(bomb), "--target", "0.3", "0.2", "0.1"]),
            ("a reach on the valid 100-sample map", ["reach", "--model", str(valid), "--target", "0.3", "0.2", "0.1"]),
        ]
        print()
        print("| command | exit status | wall [s] | peak memory [MB] |")
        print("|---|---:|---:|---:|")
        messages = {}
        for label, argv in cases:
            for _ in range(args.repeat):
                status, took, peak = measured([*command, *argv], tmp / "err.txt")
                messages[label] = (tmp / "err.txt").read_text().strip()
                print(f"| {label} | {status} | {took:.2f} | {peak:.0f} |", flush=True)
        print()
        for label, message in messages.items():
            if message:
                print(f"{label}:\n  {message.replace(str(tmp) + '/', '')}")
        print()
        print("| N | file [bytes] | declared uncompressed [bytes] | ratio |")
        print("|---:|---:|---:|---:|")
        for n in (int(v) for v in args.sizes.split(",")):
            path = learn_asmm_map(human_arm(), LearningSettings(n_samples=n), rng=0).save(tmp / f"map-{n}.npz")
            with zipfile.ZipFile(path) as archive:
                size = sum(info.file_size for info in archive.infolist())
            print(f"| {n:,} | {path.stat().st_size:,} | {size:,} | {size / path.stat().st_size:.2f} |", flush=True)


if __name__ == "__main__":
    main()
