"""The ``asmm`` command: argument parsing only; each command calls one library function."""

from __future__ import annotations

import argparse
import csv
import json
import os
import shlex
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from . import __version__
from .fileio import atomic_write, check_not_input, check_output_file, check_output_folder
from .errors import ASMMError

__all__ = ["main", "build_parser"]


# ---------------------------------------------------------------------- argument types
def _int_list(text: str) -> tuple:
    """Comma-separated integers (their values are checked by the library)."""
    try:
        return tuple(int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers like 1000,5000,85000, got {text!r}") from None


def _size(text: str) -> tuple:
    """An image size WIDTHxHEIGHT [px]: two even integers from 32 to MAX_SIZE (H.264 needs even sizes)."""
    from .render.checks import MAX_SIZE

    parts = text.lower().replace(" ", "").split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels like 720x960, got {text!r}") from None
    if not all(32 <= v <= MAX_SIZE and v % 2 == 0 for v in (width, height)):
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT as two even numbers of pixels from 32 to {MAX_SIZE} like 720x960, got {text!r}")
    return width, height


def _tolerance(text: str):
    """A distance in metres, or a share of the chain's reach like 5%."""
    if text.strip().endswith("%"):
        return text.strip()
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a distance in metres or a share of the reach like 5%, got {text!r}") from None


#: The option that carries each library parameter, for error messages: "n_samples (--samples) must be ...".
_OPTIONS = {
    "n_samples": "--samples",
    "n_neighbors": "--neighbors",
    "rng": "--seed",
    "seed": "--seed",
    "height": "--height",
    "tolerance": "--tolerance",
    "max_steps": "--max-steps",
    "runs": "--runs",
    "n_targets": "--targets",
    "sizes": "--sizes",
    "workers": "--workers",
    "direction_weight": "--direction-weight",
    "fps": "--fps",
    "target": "--target",
    "q0": "--start",
    "tip": "--tip",
    "base": "--base",
    "path": "--urdf",
    "port": "--port",
    "urdf": "--urdf",
    "joint_scale": "--joint-scale",
    "limit_avoidance": "--limit-avoidance",
    "novelty": "--novelty",
    "epsilon": "--epsilon",
    "size": "--size",
    "view": "--view",
    "change": "--change",
    "reaches": "--reaches",
    "learner": "--learner",
    "out": "--out",
    "model": "--model",
    "out_dir": "--out",
    "param": "--param",
    "scheduler": "--scheduler",
}

#: Maps with more samples than this are learned only with --yes: minutes of learning and a large file.
BIG_SAMPLES = 200_000
#: About how long the learning takes per sample of a 7-joint arm [s] (measured: 20,000 in 7 s on one core).
_SECONDS_PER_SAMPLE = 4e-4
#: About how many bytes a map takes on disk per sample of a 7-joint arm.
_BYTES_PER_SAMPLE = 130


def _check_big(n_samples: int, option: str, yes: bool) -> None:
    """Refuse a map of more than :data:`BIG_SAMPLES` samples without --yes, saying what it would cost."""
    if yes or n_samples <= BIG_SAMPLES:
        return
    minutes = n_samples * _SECONDS_PER_SAMPLE / 60.0
    megabytes = n_samples * _BYTES_PER_SAMPLE / 1e6
    raise ASMMError(f"{option} asks for a map of {n_samples:,} samples, more than {BIG_SAMPLES:,}: about {minutes:,.0f} min "
                    f"of learning or more and {megabytes:,.0f} MB per map; pass --yes to run it anyway")


#: Renders estimated to take longer than this [s] run only with --yes; above RENDER_NOTICE the estimate is printed.
RENDER_CONFIRM = 600.0
RENDER_NOTICE = 60.0


def _memory() -> int | None:
    """This machine's memory [bytes], when the system says."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _render_refusal(estimate, args, at_least: bool = False) -> str | None:
    """Why a render of ``estimate`` needs --yes or --no-gif (None when it does not), saying what it would cost."""
    if not args.yes and estimate.seconds > RENDER_CONFIRM:
        return (f"the video and stills would take {estimate.describe('at least' if at_least else 'about')}, more "
                f"than the {RENDER_CONFIRM / 60:.0f} min a render may take without --yes (--fps {args.fps:g}, --size "
                f"{args.size[0]}x{args.size[1]}); lower --fps or --size, or pass --yes to render it anyway")
    memory = _memory()
    from .animation import _bytes
    if memory is not None and estimate.memory > memory / 2:
        return (f"the GIF would keep {'at least ' if at_least else ''}{_bytes(estimate.memory)} of frames in memory until it is written "
                f"({estimate.frames:,} frames of {args.size[0]}x{args.size[1]} px at --fps {args.fps:g}), more than "
                f"half of this machine's {_bytes(memory)}, even with --yes; pass --no-gif (the MP4 is written "
                "frame by frame), or lower --fps or --size")
    return None


def _check_render(program, args) -> None:
    """Refuse before any work a render that takes too long without --yes even for the shortest motion ``program`` makes."""
    from .animation import duration_bounds, render_estimate

    shortest, _ = duration_bounds(program)
    estimate = render_estimate(shortest, args.fps, args.size, gif=not args.no_gif, stills=len(program.gestures))
    problem = _render_refusal(estimate, args, at_least=True)
    if problem:
        raise ASMMError(problem)


def _render_check(args):
    """The check of the render once the motion is played (see :func:`asmm.animation.animate`)."""

    def check(estimate):
        problem = _render_refusal(estimate, args)
        if problem:
            raise ASMMError(problem)
        if estimate.seconds > RENDER_NOTICE:
            print(f"asmm {args.command}: rendering {estimate.describe()}", file=sys.stderr, flush=True)

    return check


def _check_workers(args) -> int:
    """--workers checked before any work (all cores by default); a warning when it exceeds the cores of this
    machine, or when a scheduler's own workers run the tasks."""
    from .experiments.protocol import check_workers

    cores = os.cpu_count() or 1
    workers = check_workers(cores if args.workers is None else args.workers)
    scheduler = getattr(args, "scheduler", None)
    if scheduler is not None and scheduler != "local":
        if args.workers is not None:
            print(f"asmm {args.command}: warning: --workers is not used with --scheduler {scheduler}: the cluster's "
                  "workers run the tasks", file=sys.stderr)
    elif workers > cores:
        print(f"asmm {args.command}: warning: --workers {workers} is more than the {cores} cores of this machine: "
              "the processes will share them, which is slower, not faster", file=sys.stderr)
    return workers


def _name_option(message: str) -> str:
    """Put the command-line option beside the library parameter that a message starts with."""
    name, space, rest = message.partition(" ")
    option = _OPTIONS.get(name)
    return f"{name} ({option}) {rest}" if option and space else message


# ---------------------------------------------------------------------- progress
class _Progress:
    """A tqdm bar on a terminal, nothing in a pipe."""

    def __init__(self, description: str, unit: str):
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=0, desc=description, unit=unit, file=sys.stderr, dynamic_ncols=True)

    def __call__(self, done, total, label=None):
        if self.bar is None:
            return
        self.bar.total = total
        self.bar.n = done
        if label:
            self.bar.set_postfix_str(label, refresh=False)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.close()


