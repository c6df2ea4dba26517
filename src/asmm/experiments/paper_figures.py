"""Figures 6 to 9 of the paper, drawn from a protocol's results (matplotlib, no display)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..render.figures import save_figure

__all__ = ["write_figures", "aggregate", "chain_label", "new_axes"]

_METRICS = {
    "error_rate": ("fig6_error_rate.png", "Error rate (fraction of targets not reached)", "Figure 6: error rate"),
    "mean_time_to_target": ("fig7_time_to_target.png", "Time to target [iterations]", "Figure 7: time to target"),
    "mean_residual_distance": (
        "fig8_residual_distance.png",
        "Residual distance when not reached [m]",
        "Figure 8: residual distance",
    ),
}


def aggregate(records: list, metric: str, controller: str = "asmm") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
    """Min, mean and max over runs of ``metric`` for ASMM (or ``controller``) at each N, and the same for GSMM.

    Returns
    -------
    sizes, low, mean, high : ndarray of shape (n_sizes,)
        NaN where no run has a value.
    gsmm : dict
        ``{"min", "mean", "max"}`` over runs (NaN if none).
    """
    sizes = sorted({r["n_samples"] for r in records if r["controller"] == controller})
    low, mean, high = [], [], []
    for n in sizes:
        vals = [r[metric] for r in records if r["controller"] == controller and r["n_samples"] == n and r.get(metric) is not None]
        low.append(min(vals) if vals else np.nan)
        mean.append(float(np.mean(vals)) if vals else np.nan)
        high.append(max(vals) if vals else np.nan)
    g = [r[metric] for r in records if r["controller"] == "gsmm" and r.get(metric) is not None]
    gsmm = {"min": min(g) if g else np.nan, "mean": float(np.mean(g)) if g else np.nan, "max": max(g) if g else np.nan}
    return np.array(sizes), np.array(low), np.array(mean), np.array(high), gsmm


def chain_label(result: dict) -> str:
    """A short name of a protocol's chain, as in ``"human arm, 7 DOF"`` or ``"lbr_iiwa, 7 DOF"``."""
    chain = result["chain"]
    name = "human arm" if result["settings"].get("urdf") is None else chain["name"]
    return f"{name}, {chain['n_dof']} DOF"


def new_axes(figsize) -> tuple:
    """A figure of ``figsize`` (width, height) [inches] on an Agg canvas of its own, and its one axes."""
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots()


def write_figures(result: dict, out_dir) -> list[Path]:
    """Write figures 6-9 into ``out_dir``; returns the paths written."""
    out_dir = Path(out_dir)
    written = []
    records = result["records"]
    about = chain_label(result)
    for metric, (name, ylabel, title) in _METRICS.items():
        sizes, low, mean, high, gsmm = aggregate(records, metric)
        fig, ax = new_axes((6.4, 4.2))
        ax.fill_between(sizes, low, high, color="tab:blue", alpha=0.2, label="ASMM min-max over runs")
        ax.plot(sizes, mean, "o-", color="tab:blue", label="ASMM mean")
        ax.plot(sizes, low, "v", color="tab:blue", ms=4)
        ax.plot(sizes, high, "^", color="tab:blue", ms=4)
        if any(r["controller"] == "mlp" for r in records):
            m_sizes, m_low, m_mean, m_high, _ = aggregate(records, metric, "mlp")
            ax.fill_between(m_sizes, m_low, m_high, color="tab:purple", alpha=0.15, label="MLP min-max over runs")
            ax.plot(m_sizes, m_mean, "s-", color="tab:purple", ms=4, label="MLP (same samples) mean")
        if np.isfinite(gsmm["mean"]):
            ax.axhline(gsmm["mean"], color="tab:red", ls="--", label="GSMM (true gradient), mean")
            ax.axhspan(gsmm["min"], gsmm["max"], color="tab:red", alpha=0.08)
        ax.set_xlabel("Number of learning samples N")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title} ({about})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        path = out_dir / name
        save_figure(fig, path)
        written.append(path)
    fig9 = result.get("fig9")
    if fig9:
        fig, ax = new_axes((7.0, 4.2))
        dt = fig9["dt"]
        for key, label, color in (("E_asmm", "ASMM (ErrL)", "tab:blue"), ("E_gsmm", "GSMM (ErrG)", "tab:red")):
            t0 = 0
            for j, part in enumerate(fig9[key]):
                t = (t0 + np.arange(len(part))) * dt
                ax.plot(t, part, color=color, label=label if j == 0 else None)
                t0 += len(part)
                ax.axvline(t0 * dt, color=color, ls=":", lw=0.8)
        ax.set_yscale("log")
        ax.set_xlabel("Time [s] (each target follows the end of the previous reach)")
        ax.set_ylabel("E = |M(q) - a_c|^2 [m^2]")
        ax.set_title(f"Figure 9: three successive targets (try {fig9['chosen']}; {about})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        path = out_dir / "fig9_successive_targets.png"
        save_figure(fig, path)
        written.append(path)
    return written
