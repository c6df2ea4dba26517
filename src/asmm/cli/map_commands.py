"""``asmm learn``, ``asmm reach`` and ``asmm upgrade-map``, and the chain and settings the options name."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InvalidInputError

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
    target = np.asarray(args.target, dtype=float)
    _check_target(arm, target)
    if args.start is not None:
        q0 = np.radians(np.asarray(args.start, dtype=float))
        _check_start(arm, q0)
    else:
        q0 = arm.random_configurations(1, args.seed)[0]
    result = loop.reach(target, q0)
    word = "reached" if result.reached else f"not reached ({result.status})"
    print(f"{name}: {word} after {result.steps} steps ({result.steps * result.dt:.2f} s); residual distance {result.residual:.4f} m")
    if args.out:
        write_trajectory(args.out, arm, result)
        print(f"wrote {args.out}")
    return 0 if result.reached else 1


#: A target farther than this many times the chain's workspace radius from its base is refused (a unit mistake).
FAR_TARGET = 3.0


def _check_target(arm, target) -> None:
    """Refuse a target [m] so far beyond the chain's reach that it was surely given in another unit."""
    base = getattr(arm, "base", None)
    if target.shape != (3,) or not np.isfinite(target).all() or base is None:
        return  # (the loop names a malformed target itself)
    distance, radius = float(np.linalg.norm(target - base[:3, 3])), arm.workspace_radius()
    if distance > FAR_TARGET * radius:
        raise InvalidInputError(
            f"target is {distance:.4g} m from the chain's base, more than {FAR_TARGET:g} times its reach of "
            f"{radius:.3g} m: give it in metres (in millimetres it would be {distance / 1000:.3g} m away)")


def _check_start(arm, q0) -> None:
    """Refuse a start [rad] outside the chain's joint limits, naming the joint (it was clipped without a word)."""
    if q0.shape != (arm.n_dof,) or not np.isfinite(q0).all():
        return  # (the loop names a malformed start itself)
    names = getattr(arm, "joint_names", None) or [f"joint {i}" for i in range(arm.n_dof)]
    for name, value, low, high in zip(names, q0, arm.lower, arm.upper):
        if not low - 1e-9 <= value <= high + 1e-9:
            raise InvalidInputError(
                f"q0 must be within the joint limits: {name} at {np.degrees(value):.4g} deg is outside "
                f"{np.degrees(low):.4g} to {np.degrees(high):.4g} deg")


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