# ---------------------------------------------------------------------- commands
def _cmd_learn(args) -> int:
    from .control import ROBOT_LEARNING, LearningSettings, learn_asmm_map

    settings = _learning(ROBOT_LEARNING if args.urdf else LearningSettings(), args, n_samples=args.samples)
    _check_big(settings.n_samples, "--samples", args.yes)
    out = check_output_file(args.out, "--out")  # checked before the learning, not only at the save
    check_not_input(out, {"--urdf": args.urdf})
    chain = _chain(args)
    progress = _Progress("learning", "samples")
    try:
        learned = learn_asmm_map(chain, settings, rng=args.seed, progress=progress)
    finally:
        progress.close()
    path = learned.save(out)
    print(f"learned {learned.n_samples} samples from {learned.n_candidates} candidates; wrote {path}")
    return 0


def _check_chain_options(args) -> None:
    """Refuse --urdf, --tip, --base and --height given in a way that names no one chain."""
    if (args.urdf is None) != (args.tip is None) or (args.base is not None and args.urdf is None):
        raise ASMMError("--urdf and --tip go together (and --base with them)")
    if args.urdf is not None and args.height is not None:
        raise ASMMError("--height is the body height of the arm preset and does not apply to a URDF robot (--urdf)")


def _chain(args):
    """The chain of a command: the URDF robot of --urdf/--tip/--base, or the arm preset for --height."""
    from .kinematics import human_arm

    _check_chain_options(args)
    if args.urdf is None:
        return human_arm() if args.height is None else human_arm(args.height)
    from .kinematics.urdf import load_urdf

    return load_urdf(args.urdf, tip=args.tip, base=args.base)


