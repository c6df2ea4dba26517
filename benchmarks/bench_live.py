"""The live viewer's numbers: control-step time, target-to-movement latency, frames sent per second.

1. **Control step of the whole character** (two arms with their palm
   sub-loops, ten fingers, the recording) while the right hand's target moves
   on a circle about the chest (a drag, tracked) and the left hand holds a
   target: :meth:`WallClock.step_now` taken back to back, median and 99th
   percentile over 1,000 steps.  Then the steps of a gesture file with its
   hand-overs (``examples/pointing.yaml``: their synchronisation dry runs
   included), the step with the longest hand-over reported apart.
2. **Latency**: with the clock running at 50 Hz in its thread and the hand
   still, the time from :meth:`WallClock.track` (a target message) to the
   first published snapshot in which the wrist has moved 0.1 mm, 20 times.
3. **Frames per second** sent to the browsers by :class:`LiveViewer`
   (30 asked for) while the hand follows a moving target, with no browser
   and, where Chromium and selenium are installed, with one headless
   Chromium tab open (software WebGL).

The arm maps come from the cache (learned first if missing, as ``asmm demo``).

    python benchmarks/bench_live.py [--gsmm] [--no-browser]
"""

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from asmm.character.arm_controller import ArmController
from asmm.character.cache import wrist_maps
from asmm.character.stepping import step_controllers
import asmm.gestures.scheduler as scheduler_module
from asmm.character.body import Character
from asmm.gestures.gesture_file import load_gesture_file
from asmm.gestures.program import HandTarget
from asmm.gestures.scheduler import Scheduler
from asmm.gestures.targets import hand_shape, place_position
from asmm.gestures.wall_clock import WallClock

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def wrist(snapshot, character, side="right"):
    return character.arm(side).frames(snapshot.q[f"{side}_arm"])[5, :3, 3]


def circle(centre, k):
    return centre + 0.08 * np.array([np.cos(k * 0.04), 0.0, np.sin(k * 0.04)])


def step_times(character, maps):
    clock = WallClock(Scheduler(character, maps))
    chest = place_position(character, "chest right near")
    clock.give([HandTarget("left", position=place_position(character, "chest left near"), shape=hand_shape("fist"))])
    times = []
    with threadpool_limits(1):
        for k in range(1200):
            clock.track("right", circle(chest, k))
            start = time.perf_counter()
            clock.step_now()
            times.append(time.perf_counter() - start)
    t = np.array(times[200:]) * 1e3
    print(f"control step, whole character, target moving: median {np.median(t):.2f} ms, "
          f"p99 {np.percentile(t, 99):.2f} ms, max {t.max():.2f} ms ({len(t)} steps)")
    parts = {"arms": [], "fingers": []}  # where the step's time goes: the arms' and the fingers' steps timed

    def timed(controllers):
        controllers = list(controllers)
        for part, chosen in (("arms", [c for c in controllers if isinstance(c, ArmController)]),
                             ("fingers", [c for c in controllers if not isinstance(c, ArmController)])):
            start = time.perf_counter()
            step_controllers(chosen)
            parts[part].append(time.perf_counter() - start)
    scheduler_module.step_controllers = timed
    times = []
    with threadpool_limits(1):
        for k in range(1200, 1700):
            clock.track("right", circle(chest, k))
            start = time.perf_counter()
            clock.step_now()
            times.append(time.perf_counter() - start)
    scheduler_module.step_controllers = step_controllers
    arms = np.array(parts["arms"]) * 1e3
    fingers = np.array(parts["fingers"]) * 1e3
    rest = np.array(times) * 1e3 - arms - fingers
    print(f"  of which, medians: the two arms {np.median(arms):.2f} ms, the ten fingers (stepped together) {np.median(fingers):.2f} ms, "
          f"the rest (requests, recording, snapshot) {np.median(rest):.2f} ms")
    program, _ = load_gesture_file(EXAMPLES / "pointing.yaml", character)
    clock = WallClock(Scheduler(character, maps))
    clock.play(program)
    times = []
    with threadpool_limits(1):
        for _ in range(200):
            start = time.perf_counter()
            clock.step_now()
            times.append(time.perf_counter() - start)
    t = np.array(times) * 1e3
    print(f"control step, playing pointing.yaml: median {np.median(t):.2f} ms, p99 {np.percentile(t, 99):.2f} ms; "
          f"the first hand-over (wrist, palm and fingers synchronised by a dry run) {t.max():.0f} ms")


def latency(character, maps):
    chest = place_position(character, "chest right near")
    delays = []
    with WallClock(Scheduler(character, maps)) as clock:
        clock.track("right", chest)
        time.sleep(2.5)
        for i in range(20):
            goal = chest + (0.0, 0.0, 0.08 if i % 2 == 0 else 0.0)
            time.sleep(1.2)  # still again
            before = wrist(clock.snapshot(), character)
            start = time.perf_counter()
            clock.track("right", goal)
            while np.linalg.norm(wrist(clock.snapshot(), character) - before) < 1e-4:
                time.sleep(0.0002)
                if time.perf_counter() - start > 1.0:
                    break
            delays.append(time.perf_counter() - start)
        rate = clock.snapshot().rate_hz
    d = np.array(delays) * 1e3
    print(f"target message to first movement (0.1 mm): median {np.median(d):.1f} ms, max {d.max():.1f} ms "
          f"(one control period is 20 ms); control rate achieved {rate:.1f} Hz")


def frames_per_second(character, maps, browser):
    from asmm.live.server import LiveViewer

    out = Path(tempfile.mkdtemp(prefix="asmm-bench-live-"))
    try:
        with LiveViewer(character, port=0, out_dir=out) as viewer:
            viewer.start_controllers(maps)
            chest = place_position(character, "chest right near")

            def drive(seconds):
                start = time.perf_counter()
                k = 0
                while time.perf_counter() - start < seconds:
                    viewer.move_target("right", circle(chest, k))
                    k += 1
                    time.sleep(0.02)
                snap = viewer.snapshot()
                return viewer.frames_per_second, snap.rate_hz, snap.step_ms

            fps, rate, step = drive(5.0)
            print(f"frames sent, no browser: {fps:.1f} per second (30 asked); control {rate:.1f} Hz, step {step:.2f} ms")
            driver = _chromium() if browser else None
            if driver is None:
                print("frames sent with a browser open: not measured (no Chromium and selenium here, or --no-browser)")
                return
            try:
                driver.get(viewer.url)
                time.sleep(8.0)  # the page loads and draws
                fps, rate, step = drive(5.0)
                print(f"frames sent, one headless Chromium tab open: {fps:.1f} per second; control {rate:.1f} Hz, "
                      f"step {step:.2f} ms")
            finally:
                driver.quit()
    finally:
        shutil.rmtree(out, ignore_errors=True)


def _chromium():
    chromium, chromedriver = shutil.which("chromium"), shutil.which("chromedriver")
    if chromium is None or chromedriver is None:
        return None
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        return None
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1000,640",
                     "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
        options.add_argument(argument)
    return webdriver.Chrome(service=Service(chromedriver), options=options)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gsmm", action="store_true", help="the arms driven by GSMM instead of the learned maps")
    parser.add_argument("--no-browser", action="store_true", help="skip the measure with a Chromium tab open")
    args = parser.parse_args()
    character = Character()
    maps = None if args.gsmm else wrist_maps(character)[0]
    print(f"arms driven by {'GSMM' if maps is None else 'ASMM (N = 20,000)'}")
    step_times(character, maps)
    latency(character, maps)
    frames_per_second(character, maps, not args.no_browser)


if __name__ == "__main__":
    main()
