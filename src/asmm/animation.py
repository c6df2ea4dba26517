"""From a motor program to the files a person watches and an animator opens.

:func:`animate` plays a :class:`~asmm.gestures.program.MotorProgram` on the
character with one ASMM per arm (learned on first use and cached, see
:mod:`asmm.character.cache`) and writes the video (MP4 and GIF), the BVH, still
frames, figures and a short summary.  :func:`demo_program` is the program of
``asmm demo``: the figure 11 sequence, a pointing gesture with
co-articulation, and one gesture played calm and then energetic.
"""

from __future__ import annotations

import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .character.arm import SIDES, split_chain_name
from .character.body import Character
from .errors import InvalidInputError
from .estimates import render_estimate
from .export import write_bvh
from .fileio import atomic_write, fresh_folder
from .gestures.program import EXPRESSIVITY_PRESETS, Gesture, HandTarget, MotorProgram
from .gestures.scheduler import Scheduler
from .gestures.targets import hand_shape, palm_direction, place_position
from .motion import Motion
from .render import plot_errors, plot_expressivity, plot_speed_profiles, write_pngs, write_videos
from .render.camera import DEFAULT_SIZE, DEFAULT_VIEW, check_view
from .render.checks import DEFAULT_FPS, check_fps, check_size

__all__ = ["AnimationResult", "demo_program", "animate", "duration_bounds"]

@dataclass(frozen=True)
class AnimationResult:
    """What :func:`animate` wrote.

    Attributes
    ----------
    motion : Motion
    files : dict of str to Path
        What each file is (``"video"``, ``"gif"``, ``"bvh"``, ...) and where.
    summary : dict
        The numbers of ``summary.json``.
    """

    motion: Motion
    files: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)


def duration_bounds(program: MotorProgram, dt: float = 0.02) -> tuple:
    """The shortest and the longest motion [s] ``program`` can make, known before it is played.

    A gesture lasts at least until its last target is handed over, plus its ``hold``; at most
    until its ``timeout`` after that, plus its ``hold`` (and a control step ``dt`` for each).

    Returns
    -------
    (float, float)
    """
    if not isinstance(program, MotorProgram):
        raise InvalidInputError(f"program must be a MotorProgram, got {program!r}")
    low = high = 0.0
    for gesture in program.gestures:
        last = max(t.at for t in gesture.targets)
        low += last + gesture.hold
        high += last + gesture.timeout + gesture.hold + 3 * dt
    return low, high


def demo_program(character: Character) -> MotorProgram:
    """The program of ``asmm demo``.

    1. Figure 11, the gestures of ``examples/figure11.yaml``: a reaching
       task, the right hand then the left hand, each target a position, a
       palm orientation and a hand shape.  The right hand goes to the chest
       with the palm facing inward and a V shape, then the left hand to the
       chin, palm down, flat.
    2. Pointing with co-articulation: the right hand points at three places,
       each target given 0.6 s after the previous one, before it is reached.
    3. Expressivity: both hands open out to the shoulders, palms forward,
       synchronised, played calm and then energetic from the same start.

    Between them and at the end, both arms go back to rest (hanging as at the start).
    """
    def place(text):
        return place_position(character, text)

    def reach(side, text, palm, shape):
        return [HandTarget(side, position=place(text), palm=palm_direction(palm, side), shape=hand_shape(shape),
                           label=f"{text}, palm {palm}, {shape}")]

    def both(text, palm, shape, sync, label=None):
        """A right-hand target and its mirror image for the left hand, arriving together."""
        right = HandTarget("right", position=place(text), palm=None if palm is None else palm_direction(palm),
                           shape=hand_shape(shape), label=label or f"{text}, palm {palm}, {shape}", sync=sync)
        return [right, right.mirrored()]

    start = both("waist right near", "inward", "relaxed", "start")
    spread = both("shoulder right far", "forward", "open", "spread")
    rest = [HandTarget(side, rest=True, sync="rest") for side in SIDES]  # arms hanging, fingers relaxed
    return MotorProgram(
        [
            Gesture("figure 11: right hand to the chest, palm inward, V", reach("right", "chest right near", "inward", "V")),
            Gesture("figure 11: left hand to the chin, palm down, flat", reach("left", "chin left near", "down", "flat")),
            Gesture("back to rest", rest),
            Gesture("pointing with co-articulation", [
                HandTarget("right", 0.0, position=place("shoulder right far"), palm=palm_direction("down"),
                           shape=hand_shape("point"), label="shoulder right far, point"),
                HandTarget("right", 0.6, position=place("chin centre far"), label="chin centre far"),
                HandTarget("right", 1.2, position=place("chest centre far"), label="chest centre far"),
            ]),
            Gesture("start", start),
            Gesture("calm: open out", spread, expressivity=EXPRESSIVITY_PRESETS["calm"]),
            Gesture("start", start),
            Gesture("energetic: open out", spread, expressivity=EXPRESSIVITY_PRESETS["energetic"]),
            Gesture("back to rest", rest, hold=0.6),
        ],
        name="asmm demo",
    )


