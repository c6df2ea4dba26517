import numpy as np
import pytest

import imageio.v3 as iio

from asmm.character.body import Character
from asmm.errors import InvalidInputError
from asmm.motion import Caption, Motion, TargetMark
from asmm.render import (
    plot_errors,
    plot_expressivity,
    plot_speed_profiles,
    render_frame,
    render_frames,
    write_png,
    write_video,
)

SIZE = (160, 120)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _raised(chain, fractions):
    """A pose of ``chain`` at the given fractions of its joint ranges (0 = lower limit, 1 = upper)."""
    return chain.lower + np.asarray(fractions) * (chain.upper - chain.lower)


def _motion(n=50, dt=0.02, with_errors=False, speedup=1.0):
    c = Character()
    times = np.arange(n) * dt
    s = (0.5 - 0.5 * np.cos(np.pi * times / times[-1]))[:, None]
    q = {name: np.zeros((n, chain.n_dof)) for name, chain in c.chains.items()}
    arm = c.chains["right_arm"]
    raised = _raised(arm, [0.5, 0.25, 0.55, 0.4, 0.5, 0.5, 0.6])  # forward and up, elbow bent
    q["right_arm"] = s * raised
    for finger in ("index", "middle", "ring", "little"):
        chain = c.chains[f"right_{finger}"]
        q[f"right_{finger}"] = s * np.clip(np.radians([0, 60, 70, 30]), chain.lower, chain.upper)
    target = arm.frames(raised)[-1, :3, 3]
    errors = {}
    if with_errors:
        errors = {name: 0.1 * np.exp(-5 * times) for name in c.chains}
        errors["right_index"] = np.where(times < 0.2, np.nan, 0.05 * np.exp(-3 * times))
    return Motion(
        c,
        times / speedup,
        q,
        targets=[TargetMark("right_arm", 0.0, times[-1] / speedup, target, "chest right", reached_at=0.8 / speedup)],
        captions=[Caption(0.0, times[-1] / speedup, "reach: chest right")],
        errors=errors,
    )


@pytest.fixture(scope="module")
def motion():
    return _motion()


def _no_leftovers(folder, keep):
    return sorted(p.name for p in folder.iterdir() if p.name not in keep) == []


# ---------------------------------------------------------------------- frames
def test_render_frame_is_a_coloured_rgb_image_of_the_requested_size(motion):
    image = render_frame(motion, 0.5, size=SIZE)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    colours = np.unique(image.reshape(-1, 3), axis=0)
    assert len(colours) > 500  # shaded limbs, floor, backdrop: not a blank picture
    assert image.std() > 10
    wide = render_frame(motion, 0.5, size=(90, 40))
    assert wide.shape == (40, 90, 3)


def test_raised_arm_changes_the_picture_where_the_right_arm_is(motion):
    rest = render_frame(motion, motion.times[0], size=SIZE).astype(int)
    raised = render_frame(motion, motion.times[-1], size=SIZE).astype(int)
    changed = np.any(np.abs(raised - rest) > 12, axis=2)
    assert changed.mean() > 0.01  # the arm moved on the picture
    assert changed.mean() < 0.5  # ... and the still parts stayed put
    # the camera is on the character's right: its right arm is in the left half of the picture
    columns = np.nonzero(changed)[1]
    assert columns.mean() < SIZE[0] / 2
    # the clock in the top-right corner changed, but not the legend in the top-left corner
    assert not changed[:12, :40].any()


def test_times_outside_the_motion_show_its_first_and_last_picture(motion):
    first = render_frame(motion, motion.times[0], size=SIZE)
    last = render_frame(motion, motion.times[-1], size=SIZE)
    assert np.array_equal(render_frame(motion, -5.0, size=SIZE), first)
    assert np.array_equal(render_frame(motion, motion.times[-1] + 5.0, size=SIZE), last)


def test_render_frames_resamples_at_the_frame_rate(motion):
    frames = list(render_frames(motion, fps=10, size=(64, 48)))
    assert len(frames) == 10  # 0.98 s at 10 fps: frames at 0.0 .. 0.9 s
    assert all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[-1])


