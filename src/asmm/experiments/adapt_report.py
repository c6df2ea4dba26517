"""The adaptation experiment's learning curves (``adapt_curves.png``) and report (``adapt.md``).

The initial-direction error of each reach, averaged over runs, is followed
through the phases; after the change it is fitted with an exponential
``e(n) = c + b exp(-n / tau)`` (``n`` the reach after the change, ``tau`` the
time constant in reaches).  The *after-effect* is the mean error over the
first :data:`WINDOW` reaches of the washout less the mean over the last
:data:`WINDOW` reaches before the change; a controller has *recovered* when
its mean error over the last :data:`LATE` reaches after the change is within
twice its mean error before the change.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from scipy.optimize import OptimizeWarning, curve_fit

from ..render.figures import save_figure
from .adaptation import CONTROLLERS, PHASES

__all__ = ["summarise", "write_curves", "render_adapt_report", "WINDOW", "LATE", "fit_time_constant"]

#: Reaches averaged at the start of a phase (and at the end of ``before``) for the after-effect.
WINDOW = 10
#: Reaches averaged at the end of ``after`` for the recovery test.
LATE = 50

_COLOURS = {"asmm-online": "tab:blue", "asmm-frozen": "tab:orange", "gsmm-nominal": "tab:red", "asmm-relearned": "tab:green"}

#: Human figures of Krakauer et al. 2000 (J. Neurosci. 20(23):8916-8924), visuomotor rotation of 30 deg.
HUMAN = {
    "time_constant": "people's initial-direction error decays over roughly 50-100 reaches",
    "after_effect": "an after-effect (an initial-direction error the other way) when the rotation is removed",
}


def _curve(records: list, controller: str, change: str, phase: str, key: str = "initial_direction_error_deg") -> np.ndarray:
    """Mean over runs of ``key`` at each reach of a phase (NaN where no run has a value)."""
    rows = [r for r in records if r["controller"] == controller and r["change"] == change and r["phase"] == phase]
    if not rows:
        return np.empty(0)
    n = max(r["reach"] for r in rows) + 1
    total, count = np.zeros(n), np.zeros(n)
    for r in rows:
        v = r[key]
        if v is not None:
            total[r["reach"]] += float(v)
            count[r["reach"]] += 1
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def fit_time_constant(curve: np.ndarray) -> dict:
    """Fit ``c + b exp(-n / tau)`` to a curve (NaN points left out).

    Returns
    -------
    dict
        ``tau`` [reaches], ``plateau`` ``c`` and ``amplitude`` ``b``; ``tau`` is None when the fit
        fails or the curve does not decay within its length (``b <= 0`` or ``tau`` longer than the curve).
    """
    n = np.arange(curve.size, dtype=float)
    ok = np.isfinite(curve)
    empty = {"tau": None, "plateau": None, "amplitude": None}
    if ok.sum() < 5:
        return empty
    x, y = n[ok], curve[ok]
    start = [float(np.mean(y[-max(1, y.size // 5):])), float(y[: max(1, y.size // 10)].mean() - y[-max(1, y.size // 5):].mean()), max(1.0, y.size / 5)]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            (c, b, tau), _ = curve_fit(lambda t, c, b, tau: c + b * np.exp(-t / tau), x, y, p0=start,
                                       bounds=([-np.inf, -np.inf, 0.1], [np.inf, np.inf, 10.0 * curve.size]), maxfev=20000)
    except (RuntimeError, ValueError):
        return empty
    if b <= 0 or tau > curve.size:  # no decay, or none within the curve (a straight line)
        return {"tau": None, "plateau": float(c), "amplitude": float(b)}
    return {"tau": float(tau), "plateau": float(c), "amplitude": float(b)}


def _mean(values) -> float | None:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(values.mean()) if values.size else None


def summarise(result: dict) -> list[dict]:
    """One row per (change, controller): errors per phase, time constant, after-effect, recovery, success."""
    records = result["records"]
    changes = list(dict.fromkeys(r["change"] for r in records))
    rows = []
    for change in changes:
        for controller in CONTROLLERS:
            before = _curve(records, controller, change, "before")
            after = _curve(records, controller, change, "after")
            washout = _curve(records, controller, change, "washout")
            pre = _mean(before)
            late = _mean(after[-LATE:])
            fit = fit_time_constant(after)
            success = {}
            times = {}
            ratio = {}
            for phase in PHASES:
                sel = [r for r in records if r["controller"] == controller and r["change"] == change and r["phase"] == phase]
                success[phase] = float(np.mean([r["reached"] for r in sel])) if sel else None
                times[phase] = _mean([r["time_to_target"] for r in sel if r["time_to_target"] is not None])
                ratio[phase] = _mean([r["path_ratio"] for r in sel])
            late_before = _mean(before[-WINDOW:])
            first_washout = _mean(washout[:WINDOW])
            rows.append({
                "change": change,
                "controller": controller,
                "error_before": pre,
                "error_after_first": _mean(after[:WINDOW]),
                "error_after_late": late,
                "error_washout_first": first_washout,
                "after_effect": None if first_washout is None or late_before is None else first_washout - late_before,
                "recovered": bool(pre is not None and late is not None and late <= 2 * pre),
                **{f"fit_{k}": v for k, v in fit.items()},
                "success": success,
                "time_to_target": times,
                "path_ratio": ratio,
            })
    return rows


def _smooth(curve: np.ndarray, width: int) -> np.ndarray:
    """Running mean over ``width`` reaches (NaN left out)."""
    if curve.size == 0:
        return curve
    ok = np.isfinite(curve)
    kernel = np.ones(width)
    num = np.convolve(np.where(ok, curve, 0.0), kernel, mode="same")
    den = np.convolve(ok.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.maximum(den, 1), np.nan)


def write_curves(result: dict, path) -> Path:
    """Draw the learning curves of every change into ``path`` (PNG)."""
    records = result["records"]
    rows = summarise(result)
    changes = list(dict.fromkeys(r["change"] for r in records))
    fig = Figure(figsize=(9.0, 3.2 * len(changes)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(changes), 1, squeeze=False)[:, 0]
    for ax, change in zip(axes, changes):
        lengths = [len(_curve(records, CONTROLLERS[0], change, p)) for p in PHASES]
        edges = np.cumsum([0, *lengths])
        for controller in CONTROLLERS:
            full = np.concatenate([_curve(records, controller, change, p) for p in PHASES])
            ax.plot(np.arange(full.size), full, color=_COLOURS[controller], alpha=0.18, lw=0.8)
            ax.plot(np.arange(full.size), _smooth(full, 9), color=_COLOURS[controller], lw=1.6, label=controller)
            row = next(r for r in rows if r["change"] == change and r["controller"] == controller)
            if row["fit_tau"] is not None:
                n = np.arange(lengths[1])
                ax.plot(edges[1] + n, row["fit_plateau"] + row["fit_amplitude"] * np.exp(-n / row["fit_tau"]),
                        color=_COLOURS[controller], ls="--", lw=1.0)
        for e, name in zip(edges[:-1], PHASES):
            ax.axvline(e, color="0.5", lw=0.8, ls=":")
            ax.text(e + 1, 0.98, name, transform=ax.get_xaxis_transform(), va="top", fontsize=8, color="0.3")
        online = next(r for r in rows if r["change"] == change and r["controller"] == "asmm-online")
        tau = "no decay fitted" if online["fit_tau"] is None else f"tau = {online['fit_tau']:.0f} reaches"
        effect = "n/a" if online["after_effect"] is None else f"{online['after_effect']:+.1f} deg"
        ax.set_title(f"{change}: ASMM online {tau}, after-effect {effect} (dashed: exponential fits)", fontsize=10)
        ax.set_ylabel("initial-direction error [deg]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("reach (mean over runs; thick: running mean of 9)")
    axes[0].legend(fontsize=8, ncol=4, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, Path(path))


def _improvement(row: dict) -> float | None:
    """How much the error fell after the change: first WINDOW reaches less the last LATE [deg]."""
    first, late = row["error_after_first"], row["error_after_late"]
    return None if first is None or late is None else first - late


def _verdict(row: dict) -> str:
    """A sentence on whether a controller that cannot learn recovered, and how the test saw it."""
    name, late, pre, gain = row["controller"], row["error_after_late"], row["error_before"], _improvement(row)
    if not row["recovered"]:
        return f"{name} does not recover ({_f(late)} deg against {_f(pre)} deg before)."
    if gain is None or gain < 3.0:
        return (f"{name} stays where the change put it ({_f(late)} deg against {_f(pre)} deg before, "
                f"{_f(gain, '{:+.1f}')} deg after the first reaches): within twice its pre-change error only because "
                "that error is large, not by improving.")
    return f"{name} improves too ({_f(late)} deg against {_f(pre)} deg before)."


def _f(x, fmt="{:.1f}"):
    return "n/a" if x is None else fmt.format(x)


def render_adapt_report(result: dict, command: str) -> str:
    """Markdown text of ``adapt.md`` for a result (the dict of ``adapt.json``)."""
    s = result["settings"]
    rows = summarise(result)
    before, after, washout = s["reaches"]
    learner = "GRNN" if s["learner"] == "grnn" else "perceptron (MLPRegressor) trained on the GRNN's samples"
    o = s["online"]
    lines = [
        "# Adaptation to a changed body",
        "",
        f"Produced by `{command}` with asmm {s['versions']['asmm']} ({s['versions']['machine']}) in "
        f"{s['seconds']:.0f} s with {s['workers']} worker(s).",
        "",
        "## Protocol",
        "",
        f"- The 7-DOF arm preset; maps of N = {s['n_samples']} samples learned offline (paper section 5.3) on the "
        f"normal arm, and for `asmm-relearned` on the changed one; learner: {learner}.",
        f"- {s['runs']} run(s) per change; each: {before} reaches before the change, {after} after it, "
        f"{washout} with the change removed (washout). Centre-out reaches of {s['reach_distance']} m from rest near "
        f"the posture {list(s['start_deg'])} deg (each joint jittered by up to {s['start_jitter']} rad), towards "
        "eight horizontal directions in a shuffled order per cycle of eight; reached within "
        f"{s['loop']['tolerance']} m, at most {s['loop']['max_steps']} steps of {s['loop']['dt']} s.",
        f"- Initial-direction error: the angle between the direction to the target and the sensed hand's "
        f"displacement over the first {s['initial_window'] * 1000:.0f} ms.",
        f"- Online learning: novelty test `{o['novelty']}` with epsilon = {o['epsilon']}; the voters of a step "
        f"whose sensory miss exceeds {o['contradiction']} are forgotten ({o['forget']} per step, the memory kept above "
        f"{o['min_samples']} samples).",
        "",
        "## Results",
        "",
        f"Initial-direction error [deg]: mean before the change, over the first {WINDOW} and the last {LATE} reaches "
        f"after it and the first {WINDOW} of the washout; the after-effect is the last against the last {WINDOW} "
        "before the change; tau is the time constant of the exponential fitted to the error after the change.",
        "",
        "| change | controller | before | after, first | after, last | recovered | tau [reaches] | washout, first | after-effect | success before / after / washout |",
        "|---|---|---:|---:|---:|:---:|---:|---:|---:|---|",
    ]
    for r in rows:
        succ = " / ".join(_f(None if r["success"][p] is None else 100 * r["success"][p], "{:.0f} %") for p in PHASES)
        lines.append(
            f"| {r['change']} | {r['controller']} | {_f(r['error_before'])} | {_f(r['error_after_first'])} | "
            f"{_f(r['error_after_late'])} | {'yes' if r['recovered'] else 'no'} | {_f(r['fit_tau'], '{:.0f}')} | "
            f"{_f(r['error_washout_first'])} | {_f(r['after_effect'], '{:+.1f}')} | {succ} |"
        )
    lines += ["", "Time to target [s] and path length over straight distance, after the change:", "",
              "| change | controller | time to target | path ratio |", "|---|---|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['change']} | {r['controller']} | {_f(r['time_to_target']['after'], '{:.2f}')} | "
                     f"{_f(r['path_ratio']['after'], '{:.2f}')} |")
    tasks = s.get("tasks") or []
    if tasks:
        steps = sum(t["online"]["steps"] for t in tasks)
        spent = sum(t["online"]["seconds"] for t in tasks)
        stored = sum(t["online"]["stored"] for t in tasks)
        forgotten = sum(t["online"]["forgotten"] for t in tasks)
        lines += ["", f"Online learning over {steps} control steps: {stored} samples stored, {forgotten} forgotten; "
                      f"{1000 * spent / max(steps, 1):.2f} ms of learning per step on average."]
    lines += ["", "Curves: `adapt_curves.png`.", "", "## Beside the human figures", ""]
    lines += [f"- Krakauer et al. (2000), 30 deg visuomotor rotation: {HUMAN['time_constant']}; {HUMAN['after_effect']}."]
    for r in rows:
        if r["controller"] != "asmm-online":
            continue
        others = [x for x in rows if x["change"] == r["change"] and x["controller"] in ("asmm-frozen", "gsmm-nominal")]
        tau = "no decaying exponential could be fitted" if r["fit_tau"] is None else f"a time constant of {r['fit_tau']:.0f} reaches"
        lines.append(
            f"- `{r['change']}`: the online ASMM {'recovers' if r['recovered'] else 'does not recover'} by the test above "
            f"(last {LATE} reaches {_f(r['error_after_late'])} deg against {_f(r['error_before'])} deg before; "
            f"{_f(_improvement(r), '{:+.1f}')} deg from the first {WINDOW} reaches after the change), with "
            f"{tau}; after-effect {_f(r['after_effect'], '{:+.1f}')} deg. "
            + " ".join(_verdict(x) for x in others)
        )
    lines += [
        "",
        "The error here is unsigned, and the learned map's own scatter of the initial direction (tens of degrees "
        "before any change, the coarse estimate the paper accepts) adds to the rotation's bias, so an after-effect "
        "shows as a rise of that scatter rather than as a signed error opposite to the rotation.",
    ]
    return "\n".join(lines) + "\n"

