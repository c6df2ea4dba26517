"""Wall time of ``asmm demo``: a first run (both arm maps learned) and a later run (maps from the cache).

Runs the installed ``asmm`` command twice in a fresh temporary cache folder
and output folder, as a newcomer would, and prints both wall times (process
start-up and imports included).

    python benchmarks/bench_demo.py
"""

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main():
    asmm = Path(sys.executable).with_name("asmm")
    command = [str(asmm)] if asmm.exists() else [sys.executable, "-m", "asmm.cli"]
    work = Path(tempfile.mkdtemp(prefix="asmm-bench-demo-"))
    try:
        times = []
        for label in ("first run (learns both arm maps)", "later run (maps from the cache)"):
            start = time.perf_counter()
            subprocess.run(command + ["demo", "--out", str(work / "out"), "--cache-dir", str(work / "cache")],
                           check=True, stdout=subprocess.DEVNULL)
            times.append(time.perf_counter() - start)
            print(f"{label}: {times[-1]:.1f} s")
        files = sorted(p.name for p in (work / "out").iterdir())
        print(f"wrote {len(files)} files: {', '.join(files)}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
