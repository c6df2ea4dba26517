"""Figures of a motion: speed profiles of the controlled points, loop errors, expressivity comparisons.

Drawn with matplotlib on an Agg canvas of their own (no pyplot, the user's
backend is left alone) and written atomically as PNG files.

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> from asmm.character.body import Character
>>> from asmm.motion import Motion
>>> c = Character()
>>> q = {n: np.zeros((3, ch.n_dof)) for n, ch in c.chains.items()}
>>> q["right_arm"][:, 0] = [0.0, 0.1, 0.2]
>>> m = Motion(c, [0.0, 0.02, 0.04], q)
>>> with tempfile.TemporaryDirectory() as d:
...     p = plot_speed_profiles(m, pathlib.Path(d) / "speed.png")
...     p.stat().st_size > 0
True
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..character.arm import chain_name, split_chain_name
from ..errors import InvalidInputError
from ..fileio import atomic_write
from ..motion.motion import Motion
from .checks import check_motion, check_output_path
from .shading import COLOURS

__all__ = ["plot_speed_profiles", "plot_errors", "plot_expressivity", "save_figure"]

_DPI = 120


def _figure(rows: int, height: float = 3.0) -> tuple:
    fig = Figure(figsize=(8.0, 1.0 + height * rows), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, squeeze=False, sharex=True)[:, 0]
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig, axes


def save_figure(fig: Figure, path: Path) -> Path:
    """Write a matplotlib ``Figure`` to ``path`` as PNG, atomically; returns ``path``."""
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=_DPI)
    return path


def _check_chain(motion: Motion, chain, name="chain") -> str:
    if not isinstance(chain, str) or chain not in motion.character.chains:
        raise InvalidInputError(f"{name} must be one of {list(motion.character.chains)}, got {chain!r}")
    return chain


def _is_arm(chain: str) -> bool:
    return split_chain_name(chain)[1] == "arm"


def _chain_colour(chain: str, index: int):
    """An arm in its side's colour, a finger in the next colour of the cycle."""
    side, part = split_chain_name(chain)
    return COLOURS[side] if part == "arm" else f"C{index % 10}"


def _midpoints(times: np.ndarray) -> np.ndarray:
    return 0.5 * (times[:-1] + times[1:])


def _point_name(chain: str) -> str:
    return "wrist" if _is_arm(chain) else "tip"


def plot_speed_profiles(motion: Motion, path, chains=(chain_name("right", "arm"), chain_name("left", "arm"))) -> Path:
    """Plot the speed of each chain's controlled point (the wrist of an arm) against time, with the target hand-overs.

    Each panel shows ``motion.speed(chain)`` [m/s] at the midpoints between
    samples; dashed vertical lines mark when a target was handed to the
    chain (``TargetMark.start``, labelled), and a dot on the curve when it
    was reached (``TargetMark.reached_at``), so the bell-shaped speed peak
    of each reach stands between the two.

    Parameters
    ----------
    motion : Motion
        At least two samples.
    path : path-like
        PNG file to write (suffix ``.png``); its folder must exist.
    chains : sequence of str
        Chain names, e.g. ``("right_arm", "left_arm")``.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InvalidInputError
        On a bad motion (or a single sample), path or chain name.
    """
    motion = check_motion(motion, min_frames=2)
    path = check_output_path(path, (".png",))
    if isinstance(chains, str):
        chains = (chains,)
    chains = tuple(chains)
    if not chains:
        raise InvalidInputError("chains must name at least one chain, got an empty sequence")
    for chain in chains:
        _check_chain(motion, chain, "chains")
    fig, axes = _figure(len(chains), 2.6)
    t_mid = _midpoints(motion.times)
    for k, (ax, chain) in enumerate(zip(axes, chains)):
        colour = _chain_colour(chain, k)
        speed = motion.speed(chain)
        ax.plot(t_mid, speed, color=colour, lw=1.8, label=f"{chain} {_point_name(chain)}")
        ax.set_ylim(0.0, max(float(speed.max()), 1e-3) * 1.18)
        marks = [m for m in motion.targets if m.chain == chain]
        for i, mark in enumerate(marks):
            ax.axvline(mark.start, color="0.35", ls="--", lw=0.9, label="target handed over" if i == 0 else None)
            room = (marks[i + 1].start if i + 1 < len(marks) else motion.times[-1]) - mark.start
            if mark.label and room > 0.12 * motion.duration:  # label only where there is room for it
                ax.annotate(mark.label, (mark.start, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -3),
                            textcoords="offset points", fontsize=7, color="0.3", va="top", rotation=0)
        reached = [m.reached_at for m in marks if m.reached_at is not None]
        if reached:
            ax.plot(reached, np.interp(reached, t_mid, speed), "o", color="0.15", ms=4, label="target reached")
        ax.set_ylabel("speed [m/s]")
        ax.set_title(f"{chain}: speed of the {_point_name(chain)}", fontsize=10)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(motion.times[0], motion.times[-1])
    return save_figure(fig, path)


