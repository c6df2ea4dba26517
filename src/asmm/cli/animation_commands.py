"""``asmm demo``, ``asmm animate`` and ``asmm live``: the character's gestures, played and written or shown."""

from __future__ import annotations

import sys

from ..fileio import check_output_folder
from . import support
from .support import Progress

__all__ = ["animate", "demo", "live", "play", "wrist_maps"]


def wrist_maps(character, cache_dir) -> dict:
    """The wrist maps of both arms, learned with a progress bar (first run only) or loaded from the cache."""
    from ..character.cache import wrist_maps as learned_or_cached

    bars = {}

    def learning(side, done, total):
        if side not in bars:
            bars[side] = Progress(f"learning the {side} arm map (first run only)", "samples")
        bars[side](done, total)

    import warnings

    from ..character.cache import CacheRepairWarning

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", CacheRepairWarning)
            maps, seconds = learned_or_cached(character, cache=cache_dir, progress=learning)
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


def play(program, character, args, warnings=()) -> int:
    """Learn or load the wrist maps, play ``program`` and write the files (shared by demo and animate)."""
    from ..animation import animate, is_animation_output

    check_output_folder(args.out, "--out", is_animation_output)
    support.check_render(program, args)  # --fps and --size checked there, by the estimate: before any learning
    for warning in warnings:
        support.warn(args, warning)
    maps = None if args.gsmm else wrist_maps(character, args.cache_dir)
    stages = {}

    def progress(stage, done, total):
        if stage not in stages:
            for bar in stages.values():
                bar.close()
            stages[stage] = Progress({"gestures": "playing", "video": "rendering the video"}[stage],
                                     {"gestures": "gestures"}.get(stage, "frames"))
        stages[stage](done, total)

    try:
        result = animate(program, args.out, character=character, maps=maps, gif=not args.no_gif, fps=args.fps,
                         size=args.size, view=args.view, progress=progress, render_check=support.render_check(args))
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


def demo(args) -> int:
    """``asmm demo``: the gesture demo."""
    from ..animation import demo_program
    from ..character.body import Character

    character = Character()
    return play(demo_program(character), character, args)


def animate(args) -> int:
    """``asmm animate``: play a gesture file."""
    from ..gestures import load_gesture_file
    from ..character.body import Character

    character = Character()
    program, warnings = load_gesture_file(args.gesture_file, character)
    return play(program, character, args, warnings)


def live(args) -> int:
    """``asmm live``: the character in a browser, until Ctrl-C."""
    import logging
    import time

    from ..character.body import Character
    from ..live.server import LiveViewer, check_host, default_gesture_dirs, is_loopback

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
        viewer.start_controllers(None if args.gsmm else wrist_maps(character, args.cache_dir))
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
