"""The options of the ``asmm`` command; each command is a function of :mod:`asmm.cli`.

The options that set a library setting are built from its field (:func:`~asmm.cli.options.add_setting`):
their help shows the library's default, read from the field, the chain's defaults or a library
constant, never written here.
"""

from __future__ import annotations

import argparse

from .. import __version__, estimates
from .options import add_option, add_setting, image_size, name_option, reaches_value

__all__ = ["build_parser", "image_size", "name_option"]


class _DeprecatedAlias(argparse.Action):
    """An old name of an option: sets the new option's value and notes the old name, warned about at the start."""

    def __init__(self, option_strings, dest, new: str, **kwargs):
        self.new = new
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        namespace.deprecated = [*getattr(namespace, "deprecated", []), (option_string, self.new)]


# ---------------------------------------------------------------------- option groups
def _animation_options(p) -> None:
    from ..render.camera import DEFAULT_SIZE, DEFAULT_VIEW, VIEWS
    from ..render.checks import DEFAULT_FPS

    p.add_argument("--out", default=None, help="output folder (default: out/demo or out/<file name>)")
    p.add_argument("--cache-dir", help="where learned maps are kept (default: $ASMM_CACHE_DIR, $XDG_CACHE_HOME/asmm or ~/.cache/asmm)")
    p.add_argument("--gsmm", action="store_true", help="drive the arms with the true gradient instead of learned maps")
    add_option(p, "--fps", type=int, default=DEFAULT_FPS, help="video frame rate")
    p.add_argument("--no-gif", action="store_true", help="skip the GIF")
    add_option(p, "--view", choices=tuple(VIEWS), default=DEFAULT_VIEW,
               help="the camera: front (centred on the body), three-quarter (from the front right), side (from the "
                    "right) or top (from above, in front)")
    add_option(p, "--size", type=image_size, default=DEFAULT_SIZE, metavar="WxH", shown=f"{DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}",
               help="video and still size in pixels, both even; the GIF is half of it")
    p.add_argument("--yes", action="store_true",
                   help=f"render even when the estimate is above {estimates.RENDER_CONFIRM / 60:.0f} min (long motions, "
                        "high --fps and --size); the estimate is printed above 1 min")


def _learning_options(p) -> None:
    """The learning's options, whose defaults are the chain's (read by :func:`~asmm.cli.map_commands.learning_settings`)."""
    from ..control.settings import LearningSettings

    for name in ("n_neighbors", "novelty", "epsilon", "joint_scale"):
        add_setting(p, LearningSettings, name, by_chain=True)


def _loop_options(p) -> None:
    """--tolerance and --limit-avoidance, whose defaults are the chain's (read by :func:`~asmm.cli.map_commands.loop_settings`)."""
    from ..control.settings import LoopParameters

    for name in ("tolerance", "limit_avoidance"):
        add_setting(p, LoopParameters, name, by_chain=True)


def _worker_options(p) -> None:
    """--workers and --dask-address (read by :func:`~asmm.cli.support.workers_option` and the library)."""
    p.add_argument("--workers", type=int,
                   help="processes (default: all cores); with --dask-address local, the cluster's worker processes")
    p.add_argument("--dask-address", metavar="ADDRESS",
                   help="run the tasks on a Dask cluster: its scheduler's address like tcp://host:8786, or 'local' "
                        "for a local cluster of --workers processes (needs asmm[cluster]; docs/cluster.md)")
    p.add_argument("--scheduler", dest="dask_address", metavar="ADDRESS", action=_DeprecatedAlias, new="--dask-address",
                   help=argparse.SUPPRESS)


def _chain_options(p) -> None:
    """--height for the arm preset, or --urdf, --tip and --base for a robot (read by :func:`~asmm.cli.map_commands.chain_source`)."""
    from ..chain_source import ChainSource

    for name in ("height", "urdf", "tip", "base"):
        add_setting(p, ChainSource, name)


