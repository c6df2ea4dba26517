"""The ``asmm`` command: argument parsing (:mod:`~asmm.cli.parser`, its options built from the library's
settings by :mod:`~asmm.cli.options`) and dispatch to one library call per command.

The commands are in :mod:`~asmm.cli.map_commands` (learn, reach, upgrade-map),
:mod:`~asmm.cli.experiment_commands` (reproduce, sweep, adapt) and
:mod:`~asmm.cli.animation_commands` (demo, animate, live); what they share (progress bars,
SIGTERM, the limits of costly work) in :mod:`~asmm.cli.support`.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ASMMError
from .parser import build_parser, name_option
from .support import Terminated, sigterm_interrupts, warn

__all__ = ["main", "build_parser"]


def main(argv=None) -> int:
    """Run the command; returns the exit status (2 on bad input, 130 on Ctrl-C, 143 on SIGTERM)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    for old, new in getattr(args, "deprecated", ()):
        warn(args, f"{old} is deprecated: use {new}")
    if args.command in ("demo", "animate") and args.out is None:  # their default output folders
        args.out = "out/demo" if args.command == "demo" else str(Path("out") / Path(args.gesture_file).stem)
    with sigterm_interrupts():
        try:
            return args.func(args)
        except (ASMMError, OSError) as exc:
            print(f"asmm {args.command}: error: {name_option(str(exc))}", file=sys.stderr)
            return 2
        except Terminated:
            print(f"asmm {args.command}: terminated", file=sys.stderr)
            return 143
        except KeyboardInterrupt:
            print(f"asmm {args.command}: interrupted", file=sys.stderr)
            return 130