def _target_report(motion: Motion) -> list:
    """Per arm target: when it was reached and how near the wrist came [m], the palm's direction then."""
    wrists = {chain: motion.control_points(chain) for chain in {m.chain for m in motion.targets}}
    palms = {chain: motion.palm_normals(split_chain_name(chain)[0]) for chain in wrists}
    rows = []
    for mark in motion.targets:
        i = int(np.searchsorted(motion.times, mark.end, side="right")) - 1
        rows.append({
            "chain": mark.chain,
            "label": mark.label,
            "start_s": round(mark.start, 3),
            "reached_s": None if mark.reached_at is None else round(mark.reached_at - mark.start, 3),
            "wrist_error_m": round(float(np.linalg.norm(wrists[mark.chain][i] - mark.position)), 4),
            "palm_normal": np.round(palms[mark.chain][i], 3).tolist(),
        })
    return rows


def animate(program: MotorProgram, out_dir, *, character: Character | None = None, maps: dict | None = None,
            gif: bool = True, fps: int = DEFAULT_FPS, size=DEFAULT_SIZE, view: str = DEFAULT_VIEW, stills: bool = True,
            progress=None, render_check=None) -> AnimationResult:
    """Play ``program`` and write the video, the BVH, figures and a summary into ``out_dir``.

    Parameters
    ----------
    program : MotorProgram
    out_dir : path-like
        Created if needed.
    character : Character, optional
    maps : dict of side to ASMMMap, optional
        Wrist maps (see :func:`wrist_maps`); arms without one use GSMM.
    gif : bool
        Also write a GIF (half size, half rate).
    fps : int
        Video frame rate.
    size : (int, int)
        Video and still size (width, height) [px], both even (H.264); the GIF is half of it.
    view : str
        The camera: ``"front"``, ``"three-quarter"``, ``"side"`` or ``"top"``
        (see :data:`~asmm.render.camera.VIEWS`); each frames the whole figure.
    stills : bool
        Also write a PNG at the end of every gesture.
    progress : callable, optional
        ``progress(stage, done, total)`` with stage ``"gestures"`` or ``"video"``.
    render_check : callable, optional
        ``render_check(estimate)``, called with the :class:`~asmm.estimates.RenderEstimate` of the video and
        stills once the motion is played and before any file is written; it may raise to stop
        there (``asmm animate`` refuses a long render without ``--yes`` so).

    Returns
    -------
    AnimationResult
    """
    character = Character() if character is None else character
    fps, size, view = check_fps(fps), check_size(size, even=True), check_view(view)  # before the simulation
    if render_check is not None and not callable(render_check):
        raise InvalidInputError(f"render_check must be a callable render_check(estimate) or None, got {render_check!r}")
    with fresh_folder(out_dir, is_animation_output, "out_dir") as work:  # checks the folder before any work
        result = _animate_into(work, program, character, maps, gif, fps, size, view, stills, progress, render_check)
    files = {name: Path(out_dir) / path.name for name, path in result.files.items()}
    return AnimationResult(result.motion, files, result.summary)


#: The files :func:`animate` writes (besides ``still_NN.png``).
ANIMATION_FILES = frozenset({"motion.bvh", "motion.mp4", "motion.gif", "speed_profiles.png", "errors.png",
                             "expressivity.png", "summary.json", "summary.md"})


def is_animation_output(name: str) -> bool:
    """Whether a file name is one :func:`animate` writes."""
    return name in ANIMATION_FILES or re.fullmatch(r"still_\d+\.png", name) is not None


