"""Wall time of ``asmm demo``: a first run (both arm maps learned) and a later run (maps from the cache).

Runs the installed ``asmm`` command twice in a fresh temporary cache folder
and output folder, as a newcomer would, and prints both wall times (process
start-up and imports included), the learning times the command reports, and
the length of the motion and of its video.

    python benchmarks/bench_demo.py
"""

import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import imageio.v3 as iio


def main():
    asmm = Path(sys.executable).with_name("asmm")
    command = [str(asmm)] if asmm.exists() else [sys.executable, "-m", "asmm.cli"]
    work = Path(tempfile.mkdtemp(prefix="asmm-bench-demo-"))
    try:
        times = []
        for label in ("first run (learns both arm maps)", "later run (maps from the cache)"):
            start = time.perf_counter()
            done = subprocess.run(command + ["demo", "--out", str(work / "out"), "--cache-dir", str(work / "cache")],
                                  check=True, stdout=subprocess.PIPE, text=True)
            times.append(time.perf_counter() - start)
            print(f"{label}: {times[-1]:.1f} s")
            for line in done.stdout.splitlines():
                if line.startswith("learned the"):
                    print(f"  {line}")
        files = sorted(p.name for p in (work / "out").iterdir())
        summary = json.loads((work / "out" / "summary.json").read_text())
        frames = len(iio.imread(work / "out" / "motion.mp4"))
        print(f"motion: {summary['duration_s']} s at {summary['control_rate_hz']:g} Hz, a {frames}-frame MP4")
        print(f"wrote {len(files)} files: {', '.join(files)}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
