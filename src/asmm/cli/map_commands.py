"""``asmm learn``, ``asmm reach`` and ``asmm upgrade-map``, and the chain and settings the options name."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ASMMError
from ..fileio import check_not_input, check_output_file
from .support import Progress, check_map_size

__all__ = ["chain", "check_chain_options", "learn", "learning_settings", "loop_settings", "reach", "upgrade_map"]


# ---------------------------------------------------------------------- the options
def check_chain_options(args) -> None:
    """Refuse --urdf, --tip, --base and --height given in a way that names no one chain."""
    if (args.urdf is None) != (args.tip is None) or (args.base is not None and args.urdf is None):
        raise ASMMError("--urdf and --tip go together (and --base with them)")
    if args.urdf is not None and args.height is not None:
        raise ASMMError("--height is the body height of the arm preset and does not apply to a URDF robot (--urdf)")


def chain(args):
    """The chain of a command: the URDF robot of --urdf/--tip/--base, or the arm preset for --height."""
    from ..kinematics import human_arm

    check_chain_options(args)
    if args.urdf is None:
        return human_arm() if args.height is None else human_arm(args.height)
    from ..kinematics.urdf import load_urdf

    return load_urdf(args.urdf, tip=args.tip, base=args.base)


def learning_settings(defaults, args, **fixed):
    """The chain's learning ``defaults`` with the learning options given (and ``fixed`` fields)."""
    options = ("n_neighbors", "novelty", "epsilon", "joint_scale", "direction_weight")
    given = {k: getattr(args, k) for k in options if getattr(args, k, None) is not None}
    return replace(defaults, **given, **fixed) if given or fixed else defaults


def loop_settings(defaults, args):
    """The chain's loop ``defaults`` with the --tolerance and --limit-avoidance given."""
    given = {k: v for k, v in (("tolerance", args.tolerance), ("limit_avoidance", args.limit_avoidance)) if v is not None}
    return defaults.replace(**given) if given else defaults


# ---------------------------------------------------------------------- the commands
def learn(args) -> int:
    """``asmm learn``: learn a map and save it."""
    from ..control import ROBOT_LEARNING, LearningSettings, learn_asmm_map

    settings = learning_settings(ROBOT_LEARNING if args.urdf else LearningSettings(), args, n_samples=args.samples)
    check_map_size(settings.n_samples, "--samples", args.yes)
    out = check_output_file(args.out, "--out")  # checked before the learning, not only at the save
    check_not_input(out, {"--urdf": args.urdf})
    arm = chain(args)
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
    from ..control import ASMM, GSMM, ROBOT_LOOP, ASMMMap, LoopParameters
    from ..export import write_trajectory

    learned = None if args.gsmm else ASMMMap.load(args.model, allow_old=args.allow_old_format)
    if args.out:  # checked before the reach; the URDF robot the map was learned on is an input too
        robot_file = None if learned is None or learned.chain_source is None else learned.chain_source["urdf"]
        check_not_input(check_output_file(args.out, "--out"), {"--model": args.model, "--urdf": args.urdf,
                                                                "the map's URDF robot": robot_file})
    # the chain: --urdf, else the URDF robot the map was learned on, else the arm preset
    arm = learned.chain(args.model) if learned is not None and args.urdf is None and args.height is None else None
    arm = chain(args) if arm is None else arm
    robot = getattr(arm, "source", None) is not None
    params = loop_settings(ROBOT_LOOP if robot else LoopParameters(), args).replace(max_steps=args.max_steps)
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
