"""The adaptation experiment's learning curves (``adapt_curves.png``) and report (``adapt.md``).

The measures are those of visuomotor-rotation studies (Krakauer et al., J. Neurosci. 20(23), 2000),
on the *signed* initial-direction error of each reach (``initial_direction_signed_deg``: positive
counter-clockwise seen from above, the sense of the rotation), averaged over runs:

* the *bias* of a window of reaches: its mean signed error less the controller's own mean before
  the change (a controller's scatter and its own systematic error are not the change's);
* *recovered*: the bias of the last :data:`LATE` reaches after the change is within
  :data:`RECOVERED_BIAS` (two thirds of a 30 deg rotation compensated);
* *after-effect*: the bias of the first :data:`WINDOW` reaches of the washout is at least
  :data:`AFTER_EFFECT` and of the sign opposite to the bias the change caused (its first
  :data:`WINDOW` reaches; for the rotation, negative);
* the time constant of ``c + b exp(-n / tau)`` fitted to the bias after the change (``n`` the
  reach after the change, ``tau`` in reaches), the bias taken with the sign of its start; none where
  the fitted decay ``b`` is under :data:`AFTER_EFFECT` (a change that hardly disturbs) or ``tau``
  under one reach (one outlying reach).

A window shorter than asked (a short phase) is named by its true length.  The unsigned error
(``initial_direction_error_deg``, the angle whatever its side) is reported beside it.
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

__all__ = ["summarise", "write_curves", "render_adapt_report", "WINDOW", "LATE", "RECOVERED_BIAS", "AFTER_EFFECT",
           "fit_time_constant"]

#: Reaches averaged at the start of a phase for the change's first bias and the after-effect.
WINDOW = 10
#: Reaches averaged at the end of ``after`` for the recovery test.
LATE = 50
#: Largest bias [deg] of the last LATE reaches after the change of a controller that has recovered.
RECOVERED_BIAS = 10.0
#: Smallest bias [deg] of the first WINDOW reaches of the washout, against the change's, that is an after-effect.
AFTER_EFFECT = 5.0
#: The key of the signed initial-direction error in each record.
SIGNED = "initial_direction_signed_deg"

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


def _bias(values, reference: float | None) -> float | None:
    """Mean of ``values`` less ``reference`` [deg], None when either is missing."""
    mean = _mean(values)
    return None if mean is None or reference is None else mean - reference


def summarise(result: dict) -> list[dict]:
    """One row per (change, controller): signed biases, recovery, after-effect, time constant; unsigned errors; success.

    Keys of a row: ``signed_before`` (the mean signed error before the change [deg]), ``bias_after_first``,
    ``bias_after_late``, ``bias_washout_first`` [deg] over windows of ``n_after_first``, ``n_after_late`` and
    ``n_washout_first`` reaches, ``recovered`` and ``after_effect_shown`` (the rules of the module's text),
    ``fit_tau``, ``fit_plateau``, ``fit_amplitude`` (of the bias, None where no decay can be fitted),
    ``error_before``, ``error_after_first``, ``error_after_late``, ``error_washout_first`` (the unsigned
    error), ``success``, ``time_to_target`` and ``path_ratio`` per phase.
    """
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
            signed = {p: _curve(records, controller, change, p, SIGNED) for p in PHASES}
            reference = _mean(signed["before"])
            first_bias = _bias(signed["after"][:WINDOW], reference)
            late_bias = _bias(signed["after"][-LATE:], reference)
            washout_bias = _bias(signed["washout"][:WINDOW], reference)
            sense = 1.0 if first_bias is None or first_bias >= 0 else -1.0  # the sign of the change's own bias
            fit = fit_time_constant(sense * (signed["after"] - reference) if reference is not None else signed["after"])
            if fit["tau"] is not None and (fit["amplitude"] < AFTER_EFFECT or fit["tau"] < 1.0):
                fit = {**fit, "tau": None}  # a few degrees, or one reach: no decay, an outlier
            if fit["plateau"] is not None:
                fit = {**fit, "plateau": sense * fit["plateau"], "amplitude": sense * fit["amplitude"]}
            success = {}
            times = {}
            ratio = {}
            for phase in PHASES:
                sel = [r for r in records if r["controller"] == controller and r["change"] == change and r["phase"] == phase]
                success[phase] = float(np.mean([r["reached"] for r in sel])) if sel else None
                times[phase] = _mean([r["time_to_target"] for r in sel if r["time_to_target"] is not None])
                ratio[phase] = _mean([r["path_ratio"] for r in sel])
            rows.append({
                "change": change,
                "controller": controller,
                "signed_before": reference,
                "bias_after_first": first_bias,
                "bias_after_late": late_bias,
                "bias_washout_first": washout_bias,
                "n_after_first": int(min(WINDOW, signed["after"].size)),
                "n_after_late": int(min(LATE, signed["after"].size)),
                "n_washout_first": int(min(WINDOW, signed["washout"].size)),
                "recovered": bool(late_bias is not None and abs(late_bias) <= RECOVERED_BIAS),
                "after_effect_shown": bool(washout_bias is not None and -sense * washout_bias >= AFTER_EFFECT),
                "error_before": pre,
                "error_after_first": _mean(after[:WINDOW]),
                "error_after_late": late,
                "error_washout_first": _mean(washout[:WINDOW]),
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
            full = np.concatenate([_curve(records, controller, change, p, SIGNED) for p in PHASES])
            ax.plot(np.arange(full.size), full, color=_COLOURS[controller], alpha=0.18, lw=0.8)
            ax.plot(np.arange(full.size), _smooth(full, 9), color=_COLOURS[controller], lw=1.6, label=controller)
            row = next(r for r in rows if r["change"] == change and r["controller"] == controller)
            if row["signed_before"] is not None:  # the controller's own level before the change: the biases' zero
                ax.axhline(row["signed_before"], color=_COLOURS[controller], lw=0.8, ls=":")
            if row["fit_tau"] is not None:
                n = np.arange(lengths[1])
                ax.plot(edges[1] + n, row["signed_before"] + row["fit_plateau"] + row["fit_amplitude"] * np.exp(-n / row["fit_tau"]),
                        color=_COLOURS[controller], ls="--", lw=1.0)
        for e, name in zip(edges[:-1], PHASES):
            ax.axvline(e, color="0.5", lw=0.8, ls=":")
            ax.text(e + 1, 0.98, name, transform=ax.get_xaxis_transform(), va="top", fontsize=8, color="0.3")
        online = next(r for r in rows if r["change"] == change and r["controller"] == "asmm-online")
        tau = "no decay fitted" if online["fit_tau"] is None else f"tau = {online['fit_tau']:.0f} reaches"
        effect = "n/a" if online["bias_washout_first"] is None else f"{online['bias_washout_first']:+.1f} deg"
        ax.set_title(f"{change}: ASMM online {tau}, washout bias {effect}\n"
                     "(dotted: each controller's level before the change; dashed: exponential fits)", fontsize=9)
        ax.set_ylabel("signed initial-direction error [deg]\n(+: counter-clockwise from above)", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("reach (mean over runs; thick: running mean of 9)")
    axes[0].legend(fontsize=8, ncol=4, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, Path(path))


def _verdict(row: dict) -> str:
    """Whether a controller recovered and shows an after-effect, by the rules of the module's text (no final stop)."""
    name = row["controller"]
    late = f"a bias of {_f(row['bias_after_late'], '{:+.1f}')} deg over the last {row['n_after_late']} reaches after the change"
    first = f"{_f(row['bias_after_first'], '{:+.1f}')} deg over the first {row['n_after_first']}"
    if row["recovered"]:
        text = f"{name} recovers ({late}, from {first})"
    else:
        text = f"{name} does not recover ({late}, {first})"
    effect = f"{_f(row['bias_washout_first'], '{:+.1f}')} deg over the first {row['n_washout_first']} reaches of the washout"
    return text + (f"; an after-effect of {effect}" if row["after_effect_shown"] else f"; no after-effect ({effect})")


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
        f"displacement over the first {s['initial_window'] * 1000:.0f} ms; signed, both projected on the horizontal "
        "plane, from the first to the second, positive counter-clockwise seen from above (the sense of the rotation), "
        "in -180..180 deg.",
        f"- Online learning: novelty test `{o['novelty']}` with epsilon = {o['epsilon']}; the voters of a step "
        f"whose sensory miss exceeds {o['contradiction']} are forgotten ({o['forget']} per step, the memory kept above "
        f"{o['min_samples']} samples).",
        "",
        "## Results",
        "",
        f"Signed initial-direction error [deg] (positive counter-clockwise seen from above): each controller's mean "
        f"before the change, then the *bias* (the mean less that level) over the first {WINDOW} and the last {LATE} "
        f"reaches after the change and the first {WINDOW} of the washout (a shorter phase: all its reaches, the "
        f"number given). *Recovered*: the last bias within {RECOVERED_BIAS:g} deg. *After-effect*: the washout's bias at "
        f"least {AFTER_EFFECT:g} deg, of the sign opposite to the change's first bias. tau: the time constant of the "
        "exponential fitted to the bias after the change.",
        "",
        "| change | controller | before (signed) | bias after, first | bias after, last | recovered | tau [reaches] | bias washout, first | after-effect |",
        "|---|---|---:|---:|---:|:---:|---:|---:|:---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['change']} | {r['controller']} | {_f(r['signed_before'], '{:+.1f}')} | "
            f"{_f(r['bias_after_first'], '{:+.1f}')} ({r['n_after_first']}) | {_f(r['bias_after_late'], '{:+.1f}')} "
            f"({r['n_after_late']}) | {'yes' if r['recovered'] else 'no'} | {_f(r['fit_tau'], '{:.0f}')} | "
            f"{_f(r['bias_washout_first'], '{:+.1f}')} ({r['n_washout_first']}) | {'yes' if r['after_effect_shown'] else 'no'} |"
        )
    short = [r for r in rows if r["n_after_late"] < LATE or r["n_washout_first"] < WINDOW or r["n_after_first"] < WINDOW]
    if short or before < WINDOW:
        lines += ["", f"The phases here are shorter than the windows of the rules ({before}/{after}/{washout} reaches; the "
                      f"rules ask for {LATE} after the change and {WINDOW} of washout): each window is given by its true "
                      "length, and a verdict on so few reaches, against a level before the change itself taken over "
                      f"{before} reaches, is a fit of noise as much as of adaptation."]
    lines += ["", "Unsigned initial-direction error [deg] (the angle whatever its side: the map's scatter and the change's "
                  "bias together), the same windows, and the share of reaches that reached the target:", "",
              "| change | controller | before | after, first | after, last | washout, first | success before / after / washout |",
              "|---|---|---:|---:|---:|---:|---|"]
    for r in rows:
        succ = " / ".join(_f(None if r["success"][p] is None else 100 * r["success"][p], "{:.0f} %") for p in PHASES)
        lines.append(
            f"| {r['change']} | {r['controller']} | {_f(r['error_before'])} | {_f(r['error_after_first'])} | "
            f"{_f(r['error_after_late'])} | {_f(r['error_washout_first'])} | {succ} |"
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
        lines.append(f"- `{r['change']}`: " + _verdict(r) + f"; {tau}. " + " ".join(_verdict(x) + "." for x in others))
    lines += [
        "",
        "The unsigned error mixes the learned map's own scatter of the initial direction (tens of degrees before "
        "any change, the coarse estimate the paper accepts) with the change's bias: a controller that does not adapt "
        "can stay within twice its pre-change unsigned error. The signed bias takes each controller's own level "
        "before the change as its zero, so it shows the change and its compensation, and the after-effect as an "
        "error the other way.",
    ]
    return "\n".join(lines) + "\n"

