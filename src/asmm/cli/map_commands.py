"""``asmm learn``, ``asmm reach`` and ``asmm upgrade-map``, and the chain and settings the options name."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..fileio import check_not_input, check_output_file
from .options import given
from .support import Progress, check_map_size

__all__ = ["chain_source", "learn", "learning_settings", "loop_settings", "reach", "upgrade_map"]


# ---------------------------------------------------------------------- the options
def chain_source(args):
    """The :class:`~asmm.chain_source.ChainSource` of --urdf, --tip, --base and --height, checked (not loaded)."""
    from ..chain_source import ChainSource

    return ChainSource(**given(args, ChainSource))


def learning_settings(defaults, args, **fixed):
    """The chain's learning ``defaults`` with the learning options given (and ``fixed`` fields)."""
    from ..control.settings import LearningSettings

    changes = {**given(args, LearningSettings, ("n_neighbors", "novelty", "epsilon", "joint_scale", "direction_weight")),
               **fixed}
    return replace(defaults, **changes) if changes else defaults


def loop_settings(defaults, args):
    """The chain's loop ``defaults`` with the --tolerance, --limit-avoidance and --max-steps given."""
    from ..control.settings import LoopParameters

    changes = given(args, LoopParameters, ("tolerance", "limit_avoidance", "max_steps"))
    return defaults.replace(**changes) if changes else defaults


# ---------------------------------------------------------------------- the commands
def learn(args) -> int:
    """``asmm learn``: learn a map and save it."""
    from ..control import learn_asmm_map

    source = chain_source(args)
    learning, _ = source.defaults()
    settings = learning_settings(learning, args, n_samples=args.n_samples)
    check_map_size(settings.n_samples, "--samples", args.yes)
    out = check_output_file(args.out, "--out")  # checked before the learning, not only at the save
    check_not_input(out, {"--urdf": source.urdf})
    arm = source.load()
    progress = Progress("learning", "samples")
    try:
        learned = learn_asmm_map(arm, settings, rng=args.seed, progress=progress)
    finally:
        progress.close()
    path = learned.save(out)
    print(f"learned {learned.n_samples} samples from {learned.n_candidates} candidates; wrote {path}")
    return 0


def reach(args) -> int:
    """``asmm reach``: one reach towards a target; exit status 1 when it is not reached."""
    from ..control import ASMM, GSMM, ASMMMap
    from ..control.settings import chain_defaults
    from ..export import write_trajectory

    source = chain_source(args)
    learned = None if args.gsmm else ASMMMap.load(args.model, allow_old=args.allow_old_format)
    if args.out:  # checked before the reach; the URDF robot the map was learned on is an input too
        robot_file = None if learned is None or learned.chain_source is None else learned.chain_source["urdf"]
        check_not_input(check_output_file(args.out, "--out"), {"--model": args.model, "--urdf": args.urdf,
                                                                "the map's URDF robot": robot_file})
    # the chain: --urdf, else the URDF robot the map was learned on, else the arm preset
    arm = learned.chain(args.model) if learned is not None and args.urdf is None and args.height is None else None
    arm = source.load() if arm is None else arm
    _, loop = chain_defaults(getattr(arm, "source", None) is not None)  # a URDF robot's chain has a source
    params = loop_settings(loop, args)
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
        write_trajectory(args.out, arm, result)
        print(f"wrote {args.out}")
    return 0 if result.reached else 1


def upgrade_map(args) -> int:
    """``asmm upgrade-map``: say what an older map file holds and save it in the current format."""
    from ..control.learned_map import FORMAT_VERSION, upgrade_map as upgrade

    out = check_output_file(args.out, "--out")
    check_not_input(out, {"the map file given": args.model})
    learned, version = upgrade(args.model, out)
    print(f"{args.model} (format version {version}) holds:")
    print("  " + learned.describe().replace("\n", "\n  "))
    if version < FORMAT_VERSION:
        print(f"its checksum covered the arrays only: check the settings and the chain above before using {out}")
    print(f"wrote {out} (format version {FORMAT_VERSION}, its checksum covering all of it)")
    return 0