def _animate_into(out: Path, program, character, maps, gif, fps, size, view, stills, progress,
                  render_check=None) -> AnimationResult:
    """The work of :func:`animate`, writing into the fresh folder ``out``."""
    report = (lambda stage: None) if progress is None else (lambda stage: (lambda d, t: progress(stage, d, t)))
    started = time.perf_counter()
    scheduler = Scheduler(character, maps)
    motion = scheduler.run(program, progress=report("gestures"))
    simulated = time.perf_counter() - started
    if render_check is not None:
        render_check(render_estimate(motion.duration, fps, size, gif=gif,
                                     stills=len(motion.captions) if stills else 0))
    files = {}
    files["bvh"] = write_bvh(motion, out / "motion.bvh")
    files["speed_profiles"] = plot_speed_profiles(motion, out / "speed_profiles.png")
    files["errors"] = plot_errors(motion, out / "errors.png")
    expressive = _expressive_pair(program, motion)
    if expressive:
        files["expressivity"] = plot_expressivity(expressive, out / "expressivity.png")
    videos = write_videos(motion, out / "motion.mp4", out / "motion.gif" if gif else None, fps=fps, size=size,
                          view=view, progress=report("video"))
    files["video"] = videos[0]
    if gif:
        files["gif"] = videos[1]
    if stills:
        names = [f"still_{i + 1:02d}" for i in range(len(motion.captions))]
        times = [max(c.start, min(c.end, motion.times[-1]) - motion.dt) for c in motion.captions]  # last samples
        paths = write_pngs(motion, [(out / f"{n}.png", t) for n, t in zip(names, times)], size=size, view=view)
        files.update(zip(names, paths))
    summary = {
        "program": program.name,
        "duration_s": round(motion.duration, 3),
        "control_rate_hz": round(1.0 / motion.dt, 3),
        "controllers": {side: ("ASMM" if maps and maps.get(side) is not None else "GSMM") for side in SIDES},
        "simulation_s": round(simulated, 3),
        "gestures": [{"name": c.text, "start_s": round(c.start, 3), "end_s": round(c.end, 3)} for c in motion.captions],
        "targets": _target_report(motion),
        "files": {k: str(v.name) for k, v in files.items()},
    }
    with atomic_write(out / "summary.json") as handle:
        json.dump(summary, handle, indent=2)
    files["summary_json"] = out / "summary.json"
    with atomic_write(out / "summary.md") as handle:
        handle.write(_summary_markdown(summary, scheduler.position_tolerance))
    files["summary"] = out / "summary.md"
    return AnimationResult(motion, files, summary)


def _expressive_pair(program: MotorProgram, motion: Motion) -> dict:
    """The first calm and the first energetic gesture of a motion (by their expressivity), if it has both."""
    pair = {}
    for gesture, caption in zip(program.gestures, motion.captions):
        for label in ("calm", "energetic"):
            if gesture.expressivity == EXPRESSIVITY_PRESETS[label] and label not in pair:
                pair[label] = motion.slice(caption.start, caption.end)
    return pair if len(pair) == 2 else {}


def _summary_markdown(summary: dict, tolerance: float) -> str:
    lines = [
        f"# {summary['program'] or 'Animation'}",
        "",
        f"{len(summary['gestures'])} gesture(s), {summary['duration_s']} s of motion at "
        f"{summary['control_rate_hz']:g} Hz; arms driven by {summary['controllers']['right']} (right) and "
        f"{summary['controllers']['left']} (left); simulated in {summary['simulation_s']} s.",
        "",
        "| gesture | start [s] | end [s] |",
        "|---|---:|---:|",
    ]
    lines += [f"| {g['name']} | {g['start_s']} | {g['end_s']} |" for g in summary["gestures"]]
    lines += ["", "| arm | target | given at [s] | reached after [s] | wrist error [m] |", "|---|---|---:|---:|---:|"]
    for t in summary["targets"]:
        reached = f"not within {tolerance:g} m" if t["reached_s"] is None else t["reached_s"]
        lines.append(f"| {t['chain']} | {t['label']} | {t['start_s']} | {reached} | {t['wrist_error_m']} |")
    lines += ["", "Files: " + ", ".join(f"`{name}`" for name in summary["files"].values()) + ", `summary.json`.", ""]
    return "\n".join(lines)

