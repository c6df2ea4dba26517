"""``asmm reproduce``, ``asmm sweep`` and ``asmm adapt``: the experiments, with progress and their limits."""

from __future__ import annotations

import shlex
import sys
import time
from dataclasses import replace
from pathlib import Path

from .. import estimates
from ..errors import ASMMError
from ..fileio import check_output_folder
from .map_commands import chain_source, learning_settings, loop_settings
from .options import given, option_table
from .support import Progress, check_map_size, warn, workers_option

__all__ = ["adapt", "protocol_settings", "reproduce", "run_experiment", "sweep"]


def protocol_settings(args, outputs):
    """The protocol's settings of reproduce and sweep: --quick, --runs, --targets, --sizes, --seed, --learner, the
    chain, the learning and loop options, and their limits (--yes), all checked before any work; ``outputs`` tells
    the names of the files the command writes (see :func:`~asmm.fileio.check_output_folder`)."""
    from ..experiments import QUICK, ReproduceSettings

    # the chain's options checked before any work, as learn and reach do; the settings below load
    # the chain (once), refusing a bad file or link
    source = chain_source(args)
    check_output_folder(args.out, "--out", outputs)
    if args.dask_address is not None:
        from ..parallel.cluster import check_dask_address

        check_dask_address(args.dask_address)
    protocol = dict(QUICK) if args.quick else {}
    protocol.update(given(args, ReproduceSettings, ("runs", "n_targets", "sizes", "seed", "learner")))
    # the learning and the loop default to the chain's (the paper's for the arm); options change them
    settings = ReproduceSettings(**protocol, height=source.height, urdf=source.urdf, tip=source.tip, base=source.base)
    changes = {"learning": learning_settings(settings.learning, args), "loop": loop_settings(settings.loop, args)}
    settings = replace(settings, **changes)
    check_map_size(max(settings.sizes), "--sizes", args.yes)
    return settings


def run_experiment(name: str, run, settings, out, workers: int, timed: bool = False, **options) -> int:
    """Run ``run(settings, out, ...)`` (reproduce, sweep, adapt) with progress and list the files it wrote."""
    progress = Progress(name, "tasks")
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


def reproduce(args) -> int:
    """``asmm reproduce``: the protocol of paper section 6.3."""
    from ..experiments import reproduce as run
    from ..experiments.reproduce import is_reproduce_output

    workers = workers_option(args)
    settings = protocol_settings(args, is_reproduce_output)
    return run_experiment("reproduce", run, settings, args.out, workers, dask_address=args.dask_address)


def _check_sweep_cost(settings, yes: bool) -> None:
    """Refuse a grid above :data:`~asmm.estimates.BIG_SWEEP_SAMPLES` or :data:`~asmm.estimates.BIG_SWEEP_REACHES` without --yes."""
    from ..experiments.sweep import sweep_cost

    if yes:
        return
    cost, protocol = sweep_cost(settings), settings.protocol
    if cost.samples > estimates.BIG_SWEEP_SAMPLES:
        hours = estimates.learning_estimate(cost.samples).seconds / 3600.0
        raise ASMMError(f"param: the grid asks for {cost.points:,} points (settings x {protocol.runs} runs) "
                        f"of maps of up to {protocol.sizes[-1]:,} samples, {cost.samples:,} samples learned in all, more "
                        f"than {estimates.BIG_SWEEP_SAMPLES:,}: about {hours:,.1f} h of learning on one core or more; "
                        "pass --yes to run it anyway")
    if cost.reaches > estimates.BIG_SWEEP_REACHES:
        raise ASMMError(f"param: the grid asks for {cost.points:,} points evaluated at {len(protocol.sizes)} sizes "
                        f"with {protocol.n_targets:,} targets each, {cost.reaches:,} reaches in all, more than "
                        f"{estimates.BIG_SWEEP_REACHES:,}; pass --yes to run it anyway")


def sweep(args) -> int:
    """``asmm sweep``: a grid of settings, resumable; says what it computed and reused."""
    from ..experiments import sweep as sweep_module
    from ..experiments.sweep_params import parse_grid

    workers = workers_option(args)
    grid = parse_grid(args.param)
    for name in grid:
        if getattr(args, name, None) is not None:
            raise ASMMError(f"param {name} is swept with --param and fixed with {option_table().get(name)}: expected "
                            "one of them, got both")
    settings = sweep_module.SweepSettings(grid, protocol_settings(args, sweep_module.is_sweep_output))
    _check_sweep_cost(settings, args.yes)
    code = run_experiment("sweep", sweep_module.sweep, settings, args.out, workers, timed=True,
                          dask_address=args.dask_address)
    summary = sweep_module.read_summary(args.out)
    print(f"{summary['points']} points: {summary['computed']} computed, {summary['reused']} already in "
          f"{Path(args.out) / 'points'}")
    why = summary.get("damaged_points_why", {})
    for name in summary["damaged_points_recomputed"]:
        warn(args, f"points/{name} did not hold its point: computed again ({why.get(name, 'unreadable')})")
    if summary["figures_skipped"]:
        warn(args, f"{summary['figures_skipped']} heat maps not drawn (more combinations than the figures drawn); the "
                   "table has them all")
    return code


def adapt(args) -> int:
    """``asmm adapt``: adaptation to a changed body."""
    from ..experiments import ADAPT_QUICK, AdaptSettings, adapt as run
    from ..experiments.adaptation import CONTROLLERS

    from ..fields import describe

    values = dict(ADAPT_QUICK) if args.quick else {}
    if args.changes is not None:
        values["changes"] = (args.changes,)
    if args.reaches is not None:
        base = values.get("reaches", describe(AdaptSettings, "reaches").default)
        values["reaches"] = args.reaches if len(args.reaches) == 3 else (base[0], args.reaches[0], base[2])
    values.update(given(args, AdaptSettings, ("runs", "n_samples", "seed", "learner")))
    settings = AdaptSettings(**values)
    check_map_size(settings.n_samples, "--samples", args.yes)
    reaches = settings.n_reaches
    if reaches > estimates.BIG_ADAPT_REACHES and not args.yes:
        hours = estimates.reaching_seconds(reaches) / 3600.0
        raise ASMMError(f"--reaches, --runs and --change: the experiment simulates {reaches:,} reaches "
                        f"({sum(settings.reaches):,} per run x {settings.runs} runs x {len(settings.changes)} changes x "
                        f"{len(CONTROLLERS)} controllers), more "
                        f"than {estimates.BIG_ADAPT_REACHES:,}: about {hours:,.1f} h on one core; pass --yes to run it "
                        "anyway")
    return run_experiment("adapt", run, settings, args.out, workers_option(args), timed=True)
