"""How often an output folder is missing while runs swap their outputs in: one exchange against two renames.

Writes ``--swaps`` runs' outputs into the same folder with :func:`asmm.fileio.fresh_folder` (each a
fresh folder swapped in whole) while a second process looks at the folder as fast as it can and
counts the looks that do not find it. Once with the swap as the library makes it on Linux (one
``renameat2`` with ``RENAME_EXCHANGE``), once with the exchange turned off (``_renameat2`` made to
return None, as on a system without it), when the swap falls back to two renames. As in
``tests/test_hardening.py::test_the_swap_exchanges_the_folders_at_once``.

    python benchmarks/bench_swap.py [--swaps 300]
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from asmm import fileio
from asmm.fileio import exchange, fresh_folder

WATCHER = ("import os, sys\n"
           "out, stop = sys.argv[1], sys.argv[2]\n"
           "print('ready', flush=True)\n"
           "looks = missing = 0\n"
           "while not os.path.exists(stop):\n"
           "    looks += 1\n"
           "    missing += not os.path.isdir(out)\n"
           "print(looks, missing, flush=True)\n")


def _owned(name: str) -> bool:
    return name.endswith(".txt")


def watch(folder: Path, swaps: int) -> tuple[int, int, float]:
    """Looks, looks that found no folder, and the seconds of ``swaps`` swaps into ``folder/out``."""
    out, stop = folder / "out", folder / "stop"
    with fresh_folder(out, _owned) as work:  # the folder exists before the watcher looks
        (work / "a.txt").write_text("0")
    watcher = subprocess.Popen([sys.executable, "-c", WATCHER, str(out), str(stop)], stdout=subprocess.PIPE, text=True)
    assert watcher.stdout.readline().strip() == "ready"
    started = time.perf_counter()
    for i in range(swaps):
        with fresh_folder(out, _owned) as work:
            (work / "a.txt").write_text(str(i))
    took = time.perf_counter() - started
    stop.touch()
    looks, missing = (int(v) for v in watcher.stdout.readline().split())
    watcher.wait()
    return looks, missing, took


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--swaps", type=int, default=300)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="asmm-bench-swap-") as tmp:
        probe = Path(tmp) / "probe"
        (probe / "a").mkdir(parents=True)
        (probe / "b").mkdir()
        available = exchange(probe / "a", probe / "b")
        print(f"renameat2 with RENAME_EXCHANGE on this system: {'yes' if available else 'no'}")
        print()
        print("| swap | swaps | looks | looks that found no folder | seconds of the swaps |")
        print("|---|---:|---:|---:|---:|")
        modes = [("one exchange (the library's)", None), ("two renames (exchange turned off)", lambda: None)]
        original = fileio._renameat2
        for i, (label, replacement) in enumerate(modes):
            if replacement is None and not available:
                print(f"| {label} | not available here | | | |")
                continue
            if replacement is not None:
                fileio._renameat2 = replacement
            try:
                folder = Path(tmp) / str(i)
                folder.mkdir()
                looks, missing, took = watch(folder, args.swaps)
            finally:
                fileio._renameat2 = original
            print(f"| {label} | {args.swaps} | {looks:,} | {missing:,} | {took:.2f} |", flush=True)


if __name__ == "__main__":
    main()
