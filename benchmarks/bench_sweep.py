"""Wall time of a reduced ``asmm sweep`` with 1 and 2 workers: the process pool and a local Dask cluster.

Usage::

    python benchmarks/bench_sweep.py            # [--repeat 2] [--workers 1,2]

Runs ``asmm sweep --quick --param direction_weight=0.5,1,2,4 --param n_neighbors=20,40`` (8 settings
x 2 runs = 16 points, each a learning to N = 2,000 and its evaluation on 40 targets at N = 500, 1,000
and 2,000) into a fresh folder for each mode, and prints a Markdown table: the wall time, the CPU
time of the command and its workers, and the load average of the machine just before (other work
on the machine slows the run down and takes cores the workers would use).  Every mode writes the
same ``sweep.csv``, which is checked.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMAND = ["sweep", "--quick", "--param", "direction_weight=0.5,1,2,4", "--param", "n_neighbors=20,40"]


def run(mode: list, out: Path) -> tuple[float, float]:
    """Wall and CPU seconds of one ``asmm sweep`` (the CPU time of its worker processes included)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "asmm.cli", *COMMAND, *mode, "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2, help="runs of each mode (default 2)")
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2)")
    args = parser.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    modes = [(f"process pool, {w} worker{'s' * (w > 1)}", ["--workers", str(w)]) for w in counts]
    modes += [(f"Dask LocalCluster, {w} worker{'s' * (w > 1)}", ["--dask-address", "local", "--workers", str(w)])
              for w in counts]
    print(f"machine: {os.cpu_count()} cores; command: asmm {' '.join(COMMAND)} MODE --out DIR")
    print()
    print("| mode | run | load average before (1 min) | wall [s] | CPU, command and workers [s] |")
    print("|---|---:|---:|---:|---:|")
    tables = set()
    with tempfile.TemporaryDirectory() as scratch:
        for repeat in range(args.repeat):
            for label, mode in modes:
                out = Path(scratch) / f"{repeat}-{label.replace(' ', '_').replace(',', '')}"
                load = os.getloadavg()[0]
                wall, cpu = run(mode, out)
                tables.add((out / "sweep.csv").read_text())
                print(f"| {label} (`{' '.join(mode)}`) | {repeat + 1} | {load:.2f} | {wall:.1f} | {cpu:.1f} |", flush=True)
    print()
    print("every mode wrote the same sweep.csv" if len(tables) == 1 else f"ERROR: {len(tables)} different tables")


if __name__ == "__main__":
    main()