def _cmd_reach(args) -> int:
    from .control import ASMM, GSMM, ROBOT_LOOP, ASMMMap, LoopParameters

    learned = None if args.gsmm else ASMMMap.load(args.model, allow_old=args.allow_old_format)
    if args.out:  # checked before the reach; the URDF robot the map was learned on is an input too
        robot_file = None if learned is None or learned.chain_source is None else learned.chain_source["urdf"]
        check_not_input(check_output_file(args.out, "--out"), {"--model": args.model, "--urdf": args.urdf,
                                                                "the map's URDF robot": robot_file})
    # the chain: --urdf, else the URDF robot the map was learned on, else the arm preset
    arm = learned.chain(args.model) if learned is not None and args.urdf is None and args.height is None else None
    arm = _chain(args) if arm is None else arm
    robot = getattr(arm, "source", None) is not None
    params = _loop(ROBOT_LOOP if robot else LoopParameters(), args).replace(max_steps=args.max_steps)
    if args.gsmm:
        loop = GSMM(arm, params)
        name = "GSMM"
    else:
        loop = ASMM(arm, learned, params)
        name = f"ASMM (N={learned.n_samples})"
    if args.start is not None:
        q0 = np.radians(np.asarray(args.start, dtype=float))
    else:
        q0 = arm.random_configurations(1, args.seed)[0]
    result = loop.reach(np.asarray(args.target, dtype=float), q0)
    word = "reached" if result.reached else f"not reached ({result.status})"
    print(f"{name}: {word} after {result.steps} steps ({result.steps * result.dt:.2f} s); residual distance {result.residual:.4f} m")
    if args.out:
        _write_trajectory(Path(args.out), arm, result)
        print(f"wrote {args.out}")
    return 0 if result.reached else 1


def _cmd_upgrade_map(args) -> int:
    from .control.learned_map import FORMAT_VERSION, upgrade_map

    out = check_output_file(args.out, "--out")
    check_not_input(out, {"the map file given": args.model})
    learned, version = upgrade_map(args.model, out)
    print(f"{args.model} (format version {version}) holds:")
    print("  " + learned.describe().replace("\n", "\n  "))
    if version < FORMAT_VERSION:
        print(f"its checksum covered the arrays only: check the settings and the chain above before using {out}")
    print(f"wrote {out} (format version {FORMAT_VERSION}, its checksum covering all of it)")
    return 0


def _learning(defaults, args, **fixed):
    """The chain's learning ``defaults`` with the learning options given (and ``fixed`` fields)."""
    options = ("n_neighbors", "novelty", "epsilon", "joint_scale", "direction_weight")
    given = {k: getattr(args, k) for k in options if getattr(args, k, None) is not None}
    return replace(defaults, **given, **fixed) if given or fixed else defaults


def _loop(defaults, args):
    """The chain's loop ``defaults`` with the --tolerance and --limit-avoidance given."""
    given = {k: v for k, v in (("tolerance", args.tolerance), ("limit_avoidance", args.limit_avoidance)) if v is not None}
    return defaults.replace(**given) if given else defaults


def _write_trajectory(path: Path, arm, result) -> None:
    ends = arm.forward(result.q)
    with atomic_write(path) as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["step", "time_s", *[f"{n}_rad" for n in arm.joint_names], "x_m", "y_m", "z_m", "distance_m"])
        for i in range(result.steps + 1):
            writer.writerow(
                [i, f"{i * result.dt:.4f}", *(f"{v:.9g}" for v in result.q[i]), *(f"{v:.9g}" for v in ends[i]), f"{result.distance[i]:.9g}"]
            )


def _protocol(args, outputs, learner: str = "grnn"):
    """The protocol's settings of reproduce and sweep: --quick, --runs, --targets, --sizes, --seed, the chain,
    the learning and loop options, and their limits (--yes), all checked before any work; ``outputs`` tells
    the names of the files the command writes (see :func:`~asmm.fileio.check_output_folder`)."""
    from .experiments import QUICK, ReproduceSettings

    # the chain's options checked before any work, as learn and reach do; the settings below load
    # the chain (once), refusing a bad file or link
    _check_chain_options(args)
    check_output_folder(args.out, "--out", outputs)
    if args.scheduler is not None:
        from .cluster import check_scheduler

        check_scheduler(args.scheduler)
    protocol = dict(QUICK) if args.quick else {}
    for key, value in (("runs", args.runs), ("n_targets", args.targets), ("sizes", args.sizes), ("seed", args.seed)):
        if value is not None:
            protocol[key] = value
    # the learning and the loop default to the chain's (the paper's for the arm); options change them
    settings = ReproduceSettings(**protocol, height=args.height, urdf=args.urdf, tip=args.tip, base=args.base,
                                 learner=learner)
    changes = {"learning": _learning(settings.learning, args), "loop": _loop(settings.loop, args)}
    settings = replace(settings, **changes)
    _check_big(max(settings.sizes), "--sizes", args.yes)
    return settings


