"""The options of the ``asmm`` command and their types; each command is a function of :mod:`asmm.cli`."""

from __future__ import annotations

import argparse

from .. import __version__, estimates

__all__ = ["OPTIONS", "build_parser", "image_size", "int_list", "name_option", "reaches_value", "tolerance_value"]


# ---------------------------------------------------------------------- argument types
def int_list(text: str) -> tuple:
    """Comma-separated integers (their values are checked by the library)."""
    try:
        return tuple(int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers like 1000,5000,85000, got {text!r}") from None


def image_size(text: str) -> tuple:
    """An image size WIDTHxHEIGHT [px]: two even integers from 32 to MAX_SIZE (H.264 needs even sizes)."""
    from ..render.checks import MAX_SIZE

    parts = text.lower().replace(" ", "").split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels like 720x960, got {text!r}") from None
    if not all(32 <= v <= MAX_SIZE and v % 2 == 0 for v in (width, height)):
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT as two even numbers of pixels from 32 to {MAX_SIZE} like 720x960, got {text!r}")
    return width, height


def tolerance_value(text: str):
    """A distance in metres, or a share of the chain's reach like 5%."""
    if text.strip().endswith("%"):
        return text.strip()
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a distance in metres or a share of the reach like 5%, got {text!r}") from None


def reaches_value(text: str) -> tuple:
    """Reaches after the change (``300``), or before, after and in the washout (``50,300,100``)."""
    parts = int_list(text)
    if len(parts) not in (1, 3):
        raise argparse.ArgumentTypeError(f"expected N (reaches after the change) or BEFORE,AFTER,WASHOUT, got {text!r}")
    return parts


#: The option that carries each library parameter, for error messages: "n_samples (--samples) must be ...".
OPTIONS = {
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
    "dask_address": "--dask-address",
}


def name_option(message: str) -> str:
    """Put the command-line option beside the library parameter that a message starts with."""
    name, space, rest = message.partition(" ")
    option = OPTIONS.get(name)
    return f"{name} ({option}) {rest}" if option and space else message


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
    from ..render.camera import DEFAULT_SIZE, VIEWS

    p.add_argument("--out", default=None, help="output folder (default: out/demo or out/<file name>)")
    p.add_argument("--cache-dir", help="where learned maps are kept (default: $ASMM_CACHE_DIR, $XDG_CACHE_HOME/asmm or ~/.cache/asmm)")
    p.add_argument("--gsmm", action="store_true", help="drive the arms with the true gradient instead of learned maps")
    p.add_argument("--fps", type=int, default=25, help="video frame rate (default 25)")
    p.add_argument("--no-gif", action="store_true", help="skip the GIF")
    p.add_argument("--view", choices=tuple(VIEWS), default="front",
                   help="the camera: front (the default, centred on the body), three-quarter (from the front right), "
                        "side (from the right) or top (from above, in front)")
    p.add_argument("--size", type=image_size, default=DEFAULT_SIZE, metavar="WxH",
                   help=f"video and still size in pixels, both even (default {DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}; "
                        "the GIF is half of it)")
    p.add_argument("--yes", action="store_true",
                   help=f"render even when the estimate is above {estimates.RENDER_CONFIRM / 60:.0f} min (long motions, "
                        "high --fps and --size); the estimate is printed above 1 min")


def _learning_options(p) -> None:
    """The learning's options, whose defaults are the chain's (read by :func:`~asmm.cli.map_commands.learning_settings`)."""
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
    """--tolerance and --limit-avoidance, whose defaults are the chain's (read by :func:`~asmm.cli.map_commands.loop_settings`)."""
    p.add_argument("--tolerance", type=tolerance_value,
                   help="reached below this distance [m], or a share of the chain's reach like 5%% "
                        "(default 0.05 for the arm, 5%% with --urdf)")
    p.add_argument("--limit-avoidance", type=float, metavar="WEIGHT",
                   help="push the joints towards the middle of their ranges with this weight "
                        "(default 0, the paper's loop, for the arm; 0.5 with --urdf)")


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
    """--height for the arm preset, or --urdf, --tip and --base for a robot (read by :func:`~asmm.cli.map_commands.chain`)."""
    p.add_argument("--height", type=float, help="body height of the arm [m] (default 1.75; not with --urdf)")
    p.add_argument("--urdf", help="the chain of this URDF robot instead of the arm (needs asmm[urdf])")
    p.add_argument("--tip", help="with --urdf: the link whose origin is the end point")
    p.add_argument("--base", help="with --urdf: the link the chain starts from (default: the root link)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``asmm`` command."""
    from ..control import LearningSettings, LoopParameters
    from . import animation_commands, experiment_commands, map_commands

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
    p.add_argument("--seed", type=int, default=0, help="seed of the random start (default 0)")
    _loop_options(p)
    p.add_argument("--max-steps", type=int, default=loop.max_steps,
                   help=f"longest reach [steps] (default {loop.max_steps})")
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
    p.add_argument("--runs", type=int, help="learning runs (default 5)")
    p.add_argument("--targets", type=int, help="targets per run (default 250)")
    p.add_argument("--sizes", type=int_list, help="comma-separated N values (default 16 sizes, 1000 to 85000)")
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
    p.add_argument("--yes", action="store_true", help=f"run with maps of more than {estimates.BIG_SAMPLES:,} samples (hours)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=experiment_commands.reproduce)

    p = sub.add_parser("sweep", help="a grid of learning and loop settings x runs, each point the protocol's ASMM "
                                     "error rates: a table, heat maps; resumable")
    p.add_argument("--param", action="append", metavar="NAME=V1,V2,...",
                   help="a learning or loop setting and its values, like direction_weight=0.5,1,2,4 (repeatable: "
                        "the grid is every combination)")
    p.add_argument("--quick", action="store_true", help="the reduced protocol of reproduce --quick")
    p.add_argument("--runs", type=int, help="learning runs per setting (default 5)")
    p.add_argument("--targets", type=int, help="targets per run (default 250)")
    p.add_argument("--sizes", type=int_list, help="comma-separated N values (default 16 sizes, 1000 to 85000)")
    p.add_argument("--seed", type=int, help="random seed (default 0)")
    _worker_options(p)
    _loop_options(p)
    p.add_argument("--direction-weight", type=float,
                   help=f"weight of da in W when not swept (default {learning.direction_weight:g})")
    _learning_options(p)
    _chain_options(p)
    p.add_argument("--yes", action="store_true",
                   help=f"run a grid that learns more than {estimates.BIG_SWEEP_SAMPLES:,} samples or evaluates more than "
                        f"{estimates.BIG_SWEEP_REACHES:,} reaches in all (hours)")
    p.add_argument("--out", required=True, help="output folder; run again, it computes only the points missing")
    p.set_defaults(func=experiment_commands.sweep)

    from ..kinematics.changes import BODY_CHANGES

    p = sub.add_parser("adapt", help="adaptation of the arm to a changed body: online ASMM against frozen maps, "
                                     "GSMM and a relearned map (learning curves, after-effects)")
    p.add_argument("--change", choices=BODY_CHANGES,
                   help="the body change (default: all of them): a 30 deg rotation of the sensed hand, a forearm 20 %% "
                        "longer, a 15 cm tool, the elbow's range halved")
    p.add_argument("--reaches", type=reaches_value, metavar="N|B,A,W",
                   help="reaches after the change (default 300), or before, after and in the washout (50,300,100)")
    p.add_argument("--runs", type=int, help="runs per change (default 2)")
    p.add_argument("--samples", type=int, help="size N of the learned maps (default 10000)")
    p.add_argument("--learner", choices=("grnn", "mlp"),
                   help="grnn (default) or mlp: a perceptron trained on the GRNN's samples (and online on its stream)")
    p.add_argument("--seed", type=int, help="random seed (default 0)")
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
    p.set_defaults(func=animation_commands.live)
    return parser