def test_target_marker_is_drawn(motion):
    bare = Motion(motion.character, motion.times, motion.q, captions=motion.captions)
    with_target = render_frame(motion, 0.3, size=SIZE).astype(int)
    without = render_frame(bare, 0.3, size=SIZE).astype(int)
    assert np.any(np.abs(with_target - without) > 30)


# ---------------------------------------------------------------------- files
def test_write_png(motion, tmp_path):
    path = write_png(motion, tmp_path / "frame.png", 0.4, size=(200, 150))
    assert path == tmp_path / "frame.png"
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    assert iio.imread(path).shape == (150, 200, 3)
    assert _no_leftovers(tmp_path, {"frame.png"})


def test_write_mp4_is_readable_with_the_expected_frames(motion, tmp_path):
    calls = []
    path = write_video(motion, tmp_path / "clip.mp4", fps=10, size=SIZE, progress=lambda d, t: calls.append((d, t)))
    frames = list(iio.imiter(path))
    assert len(frames) == 10
    assert frames[0].shape == (120, 160, 3)
    assert calls[-1] == (10, 10) and len(calls) == 10
    assert _no_leftovers(tmp_path, {"clip.mp4"})


def test_write_gif_is_half_size_and_half_rate(motion, tmp_path):
    path = write_video(motion, tmp_path / "clip.gif", fps=10, size=SIZE)
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 5  # 5 fps over 0.98 s
    assert frames.shape[1:3] == (60, 80)
    assert len(np.unique(frames.reshape(-1, frames.shape[-1]), axis=0)) > 50
    assert _no_leftovers(tmp_path, {"clip.gif"})