def _cmd_reproduce(args) -> int:
    from .experiments import reproduce
    from .experiments.reproduce import is_reproduce_output

    workers = _check_workers(args)
    settings = _protocol(args, is_reproduce_output, args.learner)
    return _experiment("reproduce", reproduce, settings, args.out, workers, scheduler=args.scheduler)


#: A sweep that learns more samples than this in all (its points times the largest N) runs only with --yes.
BIG_SWEEP_SAMPLES = 10_000_000


#: A sweep that evaluates more reaches than this in all (points x sizes x targets) runs only with --yes: 50 times
#: the default protocol of ``asmm reproduce`` (5 runs x 16 sizes x 250 targets).
BIG_SWEEP_REACHES = 1_000_000


def _cmd_sweep(args) -> int:
    from .experiments.sweep import SweepSettings, is_sweep_output, parse_grid, sweep, sweep_cost

    workers = _check_workers(args)
    grid = parse_grid(args.param)
    for name in grid:
        option = _OPTIONS.get(name)
        if getattr(args, name, None) is not None:
            raise ASMMError(f"param {name} is swept with --param and fixed with {option}: expected one of them, got both")
    settings = SweepSettings(grid, _protocol(args, is_sweep_output))
    n_max = settings.protocol.sizes[-1]
    cost = sweep_cost(settings)
    if cost.samples > BIG_SWEEP_SAMPLES and not args.yes:
        hours = cost.samples * _SECONDS_PER_SAMPLE / 3600.0
        raise ASMMError(f"param: the grid asks for {cost.points:,} points (settings x {settings.protocol.runs} runs) "
                        f"of maps of up to {n_max:,} samples, {cost.samples:,} samples learned in all, more than "
                        f"{BIG_SWEEP_SAMPLES:,}: about {hours:,.1f} h of learning on one core or more; pass --yes to run "
                        "it anyway")
    if cost.reaches > BIG_SWEEP_REACHES and not args.yes:
        raise ASMMError(f"param: the grid asks for {cost.points:,} points evaluated at {len(settings.protocol.sizes)} sizes "
                        f"with {settings.protocol.n_targets:,} targets each, {cost.reaches:,} reaches in all, more than "
                        f"{BIG_SWEEP_REACHES:,}; pass --yes to run it anyway")
    code = _experiment("sweep", sweep, settings, args.out, workers, timed=True, scheduler=args.scheduler)
    summary = json.loads((Path(args.out) / "sweep.json").read_text(encoding="utf-8"))
    print(f"{summary['points']} points: {summary['computed']} computed, {summary['reused']} already in "
          f"{Path(args.out) / 'points'}")
    why = summary.get("damaged_points_why", {})
    for name in summary["damaged_points_recomputed"]:
        print(f"asmm sweep: warning: points/{name} did not hold its point: computed again ({why.get(name, 'unreadable')})",
              file=sys.stderr)
    if summary["figures_skipped"]:
        print(f"asmm sweep: warning: {summary['figures_skipped']} heat maps not drawn (more combinations than the "
              "figures drawn); the table has them all", file=sys.stderr)
    return code


def _experiment(name: str, run, settings, out, workers: int, timed: bool = False, **options) -> int:
    """Run ``run(settings, out, ...)`` (reproduce, adapt) with progress and list the files it wrote."""
    import time

    progress = _Progress(name, "tasks")
    command = "asmm " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else f"asmm {name}"
    started = time.perf_counter()
    try:
        paths = run(settings, out, workers=workers, progress=progress, command=command, **options)
    finally:
        progress.close()
    took = f" in {time.perf_counter() - started:.0f} s" if timed else ""
    print(f"wrote {len(paths)} files to {out}{took}:")
    for p in paths:
        print(f"  {p}")
    return 0


def _reaches(text: str) -> tuple:
    """Reaches after the change (``300``), or before, after and in the washout (``50,300,100``)."""
    parts = _int_list(text)
    if len(parts) not in (1, 3):
        raise argparse.ArgumentTypeError(f"expected N (reaches after the change) or BEFORE,AFTER,WASHOUT, got {text!r}")
    return parts