def plot_errors(motion: Motion, path) -> Path:
    """Plot the error E(t) of every chain's loop, arms and fingers in two panels, on a log scale.

    Arms: squared distance to the target [m^2]; fingers: squared angle error
    [rad^2] (thin lines).  NaN (no target) and non-positive values are left
    out.

    Parameters
    ----------
    motion : Motion
    path : path-like
        PNG file to write (suffix ``.png``); its folder must exist.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InvalidInputError
        On a bad motion or path.
    """
    motion = check_motion(motion)
    path = check_output_path(path, (".png",))
    fig, (arms, fingers) = _figure(2, 2.8)
    panels = ((arms, True, "arms: E = |x - target|$^2$ [m$^2$]"), (fingers, False, "fingers: E [rad$^2$]"))
    for ax, is_arm, title in panels:
        count = 0
        for k, (chain, error) in enumerate(motion.errors.items()):
            if _is_arm(chain) != is_arm:
                continue
            e = np.where(np.isfinite(error) & (error > 0), error, np.nan)
            if not np.isfinite(e).any():
                continue
            ax.plot(motion.times, e, color=_chain_colour(chain, k), lw=1.8 if is_arm else 0.9,
                    alpha=1.0 if is_arm else 0.85, label=chain)
            count += 1
        if count:
            ax.set_yscale("log")
            ax.legend(fontsize=7 if not is_arm else 8, ncol=1 if is_arm else 2, loc="upper right")
        else:
            ax.text(0.5, 0.5, "no error recorded", transform=ax.transAxes, ha="center", va="center", color="0.4")
        ax.set_title(title, fontsize=10)
        ax.set_ylabel("E")
    fingers.set_xlabel("time [s]")
    fingers.set_xlim(motion.times[0], motion.times[-1])
    return save_figure(fig, path)


def plot_expressivity(motions, path, chain: str = "right_arm") -> Path:
    """Compare one gesture played with several expressivities: speed profiles and distance to the end.

    Top panel: speed of the controlled point [m/s] against the time since each motion's
    first sample.  Bottom panel: distance [m] from the controlled point to its final
    position (where the gesture ends), which shows how early and how smoothly
    each version gets there.

    Parameters
    ----------
    motions : dict of str to Motion
        Label (e.g. ``"calm"``, ``"energetic"``) -> motion, each with at least two samples.
    path : path-like
        PNG file to write (suffix ``.png``); its folder must exist.
    chain : str
        The chain compared.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InvalidInputError
        On an empty or non-dict ``motions``, a bad motion, path or chain.
    """
    if not isinstance(motions, dict) or not motions:
        raise InvalidInputError(f"motions must be a non-empty dict of label -> Motion, got {motions!r}")
    for label, motion in motions.items():
        _check_chain(check_motion(motion, f"motions[{label!r}]", min_frames=2), chain)
    path = check_output_path(path, (".png",))
    fig, (speed_ax, dist_ax) = _figure(2, 2.8)
    n = len(motions)
    colours = colormaps["viridis"](np.linspace(0.1, 0.85, n)) if n > 2 else [COLOURS["left"], COLOURS["right"]][:n]
    t_end = 0.0
    for colour, (label, motion) in zip(colours, motions.items()):
        t = motion.times - motion.times[0]
        t_end = max(t_end, float(t[-1]))
        speed = motion.speed(chain)
        path_xyz = motion.control_points(chain)
        peak = float(np.max(speed))
        speed_ax.plot(_midpoints(t), speed, color=colour, lw=1.8, label=f"{label} (peak {peak:.2f} m/s)")
        dist_ax.plot(t, np.linalg.norm(path_xyz - path_xyz[-1], axis=1), color=colour, lw=1.8, label=label)
    speed_ax.set_ylabel("speed [m/s]")
    speed_ax.set_title(f"{chain}: speed of the {_point_name(chain)}", fontsize=10)
    speed_ax.set_ylim(bottom=0.0)
    speed_ax.legend(fontsize=8, loc="upper right")
    dist_ax.set_ylabel("distance [m]")
    dist_ax.set_title(f"{chain}: distance to the final position", fontsize=10)
    dist_ax.set_ylim(bottom=0.0)
    dist_ax.legend(fontsize=8, loc="upper right")
    dist_ax.set_xlabel("time since the start [s]")
    dist_ax.set_xlim(0.0, t_end)
    return save_figure(fig, path)
