"""The figures of a sweep: the error rate over the first two swept parameters (matplotlib, no display)."""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np

from ..render.figures import save_figure
from .paper_figures import new_axes

__all__ = ["MAX_FIGURES", "mean_error_rates", "write_sweep_figures"]

#: Most heat maps of a sweep (one per combination of its third and later parameters).
MAX_FIGURES = 100


def _label(value) -> str:
    return ":".join(f"{v:g}" for v in value) if isinstance(value, tuple) else (f"{value:g}" if isinstance(value, float) else str(value))


def mean_error_rates(rows: list, grid: dict, n_samples: int) -> dict:
    """The error rate at ``n_samples`` of every setting over its runs.

    Returns
    -------
    dict
        ``{values: (mean, min, max, runs)}``, ``values`` the tuple of the swept values in the
        grid's order; error rates are fractions.
    """
    names = list(grid)
    by_setting = {}
    for row in rows:
        if row["n_samples"] == n_samples:
            by_setting.setdefault(tuple(row[n] for n in names), []).append(row["error_rate"])
    return {k: (float(np.mean(v)), min(v), max(v), len(v)) for k, v in by_setting.items()}


def _file_name(rest: dict, taken: set) -> str:
    if not rest:
        name = "sweep_error_rate"
    else:
        name = "sweep_error_rate_" + "_".join(f"{k}={_label(v)}" for k, v in rest.items())
        name = re.sub(r"[^A-Za-z0-9.=+-]", "_", name.replace("%", "pct"))
    unique, i = name, 2
    while unique in taken:
        unique, i = f"{name}-{i}", i + 1
    taken.add(unique)
    return unique + ".png"


def write_sweep_figures(rows: list, settings, out_dir) -> tuple[list, int]:
    """Write the error-rate figures of a sweep into ``out_dir``.

    With one swept parameter, a line of the error rate against it (mean over runs, min-max band);
    with two or more, a heat map over the first two for each combination of the others (at most
    :data:`MAX_FIGURES`).  Everything at the largest N.

    Parameters
    ----------
    rows : list of dict
        The sweep's table (:attr:`~asmm.experiments.sweep.SweepResult.rows`).
    settings : SweepSettings
    out_dir : path

    Returns
    -------
    paths : list of Path
    skipped : int
        Heat maps not drawn, beyond :data:`MAX_FIGURES`.
    """
    out_dir = Path(out_dir)
    grid, n = settings.grid, settings.protocol.sizes[-1]
    runs = settings.protocol.runs
    rates = mean_error_rates(rows, grid, n)
    names = list(grid)
    if len(names) == 1:
        return [_line(rates, names[0], grid[names[0]], n, runs, out_dir / "sweep_error_rate.png")], 0
    others = names[2:]
    combos = list(itertools.product(*(grid[o] for o in others)))
    written, taken = [], set()
    for combo in combos[:MAX_FIGURES]:
        rest = dict(zip(others, combo))
        path = out_dir / _file_name(rest, taken)
        written.append(_heat_map(rates, names, grid, rest, n, runs, path))
    return written, max(0, len(combos) - MAX_FIGURES)


def _line(rates: dict, name: str, values, n: int, runs: int, path: Path) -> Path:
    fig, ax = new_axes((6.4, 4.2))
    x = np.arange(len(values))
    mean = np.array([rates[(v,)][0] for v in values])
    low = np.array([rates[(v,)][1] for v in values])
    high = np.array([rates[(v,)][2] for v in values])
    ax.fill_between(x, 100 * low, 100 * high, color="tab:blue", alpha=0.2, label=f"min-max over {runs} runs")
    ax.plot(x, 100 * mean, "o-", color="tab:blue", label="mean")
    ax.set_xticks(x, [_label(v) for v in values])
    ax.set_xlabel(name)
    ax.set_ylabel(f"ASMM error rate at N = {n:,} [%]")
    ax.set_ylim(0, max(5.0, 105.0 * float(high.max())))
    ax.set_title(f"Error rate against {name}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def _heat_map(rates: dict, names: list, grid: dict, rest: dict, n: int, runs: int, path: Path) -> Path:
    a, b = names[0], names[1]
    xs, ys = grid[a], grid[b]
    tail = tuple(rest.values())
    cells = np.array([[100 * rates[(x, y, *tail)][0] for x in xs] for y in ys])
    fig, ax = new_axes((max(4.8, 1.6 + 0.9 * len(xs)), max(3.6, 1.6 + 0.6 * len(ys))))
    image = ax.imshow(cells, origin="lower", cmap="viridis_r", vmin=0, vmax=max(1e-9, float(cells.max())), aspect="auto")
    for (i, j), value in np.ndenumerate(cells):
        ax.text(j, i, f"{value:.1f}", ha="center", va="center", fontsize=8,
                color="white" if value > 0.6 * cells.max() else "black")
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    title = f"ASMM error rate [%] at N = {n:,}, mean of {runs} run{'' if runs == 1 else 's'}"
    if rest:
        title += "\n" + ", ".join(f"{k} = {_label(v)}" for k, v in rest.items())
    ax.set_title(title, fontsize=9)
    fig.colorbar(image, ax=ax, label="error rate [%]")
    fig.tight_layout()
    return save_figure(fig, path)