#: An adaptation experiment that simulates more reaches than this (every controller, change and run) runs only with --yes.
BIG_ADAPT_REACHES = 100_000
#: About how long one simulated reach takes, learning included [s] (measured: one change of the default
#: experiment, 3,600 reaches, in 35-52 s on 2 workers).
_SECONDS_PER_REACH = 0.03


def _cmd_adapt(args) -> int:
    from .experiments import ADAPT_QUICK, AdaptSettings, adapt
    from .experiments.adaptation import CONTROLLERS

    values = dict(ADAPT_QUICK) if args.quick else {}
    if args.change is not None:
        values["changes"] = (args.change,)
    if args.reaches is not None:
        base = values.get("reaches", AdaptSettings.__dataclass_fields__["reaches"].default)
        values["reaches"] = args.reaches if len(args.reaches) == 3 else (base[0], args.reaches[0], base[2])
    for key, value in (("runs", args.runs), ("n_samples", args.samples), ("seed", args.seed), ("learner", args.learner)):
        if value is not None:
            values[key] = value
    settings = AdaptSettings(**values)
    _check_big(settings.n_samples, "--samples", args.yes)
    reaches = sum(settings.reaches) * settings.runs * len(settings.changes) * len(CONTROLLERS)
    if reaches > BIG_ADAPT_REACHES and not args.yes:
        hours = reaches * _SECONDS_PER_REACH / 3600.0
        raise ASMMError(f"--reaches, --runs and --change: the experiment simulates {reaches:,} reaches ({sum(settings.reaches):,} per run x "
                        f"{settings.runs} runs x {len(settings.changes)} changes x {len(CONTROLLERS)} controllers), more "
                        f"than {BIG_ADAPT_REACHES:,}: about {hours:,.1f} h on one core; pass --yes to run it anyway")
    return _experiment("adapt", adapt, settings, args.out, _check_workers(args), timed=True)


def _wrist_maps(character, cache_dir) -> dict:
    """The wrist maps of both arms, learned with a progress bar (first run only) or loaded from the cache."""
    from .control.cache import wrist_maps

    bars = {}

    def learning(side, done, total):
        if side not in bars:
            bars[side] = _Progress(f"learning the {side} arm map (first run only)", "samples")
        bars[side](done, total)

    import warnings

    from .control.cache import CacheRepairWarning

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", CacheRepairWarning)
            maps, seconds = wrist_maps(character, cache=cache_dir, progress=learning)
    finally:
        for bar in bars.values():
            bar.close()
    for warning in caught:
        if issubclass(warning.category, CacheRepairWarning):
            print(f"asmm: warning: {warning.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(warning.message, warning.category, warning.filename, warning.lineno)
    for side, spent in seconds.items():
        if spent is not None:
            print(f"learned the {side} arm map in {spent:.1f} s (cached for later runs)")
    return maps


def _animate(program, character, args, warnings=()) -> int:
    """Learn or load the wrist maps, play ``program`` and write the files (shared by demo and animate)."""
    from .animation import animate

    from .render.checks import check_fps

    from .animation import is_animation_output

    check_fps(args.fps)  # refused before any learning, not after it
    check_output_folder(args.out, "--out", is_animation_output)
    _check_render(program, args)
    for warning in warnings:
        print(f"asmm {args.command}: warning: {warning}", file=sys.stderr)
    maps = None if args.gsmm else _wrist_maps(character, args.cache_dir)
    stages = {}

    def progress(stage, done, total):
        if stage not in stages:
            for bar in stages.values():
                bar.close()
            stages[stage] = _Progress({"gestures": "playing", "video": "rendering the video"}[stage],
                                      {"gestures": "gestures"}.get(stage, "frames"))
        stages[stage](done, total)

    try:
        result = animate(program, args.out, character=character, maps=maps, gif=not args.no_gif, fps=args.fps,
                         size=args.size, view=args.view, progress=progress, render_check=_render_check(args))
    finally:
        for bar in stages.values():
            bar.close()
    summary = result.summary
    n = len(summary["gestures"])
    print(f"played {n} gesture{'s' if n != 1 else ''} ({summary['duration_s']:.1f} s of motion); wrote to {args.out}:")
    for name, path in result.files.items():
        if not name.startswith("still_"):
            print(f"  {path}")
    stills = [p for n, p in result.files.items() if n.startswith("still_")]
    if stills:
        print(f"  {len(stills)} still frames: {stills[0].name} ... {stills[-1].name}")
    return 0


def _cmd_demo(args) -> int:
    from .animation import demo_program
    from .kinematics.body import Character

    character = Character()
    return _animate(demo_program(character), character, args)


def _cmd_animate(args) -> int:
    from .gestures import load_gesture_file
    from .kinematics.body import Character

    character = Character()
    program, warnings = load_gesture_file(args.gesture_file, character)
    return _animate(program, character, args, warnings)


def _cmd_live(args) -> int:
    import logging
    import time

    from .kinematics.body import Character
    from .live.server import LiveViewer, check_host, default_gesture_dirs, is_loopback

    check_host(args.host)
    if not is_loopback(args.host):
        print(f"asmm live: warning: binding {args.host}: anyone who can reach this machine on port {args.port} "
              "can see and drive the viewer", file=sys.stderr)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("asmm live: %(message)s"))
    logger = logging.getLogger("asmm")
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    character = Character()
    folders = [*default_gesture_dirs(), *(args.gestures or [])]
    viewer = None
    try:
        viewer = LiveViewer(character, host=args.host, port=args.port, gesture_dirs=folders, out_dir=args.out,
                            allowed_origins=args.allow_origin or ())
        print(f"asmm live: open {viewer.url} (Ctrl-C stops)", flush=True)
        viewer.start_controllers(None if args.gsmm else _wrist_maps(character, args.cache_dir))
        print(f"asmm live: running; {len(viewer.gestures)} gesture files; recordings go to {args.out}", flush=True)
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print("asmm live: stopped", file=sys.stderr)
    finally:
        if viewer is not None:
            viewer.close()
        logger.removeHandler(handler)
        logger.setLevel(level)
    return 0