def _protocol_options(p, runs_help: str) -> None:
    """--runs, --targets, --sizes and --seed of the protocol (read by :func:`~asmm.cli.experiment_commands.protocol_settings`)."""
    from ..experiments.protocol import ReproduceSettings

    add_setting(p, ReproduceSettings, "runs", help=runs_help)
    for name in ("n_targets", "sizes"):
        add_setting(p, ReproduceSettings, name)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``asmm`` command."""
    from ..control.settings import LearningSettings, LoopParameters
    from ..experiments.adaptation import AdaptSettings
    from ..experiments.protocol import ReproduceSettings
    from ..live.server import DEFAULT_HOST, DEFAULT_OUT_DIR, DEFAULT_PORT
    from . import animation_commands, experiment_commands, map_commands

    parser = argparse.ArgumentParser(
        prog="asmm",
        description="Expressive gesture animation with learned sensory-motor models (GSMM, ASMM).",
    )
    parser.add_argument("--version", action="version", version=f"asmm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("learn", help="learn an ASMM map of the arm preset (or of a URDF robot) and save it")
    add_setting(p, LearningSettings, "n_samples", required=True)
    p.add_argument("--out", required=True, help="file to write (.npz)")
    add_option(p, "--seed", type=int, default=0, help="random seed")
    p.add_argument("--yes", action="store_true", help=f"learn a map of more than {estimates.BIG_SAMPLES:,} samples (minutes, large files)")
    _chain_options(p)
    _learning_options(p)
    p.set_defaults(func=map_commands.learn)

    p = sub.add_parser("reach", help="one reach of the arm towards a target")
    p.add_argument("--target", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"), help="target [m]")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--model", help="a map written by 'asmm learn' (ASMM)")
    group.add_argument("--gsmm", action="store_true", help="use the true gradient (GSMM)")
    p.add_argument("--start", type=float, nargs="+", metavar="DEG",
                   help="initial joint angles [deg], one per joint (default: random)")
    add_option(p, "--seed", type=int, default=0, help="seed of the random start")
    _loop_options(p)
    add_setting(p, LoopParameters, "max_steps", by_chain=True)
    _chain_options(p)
    p.add_argument("--out", help="write the trajectory to this CSV file")
    p.add_argument("--allow-old-format", action="store_true",
                   help="read a map of format version 1 or 2, whose checksum does not cover its settings "
                        "(see 'asmm upgrade-map')")
    p.set_defaults(func=map_commands.reach)

    p = sub.add_parser("upgrade-map", help="show what a map file of an older format holds and save it in the "
                                           "current format")
    p.add_argument("model", help="a map file written by 'asmm learn' (of any format version)")
    p.add_argument("--out", required=True, help="the file to write (.npz); not the map file itself")
    p.set_defaults(func=map_commands.upgrade_map)

    p = sub.add_parser("reproduce", help="the experiments of paper section 6.3 (on the arm or a URDF robot): "
                                         "results, figures and report")
    p.add_argument("--quick", action="store_true", help="a reduced protocol for smoke tests")
    _protocol_options(p, "learning runs")
    _worker_options(p)
    add_setting(p, ReproduceSettings, "seed")
    _loop_options(p)
    add_setting(p, LearningSettings, "direction_weight", by_chain=True)
    _learning_options(p)
    _chain_options(p)
    add_setting(p, ReproduceSettings, "learner")
    p.add_argument("--yes", action="store_true", help=f"run with maps of more than {estimates.BIG_SAMPLES:,} samples (hours)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=experiment_commands.reproduce)

    p = sub.add_parser("sweep", help="a grid of learning and loop settings x runs, each point the protocol's ASMM "
                                     "error rates: a table, heat maps; resumable")
    p.add_argument("--param", action="append", metavar="NAME=V1,V2,...",
                   help="a learning or loop setting and its values, like direction_weight=0.5,1,2,4 (repeatable: "
                        "the grid is every combination)")
    p.add_argument("--quick", action="store_true", help="the reduced protocol of reproduce --quick")
    _protocol_options(p, "learning runs per setting")
    add_setting(p, ReproduceSettings, "seed")
    _worker_options(p)
    _loop_options(p)
    add_setting(p, LearningSettings, "direction_weight", help="weight of da in W when not swept", by_chain=True)
    _learning_options(p)
    _chain_options(p)
    p.add_argument("--yes", action="store_true",
                   help=f"run a grid that learns more than {estimates.BIG_SWEEP_SAMPLES:,} samples or evaluates more than "
                        f"{estimates.BIG_SWEEP_REACHES:,} reaches in all (hours)")
    p.add_argument("--out", required=True, help="output folder; run again, it computes only the points missing")
    p.set_defaults(func=experiment_commands.sweep)

    p = sub.add_parser("adapt", help="adaptation of the arm to a changed body: online ASMM against frozen maps, "
                                     "GSMM and a relearned map (learning curves, after-effects)")
    add_setting(p, AdaptSettings, "changes")
    add_setting(p, AdaptSettings, "reaches", type=reaches_value)
    add_setting(p, AdaptSettings, "runs")
    add_setting(p, AdaptSettings, "n_samples")
    add_setting(p, AdaptSettings, "learner")
    add_setting(p, AdaptSettings, "seed")
    p.add_argument("--workers", type=int, help="processes (default: all cores)")
    p.add_argument("--quick", action="store_true", help="a reduced experiment for smoke tests (rotation, 1 run, few reaches)")
    p.add_argument("--yes", action="store_true", help=f"run with maps of more than {estimates.BIG_SAMPLES:,} samples or more than "
                                                      f"{estimates.BIG_ADAPT_REACHES:,} reaches in all (hours)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=experiment_commands.adapt)

    p = sub.add_parser("demo", help="the gesture demo: video, BVH, figures and a summary")
    _animation_options(p)
    p.set_defaults(func=animation_commands.demo)

    p = sub.add_parser("animate", help="play a gesture file: video, BVH, figures and a summary")
    p.add_argument("gesture_file", help="a gesture file (YAML or JSON, see docs/gestures.md)")
    _animation_options(p)
    p.set_defaults(func=animation_commands.animate)

    p = sub.add_parser("live", help="the character in a browser, following the targets you drag (needs asmm[live])")
    add_option(p, "--host", default=DEFAULT_HOST,
               help="address to serve on; the default is this machine only, another address is warned about")
    add_option(p, "--port", type=int, default=DEFAULT_PORT, help="port; the next free one if taken")
    p.add_argument("--gestures", action="append", metavar="DIR",
                   help="a folder of gesture files to play from the page (repeatable; the examples are always there)")
    p.add_argument("--gsmm", action="store_true", help="drive the arms with the true gradient instead of learned maps")
    p.add_argument("--cache-dir", help="where learned maps are kept (as for asmm demo)")
    add_option(p, "--out", default=DEFAULT_OUT_DIR, help="where recordings are written")
    p.add_argument("--allow-origin", action="append", metavar="ORIGIN",
                   help="also answer pages from this origin, such as http://myhost:8080 (repeatable; by default the "
                        "viewer answers only its own address and localhost)")
    p.set_defaults(func=animation_commands.live)
    return parser
