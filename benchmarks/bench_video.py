"""Time the demo's MP4 and GIF drawn by one worker process per core against one process.

Plays ``asmm demo``'s program (the cached wrist maps), then writes its MP4 and GIF with
``asmm.render.write_videos`` twice: with the frames drawn in this process alone, and by the
worker processes (the default); prints both times, their ratio and whether the GIFs are the same
byte for byte; and how tall the right hand is in the front view (the vertical extent of its wrist,
finger joints and finger tips, in pixels) hanging at rest and at the median over the demo's frames.
``--size WxH`` sets the frame size (default: the library's).

    python benchmarks/bench_video.py
    python benchmarks/bench_video.py --size 640x480
"""

import argparse
import tempfile
import time
from pathlib import Path

from asmm.animation import demo_program
from asmm.character.body import Character
from asmm.character.cache import wrist_maps
from asmm.gestures.scheduler import Scheduler
from asmm.render import video, write_videos


def timed(motion, folder: Path, name: str, size) -> float:
    start = time.perf_counter()
    write_videos(motion, folder / f"{name}.mp4", folder / f"{name}.gif", size=size)
    return time.perf_counter() - start


def hand_heights(motion, size) -> tuple[float, float]:
    """Vertical extent [px] of the right hand in the front view: at the first frame (rest) and the median over frames."""
    import numpy as np

    character = motion.character
    camera = video._Player(motion, size, "front").renderer.camera
    frames = motion.bone_frames()
    tips = character.limb_tips(frames)
    names = ["right_wrist"] + [b.name for b in character.bones if b.name.startswith("right_") and b.chain != "right_arm"]
    points = np.stack([frames[name][:, :3, 3] for name in names] + [tips[name] for name in names if name in tips], axis=1)
    heights = []
    for k in range(0, points.shape[0], 5):
        xy, _ = camera.project(points[k])
        heights.append(float(np.ptp(xy[:, 1])))
    return heights[0], float(np.median(heights))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="x".join(map(str, video.DEFAULT_SIZE)), help="WxH [px]")
    size = tuple(int(v) for v in parser.parse_args().size.split("x"))
    character = Character()
    maps, _ = wrist_maps(character)
    motion = Scheduler(character, maps).run(demo_program(character))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        parallel_frames = video._PARALLEL_FRAMES
        video._PARALLEL_FRAMES = 10**9  # one process
        one = timed(motion, folder, "one", size)
        video._PARALLEL_FRAMES = parallel_frames
        workers = timed(motion, folder, "workers", size)
        same = (folder / "one.gif").read_bytes() == (folder / "workers.gif").read_bytes()
    frames = len(video._frame_times(motion, 25))
    w, h = size
    print(f"demo: {motion.duration:.1f} s of motion, {frames} frames at {w}x{h} (MP4 25 fps, GIF half size and rate)")
    print(f"one process: {one:.2f} s ({frames / one:.0f} frames/s)")
    rest, median = hand_heights(motion, size)
    print(f"right hand in the front view: {rest:.0f} px tall at rest, {median:.0f} px at the median over the demo")
    print(f"worker processes: {workers:.2f} s ({frames / workers:.0f} frames/s), {one / workers:.2f} x faster; "
          f"GIFs identical: {same}")


if __name__ == "__main__":
    main()