def test_failed_video_leaves_no_file(motion, tmp_path):
    def stop(done, total):
        if done == 3:
            raise RuntimeError("interrupted")

    for suffix in (".mp4", ".gif"):
        with pytest.raises(RuntimeError, match="interrupted"):
            write_video(motion, tmp_path / f"clip{suffix}", fps=10, size=SIZE, progress=stop)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call, match",
    [
        (lambda m, d: render_frame("motion", 0.0), "motion must be an asmm.motion.Motion, got str"),
        (lambda m, d: render_frame(m, float("nan")), "time must be a finite number"),
        (lambda m, d: render_frame(m, "1"), "time must be a finite number"),
        (lambda m, d: render_frame(m, 0.0, size=(0, 10)), r"size\[0\] \(width\) must be >= 32, got 0"),
        (lambda m, d: render_frame(m, 0.0, size=(64, 31)), r"size\[1\] \(height\) must be >= 32, got 31"),
        (lambda m, d: render_frame(m, 0.0, size=(64.5, 48)), r"size\[0\] \(width\) must be an integer, got 64\.5"),
        (lambda m, d: render_frame(m, 0.0, size=(64, True)), r"size\[1\] \(height\) must be an integer, got True"),
        (lambda m, d: render_frame(m, 0.0, size=(64,)),
         r"size must be two numbers of pixels from 32 to 4096 \(width, height\), got \(64,\)"),
        (lambda m, d: render_frames(m, fps=0), r"fps must be > 0, got 0\.0"),
        (lambda m, d: render_frames(m, fps="25"), "fps must be a real number, got '25'"),
        (lambda m, d: render_frames(m, fps=float("inf")), "fps must be finite, got inf"),
        (lambda m, d: write_video(m, d / "clip.mp4", fps=-1), r"fps must be > 0, got -1\.0"),
        (lambda m, d: write_video(m, d / "clip.avi"), r"path must end in \.mp4 or \.gif, got '.*clip\.avi'"),
        (lambda m, d: write_video(m, d / "clip.mp4", size=(161, 120)), "size must be even for an MP4"),
        (lambda m, d: write_video(m, d / "missing" / "clip.mp4"), "existing directory"),
        (lambda m, d: write_video(m, d / "clip.gif", progress=3), "progress must be a callable"),
        (lambda m, d: write_png(m, d / "frame.jpg", 0.0), r"path must end in \.png"),
        (lambda m, d: write_png(m, d / "frame.png", float("inf")), "time must be a finite number"),
        (lambda m, d: plot_speed_profiles(m, d / "s.png", chains=("tail",)), "chains must be one of"),
        (lambda m, d: plot_expressivity({}, d / "e.png"), "motions must be a non-empty dict"),
        (lambda m, d: plot_expressivity({"calm": 1}, d / "e.png"), r"motions\['calm'\] must be an asmm"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(motion, tmp_path, call, match):
    with pytest.raises(InvalidInputError, match=match):
        call(motion, tmp_path)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- figures
def test_figures_are_written(tmp_path):
    m = _motion(with_errors=True)
    fast = _motion(speedup=2.0)
    paths = [
        plot_speed_profiles(m, tmp_path / "speed.png"),
        plot_errors(m, tmp_path / "errors.png"),
        plot_expressivity({"calm": m, "energetic": fast}, tmp_path / "expressivity.png"),
        plot_errors(_motion(), tmp_path / "no_errors.png"),
    ]
    for path in paths:
        data = path.read_bytes()
        assert data[:8] == PNG_SIGNATURE and len(data) > 10_000
        height, width = iio.imread(path).shape[:2]
        assert width > 500 and height > 300
    assert _no_leftovers(tmp_path, {p.name for p in paths})


def test_write_videos_renders_mp4_and_gif_together(tmp_path, motion):
    from asmm.render import write_videos

    mp4, gif = write_videos(motion, tmp_path / "m.mp4", tmp_path / "m.gif", fps=10, size=(160, 120))
    frames = iio.imread(mp4)
    small = iio.imread(gif)
    assert frames.shape[1:3] == (120, 160) and small.shape[1:3] == (60, 80)
    assert small.shape[0] == (frames.shape[0] + 1) // 2
    with pytest.raises(InvalidInputError, match="needs an mp4 or a gif"):
        write_videos(motion, None, None)


def test_gif_frame_delays_add_up_to_the_motion(tmp_path, motion):
    from PIL import Image

    from asmm.render import write_videos

    (gif,) = write_videos(motion, None, tmp_path / "m.gif", fps=30, size=(160, 120))
    with Image.open(gif) as image:
        delays = []
        for k in range(image.n_frames):
            image.seek(k)
            delays.append(image.info["duration"])
    n = len(delays)
    assert abs(sum(delays) - n * 1000 / 15) <= 10  # a 15 fps GIF, delays rounded to 10 ms without drift


def test_a_failed_video_leaves_nothing_behind(tmp_path, motion, monkeypatch):
    import imageio.v2 as imageio

    class Broken:
        def append_data(self, frame):
            raise OSError("encoder gone")

        def close(self):
            raise OSError("encoder gone")

    monkeypatch.setattr(imageio, "get_writer", lambda *a, **k: Broken())
    with pytest.raises(OSError, match="encoder gone"):
        write_video(motion, tmp_path / "m.mp4", fps=10, size=(160, 120))
    assert list(tmp_path.iterdir()) == []


def test_write_pngs_draws_several_stills(tmp_path, motion):
    from asmm.render import write_pngs

    paths = write_pngs(motion, [(tmp_path / "a.png", 0.0), (tmp_path / "b.png", 10.0)], size=(160, 120))
    first, last = (iio.imread(p) for p in paths)
    assert first.shape == last.shape == (120, 160, 3)
    assert np.abs(first.astype(int) - last.astype(int)).sum() > 0  # the arm moved between them
    with pytest.raises(InvalidInputError, match="must end in .png"):
        write_pngs(motion, [(tmp_path / "c.jpg", 0.0)])


def test_frames_rendered_by_worker_processes_are_the_ones_of_one_process(tmp_path, motion, monkeypatch):
    from asmm.render import video, write_videos

    monkeypatch.setattr(video, "_PARALLEL_FRAMES", 10**9)  # one process
    (one,) = write_videos(motion, None, tmp_path / "one.gif", fps=20, size=(160, 120))
    monkeypatch.setattr(video, "_PARALLEL_FRAMES", 2)
    monkeypatch.setattr(video, "_FRAMES_PER_TASK", 3)  # several tasks, out of step with the frames
    monkeypatch.setattr(video, "_workers", lambda: 2)  # worker processes even on a one-core machine
    (many,) = write_videos(motion, None, tmp_path / "many.gif", fps=20, size=(160, 120))
    assert one.read_bytes() == many.read_bytes()