def _add_animation_options(p) -> None:
    from .render.video import DEFAULT_SIZE
    from .render.camera import VIEWS

    p.add_argument("--out", default=None, help="output folder (default: out/demo or out/<file name>)")
    p.add_argument("--cache-dir", help="where learned maps are kept (default: $ASMM_CACHE_DIR, $XDG_CACHE_HOME/asmm or ~/.cache/asmm)")
    p.add_argument("--gsmm", action="store_true", help="drive the arms with the true gradient instead of learned maps")
    p.add_argument("--fps", type=int, default=25, help="video frame rate (default 25)")
    p.add_argument("--no-gif", action="store_true", help="skip the GIF")
    p.add_argument("--view", choices=tuple(VIEWS), default="front",
                   help="the camera: front (the default, centred on the body), three-quarter (from the front right), "
                        "side (from the right) or top (from above, in front)")
    p.add_argument("--size", type=_size, default=DEFAULT_SIZE, metavar="WxH",
                   help=f"video and still size in pixels, both even (default {DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}; "
                        "the GIF is half of it)")
    p.add_argument("--yes", action="store_true",
                   help=f"render even when the estimate is above {RENDER_CONFIRM / 60:.0f} min (long motions, "
                        "high --fps and --size); the estimate is printed above 1 min")


def _learning_options(p) -> None:
    """The learning's options, whose defaults are the chain's (read by :func:`_learning`)."""
    p.add_argument("--neighbors", type=int, dest="n_neighbors",
                   help="GRNN neighbours k (default 40 for the arm, 80 with --urdf)")
    p.add_argument("--novelty", choices=("joint", "sensory"),
                   help="what a candidate must be new in to be stored: its joint change (the paper's test, "
                        "default for the arm) or the sensory change the map's estimate makes (default with --urdf)")
    p.add_argument("--epsilon", type=float, help="novelty threshold (default 0.1 for the arm, 0.2 with --urdf)")
    p.add_argument("--joint-scale", choices=("uniform", "sensitivity"),
                   help="the metric over the joints: the paper's uniform one (default for the arm) or "
                        "per-joint weights measured from probes (default with --urdf)")


def _loop_options(p) -> None:
    """--tolerance and --limit-avoidance, whose defaults are the chain's (read by :func:`_loop`)."""
    p.add_argument("--tolerance", type=_tolerance,
                   help="reached below this distance [m], or a share of the chain's reach like 5%% "
                        "(default 0.05 for the arm, 5%% with --urdf)")
    p.add_argument("--limit-avoidance", type=float, metavar="WEIGHT",
                   help="push the joints towards the middle of their ranges with this weight "
                        "(default 0, the paper's loop, for the arm; 0.5 with --urdf)")


