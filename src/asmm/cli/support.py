"""What the commands share beside their arguments: progress bars, SIGTERM, and the checks of costly work.

The costs are the library's estimates (:mod:`asmm.estimates`); this module words the refusal of
work above their limits in terms of the command's options.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

from .. import estimates, parallel
from ..errors import ASMMError

__all__ = ["Progress", "Terminated", "check_map_size", "check_render", "render_check", "render_refusal",
           "sigterm_interrupts", "warn", "workers_option"]


# ---------------------------------------------------------------------- output
def warn(args, message: str) -> None:
    """``asmm COMMAND: warning: message`` on stderr."""
    print(f"asmm {args.command}: warning: {message}", file=sys.stderr)


class Progress:
    """A tqdm bar on a terminal, nothing in a pipe: ``progress(done, total, label)``."""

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


# ---------------------------------------------------------------------- signals
class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that the same clean-up as for Ctrl-C runs."""


def _on_sigterm(signum, frame):
    raise Terminated()


@contextlib.contextmanager
def sigterm_interrupts():
    """Within the block, SIGTERM raises :class:`Terminated` in the main thread (elsewhere: nothing changes)."""
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


# ---------------------------------------------------------------------- workers
def workers_option(args) -> int:
    """--workers checked before any work (all cores by default); a warning when it exceeds the cores this
    process may use, or when a Dask scheduler's own workers run the tasks."""
    cores = parallel.core_count()
    workers = parallel.check_workers(cores if args.workers is None else args.workers)
    address = getattr(args, "dask_address", None)
    if address is not None and address != "local":
        if args.workers is not None:
            warn(args, f"--workers is not used with --dask-address {address}: the cluster's workers run the tasks")
    elif workers > cores:
        warn(args, f"--workers {workers} is more than the {cores} cores of this machine: the processes will share "
                   "them, which is slower, not faster")
    return workers


# ---------------------------------------------------------------------- costs
def check_map_size(n_samples: int, option: str, yes: bool) -> None:
    """Refuse a map of more than :data:`~asmm.estimates.BIG_SAMPLES` samples without --yes, saying what it costs."""
    estimate = estimates.learning_estimate(n_samples)
    if yes or not estimate.big:
        return
    raise ASMMError(f"{option} asks for a map of {n_samples:,} samples, more than {estimates.BIG_SAMPLES:,}: about "
                    f"{estimate.seconds / 60.0:,.0f} min of learning or more and {estimate.bytes / 1e6:,.0f} MB per map; "
                    "pass --yes to run it anyway")


def render_refusal(estimate, args, at_least: bool = False) -> str | None:
    """Why a render of ``estimate`` needs --yes or --no-gif (None when it does not), saying what it would cost."""
    if not args.yes and estimate.seconds > estimates.RENDER_CONFIRM:
        return (f"the video and stills would take {estimate.describe('at least' if at_least else 'about')}, more "
                f"than the {estimates.RENDER_CONFIRM / 60:.0f} min a render may take without --yes (--fps {args.fps:g}, "
                f"--size {args.size[0]}x{args.size[1]}); lower --fps or --size, or pass --yes to render it anyway")
    memory = estimates.machine_memory()
    if memory is not None and estimate.memory > memory / 2:
        size = estimates.format_bytes
        return (f"the GIF would keep {'at least ' if at_least else ''}{size(estimate.memory)} of frames in memory until "
                f"it is written ({estimate.frames:,} frames of {args.size[0]}x{args.size[1]} px at --fps {args.fps:g}), "
                f"more than half of this machine's {size(memory)}, even with --yes; pass --no-gif (the MP4 is written "
                "frame by frame), or lower --fps or --size")
    return None


def check_render(program, args) -> None:
    """Refuse before any work a render that takes too long without --yes even for the shortest motion ``program`` makes."""
    from ..animation import duration_bounds

    shortest, _ = duration_bounds(program)
    estimate = estimates.render_estimate(shortest, args.fps, args.size, gif=not args.no_gif, stills=len(program.gestures))
    problem = render_refusal(estimate, args, at_least=True)
    if problem:
        raise ASMMError(problem)


def render_check(args):
    """The check of the render once the motion is played (see :func:`asmm.animation.animate`)."""

    def check(estimate):
        problem = render_refusal(estimate, args)
        if problem:
            raise ASMMError(problem)
        if estimate.seconds > estimates.RENDER_NOTICE:
            print(f"asmm {args.command}: rendering {estimate.describe()}", file=sys.stderr, flush=True)

    return check
