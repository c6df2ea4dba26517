"""Calibrate the render estimate of ``asmm demo`` and ``asmm animate``: seconds and bytes per frame by size.

Plays the demo's program with GSMM (no map to learn), then writes the MP4 and GIF of its first
``--seconds`` seconds with ``asmm.render.write_videos`` (the worker processes, as the commands do)
at each size of ``--sizes``, and prints the time and the bytes per frame and per megapixel
frame, beside what :func:`asmm.estimates.render_estimate` expects. The constants
``asmm.estimates.RENDER_SECONDS`` and ``FILE_BYTES`` come from these numbers (see
docs/reliability.md).

    python benchmarks/bench_render_estimate.py
    python benchmarks/bench_render_estimate.py --sizes 540x720,2160x2880 --seconds 2
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from asmm.animation import demo_program
from asmm.character.body import Character
from asmm.estimates import render_estimate
from asmm.gestures.scheduler import Scheduler
from asmm.render import write_videos


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="270x360,540x720,1080x1440,2160x2880", help="comma-separated WxH [px]")
    parser.add_argument("--seconds", type=float, default=4.0, help="seconds of the demo's motion to render")
    parser.add_argument("--fps", type=int, default=25)
    args = parser.parse_args()
    character = Character()
    motion = Scheduler(character).run(demo_program(character))
    part = motion.slice(0.0, args.seconds)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for text in args.sizes.split(","):
            size = tuple(int(v) for v in text.split("x"))
            mp4, gif = Path(tmp) / "v.mp4", Path(tmp) / "v.gif"
            start = time.perf_counter()
            write_videos(part, mp4, gif, fps=args.fps, size=size)
            took = time.perf_counter() - start
            frames = int(np.floor(part.duration * args.fps + 1e-9)) + 1
            megapixels = size[0] * size[1] / 1e6
            guess = render_estimate(part.duration, args.fps, size, gif=True, stills=0)
            rows.append((text, frames, took, mp4.stat().st_size, gif.stat().st_size, megapixels, guess))
    print(f"{args.seconds:g} s of the demo's motion at {args.fps} frames/s, MP4 and GIF:")
    print("| size | frames | time [s] | frames/s | s per frame | MP4 bytes per frame | GIF bytes per frame "
          "| estimated time [s] | estimated bytes |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for text, frames, took, mp4_bytes, gif_bytes, mp, guess in rows:
        print(f"| {text} | {frames} | {took:.2f} | {frames / took:.1f} | {took / frames:.4f} "
              f"| {mp4_bytes / frames:,.0f} | {gif_bytes / frames:,.0f} | {guess.seconds:.1f} "
              f"| {guess.bytes:,} (measured {mp4_bytes + gif_bytes:,}) |")


if __name__ == "__main__":
    main()