def _worker_options(p) -> None:
    """--workers and --scheduler (read by :func:`_check_workers` and the library)."""
    p.add_argument("--workers", type=int,
                   help="processes (default: all cores); with --scheduler local, the cluster's worker processes")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the tasks on a Dask cluster: its scheduler's address like tcp://host:8786, or 'local' "
                        "for a local cluster of --workers processes (needs asmm[cluster]; docs/cluster.md)")


def _chain_options(p) -> None:
    """--height for the arm preset, or --urdf, --tip and --base for a robot (read by :func:`_chain`)."""
    p.add_argument("--height", type=float, help="body height of the arm [m] (default 1.75; not with --urdf)")
    p.add_argument("--urdf", help="the chain of this URDF robot instead of the arm (needs asmm[urdf])")
    p.add_argument("--tip", help="with --urdf: the link whose origin is the end point")
    p.add_argument("--base", help="with --urdf: the link the chain starts from (default: the root link)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``asmm`` command."""
    from .control import LearningSettings, LoopParameters

    learning, loop = LearningSettings(), LoopParameters()  # the defaults shown in the help
    parser = argparse.ArgumentParser(
        prog="asmm",
        description="Expressive gesture animation with learned sensory-motor models (GSMM, ASMM).",
    )
    parser.add_argument("--version", action="version", version=f"asmm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("learn", help="learn an ASMM map of the arm preset (or of a URDF robot) and save it")
    p.add_argument("--samples", type=int, required=True, help="number N of samples to store")
    p.add_argument("--out", required=True, help="file to write (.npz)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--yes", action="store_true", help=f"learn a map of more than {BIG_SAMPLES:,} samples (minutes, large files)")
    _chain_options(p)
    _learning_options(p)
    p.set_defaults(func=_cmd_learn)

    p = sub.add_parser("reach", help="one reach of the arm towards a target")
    p.add_argument("--target", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"), help="target [m]")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--model", help="a map written by 'asmm learn' (ASMM)")
    group.add_argument("--gsmm", action="store_true", help="use the true gradient (GSMM)")
    p.add_argument("--start", type=float, nargs="+", metavar="DEG",
                   help="initial joint angles [deg], one per joint (default: random)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random start (default 0)")
    _loop_options(p)
    p.add_argument("--max-steps", type=int, default=loop.max_steps,
                   help=f"longest reach [steps] (default {loop.max_steps})")
    _chain_options(p)
    p.add_argument("--out", help="write the trajectory to this CSV file")
    p.add_argument("--allow-old-format", action="store_true",
                   help="read a map of format version 1 or 2, whose checksum does not cover its settings "
                        "(see 'asmm upgrade-map')")
    p.set_defaults(func=_cmd_reach)

    p = sub.add_parser("upgrade-map", help="show what a map file of an older format holds and save it in the "
                                           "current format")
    p.add_argument("model", help="a map file written by 'asmm learn' (of any format version)")
    p.add_argument("--out", required=True, help="the file to write (.npz); not the map file itself")
    p.set_defaults(func=_cmd_upgrade_map)

    p = sub.add_parser("reproduce", help="the experiments of paper section 6.3 (on the arm or a URDF robot): "
                                         "results, figures and report")
    p.add_argument("--quick", action="store_true", help="a reduced protocol for smoke tests")
    p.add_argument("--runs", type=int, help="learning runs (default 5)")
    p.add_argument("--targets", type=int, help="targets per run (default 250)")
    p.add_argument("--sizes", type=_int_list, help="comma-separated N values (default 16 sizes, 1000 to 85000)")
    _worker_options(p)
    p.add_argument("--seed", type=int, help="random seed (default 0)")
    _loop_options(p)
    p.add_argument("--direction-weight", type=float,
                   help=f"weight of da in W (default {learning.direction_weight:g})")
    _learning_options(p)
    _chain_options(p)
    p.add_argument("--learner", choices=("grnn", "mlp"), default="grnn",
                   help="grnn (default): the paper's learner; mlp: also a perceptron trained on the same samples "
                        "at every N, side by side in the report and figure 6 (section 5.1)")
    p.add_argument("--yes", action="store_true", help=f"run with maps of more than {BIG_SAMPLES:,} samples (hours)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("sweep", help="a grid of learning and loop settings x runs, each point the protocol's ASMM "
                                     "error rates: a table, heat maps; resumable")
    p.add_argument("--param", action="append", metavar="NAME=V1,V2,...",
                   help="a learning or loop setting and its values, like direction_weight=0.5,1,2,4 (repeatable: "
                        "the grid is every combination)")
    p.add_argument("--quick", action="store_true", help="the reduced protocol of reproduce --quick")
    p.add_argument("--runs", type=int, help="learning runs per setting (default 5)")
    p.add_argument("--targets", type=int, help="targets per run (default 250)")
    p.add_argument("--sizes", type=_int_list, help="comma-separated N values (default 16 sizes, 1000 to 85000)")
    p.add_argument("--seed", type=int, help="random seed (default 0)")
    _worker_options(p)
    _loop_options(p)
    p.add_argument("--direction-weight", type=float,
                   help=f"weight of da in W when not swept (default {learning.direction_weight:g})")
    _learning_options(p)
    _chain_options(p)
    p.add_argument("--yes", action="store_true",
                   help=f"run a grid that learns more than {BIG_SWEEP_SAMPLES:,} samples or evaluates more than "
                        f"{BIG_SWEEP_REACHES:,} reaches in all (hours)")
    p.add_argument("--out", required=True, help="output folder; run again, it computes only the points missing")
    p.set_defaults(func=_cmd_sweep)

    from .kinematics.changes import BODY_CHANGES

    p = sub.add_parser("adapt", help="adaptation of the arm to a changed body: online ASMM against frozen maps, "
                                     "GSMM and a relearned map (learning curves, after-effects)")
    p.add_argument("--change", choices=BODY_CHANGES,
                   help="the body change (default: all of them): a 30 deg rotation of the sensed hand, a forearm 20 %% "
                        "longer, a 15 cm tool, the elbow's range halved")
    p.add_argument("--reaches", type=_reaches, metavar="N|B,A,W",
                   help="reaches after the change (default 300), or before, after and in the washout (50,300,100)")
    p.add_argument("--runs", type=int, help="runs per change (default 2)")
    p.add_argument("--samples", type=int, help="size N of the learned maps (default 10000)")
    p.add_argument("--learner", choices=("grnn", "mlp"),
                   help="grnn (default) or mlp: a perceptron trained on the GRNN's samples (and online on its stream)")
    p.add_argument("--seed", type=int, help="random seed (default 0)")
    p.add_argument("--workers", type=int, help="processes (default: all cores)")
    p.add_argument("--quick", action="store_true", help="a reduced experiment for smoke tests (rotation, 1 run, few reaches)")
    p.add_argument("--yes", action="store_true", help=f"run with maps of more than {BIG_SAMPLES:,} samples or more than "
                                                      f"{BIG_ADAPT_REACHES:,} reaches in all (hours)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=_cmd_adapt)

    p = sub.add_parser("demo", help="the gesture demo: video, BVH, figures and a summary")
    _add_animation_options(p)
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("animate", help="play a gesture file: video, BVH, figures and a summary")
    p.add_argument("gesture_file", help="a gesture file (YAML or JSON, see docs/gestures.md)")
    _add_animation_options(p)
    p.set_defaults(func=_cmd_animate)

    p = sub.add_parser("live", help="the character in a browser, following the targets you drag (needs asmm[live])")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve on (default 127.0.0.1: this machine only; another address is warned about)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; the next free one if taken)")
    p.add_argument("--gestures", action="append", metavar="DIR",
                   help="a folder of gesture files to play from the page (repeatable; the examples are always there)")
    p.add_argument("--gsmm", action="store_true", help="drive the arms with the true gradient instead of learned maps")
    p.add_argument("--cache-dir", help="where learned maps are kept (as for asmm demo)")
    p.add_argument("--out", default="out/live", help="where recordings are written (default out/live)")
    p.add_argument("--allow-origin", action="append", metavar="ORIGIN",
                   help="also answer pages from this origin, such as http://myhost:8080 (repeatable; by default the "
                        "viewer answers only its own address and localhost)")
    p.set_defaults(func=_cmd_live)
    return parser


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that the same clean-up as for Ctrl-C runs."""


def _on_sigterm(signum, frame):
    raise _Terminated()


def main(argv=None) -> int:
    """Run the command; returns the exit status (2 on bad input, 130 on Ctrl-C, 143 on SIGTERM)."""
    import signal
    import threading

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command in ("demo", "animate") and args.out is None:  # their default output folders
        args.out = "out/demo" if args.command == "demo" else str(Path("out") / Path(args.gesture_file).stem)
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return args.func(args)
    except (ASMMError, OSError) as exc:
        print(f"asmm {args.command}: error: {_name_option(str(exc))}", file=sys.stderr)
        return 2
    except _Terminated:
        print(f"asmm {args.command}: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print(f"asmm {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
