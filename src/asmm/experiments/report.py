"""``report.md``: the paper's figures beside ours, the W sensitivity and a discussion."""

from __future__ import annotations

import numpy as np

from ..character.arm import FOREARM_FRACTION, HAND_FRACTION, UPPER_ARM_FRACTION
from .paper_figures import aggregate, chain_label

ARM_LENGTH_FRACTION = UPPER_ARM_FRACTION + FOREARM_FRACTION + HAND_FRACTION

__all__ = ["render_report"]


def _f(x, fmt="{:.3f}"):
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else fmt.format(x)


def _pct(x):
    return _f(None if x is None else 100 * x, "{:.1f} %")


def render_report(result: dict, command: str) -> str:
    """Markdown text of the report for a protocol result (the dict of ``results.json``)."""
    s = result["settings"]
    records = result["records"]
    sizes, e_lo, e_mean, e_hi, e_g = aggregate(records, "error_rate")
    _, _, t_mean, _, t_g = aggregate(records, "mean_time_to_target")
    _, _, r_mean, _, r_g = aggregate(records, "mean_residual_distance")
    loop, learning, chain = s["loop"], s["learning"], result["chain"]
    robot = s.get("urdf") is not None
    lines = [
        "# ASMM experiments (paper section 6.3), regenerated" + (f" on the robot `{chain['name']}`" if robot else ""),
        "",
        f"Produced by `{command}` with asmm {s['versions']['asmm']} "
        f"(Python {s['versions']['python']}, numpy {s['versions']['numpy']}, {s['versions']['machine']}).",
        "",
        "## Protocol",
        "",
        f"- {s['runs']} learning runs; in each, {s['n_targets']} random targets (end points of random "
        "configurations within the joint limits, so every target is reachable) and random initial "
        "configurations; the same targets and starts for ASMM at every N and for GSMM.",
        _chain_line(s, chain),
        f"- A target is reached when the end point is within **{_tolerance(loop['tolerance'], chain)}** of it; a trial ends "
        f"unreached when the best distance has not improved by {loop['stall_distance']} m for "
        f"{loop['stall_steps']} iterations, or after {loop['max_steps']} iterations.",
        f"- Loop: dt = {loop['dt']} s, gain g(d, t) = {loop['max_speed']} rad/s * tanh(go(t) d / "
        f"{loop['max_speed']}) with the GO signal go(t) = {loop['stiffness']} t^2 / (t^2 + {loop['onset']}^2) "
        f"rad/s per m, second-order filter with two stages of tau = {loop['tau']} s, joints slowed within "
        f"{loop['limit_margin']} rad of their limits.",
        f"- GRNN: k = {learning['n_neighbors']} neighbours, relative bandwidth h = {learning['bandwidth']}, "
        f"W = diag({_joint_weights(learning)}, {learning['direction_weight']} on each "
        "coordinate of the unit direction da).",
        f"- Learning: epsilon = {learning['epsilon']}, probing step = {learning['step']} rad, sizes N = "
        f"{', '.join(str(n) for n in s['sizes'])}; seed {s['seed']}.",
        "",
        "## Results against N",
        "",
        "| N | error rate min | mean | max | time to target mean [it] | residual mean [m] |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for i, n in enumerate(sizes):
        lines.append(
            f"| {n} | {_pct(e_lo[i])} | {_pct(e_mean[i])} | {_pct(e_hi[i])} | {_f(t_mean[i], '{:.1f}')} | {_f(r_mean[i])} |"
        )
    lines.append(
        f"| GSMM | {_pct(e_g['min'])} | {_pct(e_g['mean'])} | {_pct(e_g['max'])} | {_f(t_g['mean'], '{:.1f}')} | {_f(r_g['mean'])} |"
    )
    # where ASMM first matches GSMM
    match = next((int(n) for n, e in zip(sizes, e_mean) if np.isfinite(e) and e <= e_g["mean"]), None)
    big = [i for i, n in enumerate(sizes) if n >= 60000]
    plateau = float(np.nanmean(e_mean[big])) if big else float("nan")
    final_t = t_mean[-1] if len(t_mean) else float("nan")
    lines += [
        "",
        "Figures: `fig6_error_rate.png`, `fig7_time_to_target.png`, `fig8_residual_distance.png` "
        "(min, mean and max over runs; GSMM dashed), `fig9_successive_targets.png`.",
        "",
        "## The paper beside ours",
        "",
        f"| quantity | paper (its human arm) | here ({chain_label(result)}) |",
        "|---|---|---|",
        f"| ASMM error rate for N >= 60,000 | about 5 % | {_pct(plateau) if big else 'n/a (no N >= 60,000 in this run)'} |",
        f"| GSMM (true gradient) error rate | 12.5 % | {_pct(e_g['mean'])} |",
        f"| N at which ASMM matches GSMM's error rate | about 9,000 | {match if match is not None else 'not reached'} |",
        f"| time to target levels off | near N = 80,000 | {_f(final_t, '{:.1f}')} iterations at N = {sizes[-1] if len(sizes) else 'n/a'} "
        f"(GSMM {_f(t_g['mean'], '{:.1f}')}) |",
    ]
    lines += _mlp_section(records)
    sweep = result.get("w_sweep") or []
    if sweep:
        lines += [
            "",
            "## Sensitivity to the weight of da in W",
            "",
            f"Each row learns its own map of N = {sweep[0]['n_samples']} samples with that weight (the "
            "joints' part of W as above) and reaches run 0's targets.",
            "",
            "| weight on da | error rate | time to target [it] |",
            "|---:|---:|---:|",
        ]
        for row in sweep:
            lines.append(f"| {row['direction_weight']:g} | {_pct(row['error_rate'])} | {_f(row['mean_time_to_target'], '{:.1f}')} |")
    fig9 = result.get("fig9")
    if fig9:
        lines += [
            "",
            "## Three successive targets (figure 9)",
            "",
            f"Among {fig9['tries']} seeded tries (random start, three random targets, each reach starting from "
            "rest where the previous one ended; ASMM with the largest map of run 0):",
            "",
            f"- ASMM reaches all three while GSMM misses at least one: **{fig9['asmm_all_gsmm_not']}**",
            f"- GSMM reaches all three while ASMM misses at least one: **{fig9['gsmm_all_asmm_not']}**",
            f"- both reach all three: {fig9['both_all']}; neither: {fig9['neither_all']}",
            "",
            f"The case drawn is try {fig9['chosen']}, chosen by the rule '{fig9['chosen_rule']}': the first try "
            "in which ASMM reaches all three targets while GSMM reaches the first two and stalls on the third "
            "(the paper's case); failing that, the first try only ASMM completes.",
            f"ASMM reached {fig9['asmm_reached']}, GSMM reached {fig9['gsmm_reached']}.",
        ]
    lines += ["", "## Discussion", ""]
    lines += _discussion(e_mean, e_g, sizes, match, plateau, sweep, fig9)
    return "\n".join(lines) + "\n"


def _mlp_section(records: list) -> list:
    """The GRNN and the perceptron side by side (paper section 5.1), when the protocol ran both."""
    mlp = [r for r in records if r["controller"] == "mlp"]
    if not mlp:
        return []
    sizes, _, e_grnn, _, _ = aggregate(records, "error_rate")
    _, _, e_mlp, _, _ = aggregate(records, "error_rate", "mlp")
    _, _, t_grnn, _, _ = aggregate(records, "mean_time_to_target")
    _, _, t_mlp, _, _ = aggregate(records, "mean_time_to_target", "mlp")
    _, _, s_grnn, _, _ = aggregate(records, "insert_seconds")
    _, _, s_mlp, _, _ = aggregate(records, "train_seconds", "mlp")
    lines = [
        "",
        "## Non-parametric against parametric learning (section 5.1)",
        "",
        "At each N a perceptron (scikit-learn MLPRegressor, two hidden layers of 64, Adam with early stopping) "
        "is trained on exactly the N samples the GRNN stores and drives the same loop to the same targets. "
        "GRNN insertion: building the memory (kd-tree) from the N samples; MLP training: its fit on them.",
        "",
        "| N | GRNN error rate | MLP error rate | GRNN time to target [it] | MLP time to target [it] | GRNN insertion [s] | MLP training [s] |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for i, n in enumerate(sizes):
        lines.append(f"| {n} | {_pct(e_grnn[i])} | {_pct(e_mlp[i])} | {_f(t_grnn[i], '{:.1f}')} | {_f(t_mlp[i], '{:.1f}')} | "
                     f"{_f(s_grnn[i], '{:.3f}')} | {_f(s_mlp[i], '{:.1f}')} |")
    return lines


def _discussion(e_mean, e_g, sizes, match, plateau, sweep, fig9) -> list:
    out = []
    if len(e_mean) > 1 and np.isfinite(e_mean[0]) and np.isfinite(e_mean[-1]):
        trend = "falls" if e_mean[-1] < e_mean[0] else "does not fall"
        out.append(
            f"- ASMM's mean error rate {trend} as N grows, from {_pct(e_mean[0])} at N = {sizes[0]} to "
            f"{_pct(e_mean[-1])} at N = {sizes[-1]}; GSMM with the true gradient fails on {_pct(e_g['mean'])} "
            "of the same targets."
        )
    out.append(
        "- Our reading of GSMM's failures: every target is reachable, so a stalled GSMM trial sits where "
        "the gradient, projected onto the joint limits, vanishes with the end point still away from the "
        "target. ASMM's direction is an average of stored unit changes, biased and noisy, so it need not "
        "stop there; this is the paper's conjecture, and the successive-target counts above measure it."
    )
    if match is not None:
        out.append(
            f"- ASMM first matches GSMM's error rate at N = {match}, to be compared with about 9,000 in the "
            "paper. The exact figure depends on the chain's limits, the loop's gain and stall rule, and on W, "
            "none of which the paper states fully."
        )
    if sweep:
        worst = max(sweep, key=lambda r: r["error_rate"])
        best = min(sweep, key=lambda r: r["error_rate"])
        out.append(
            f"- The paper's weight of 0.005 on da is stated in its own, unstated units. With da a unit vector "
            f"and joint angles in radians, a weight of {worst['direction_weight']:g} gives {_pct(worst['error_rate'])} "
            f"failures, while {best['direction_weight']:g} gives {_pct(best['error_rate'])}: a tiny weight makes "
            "the neighbours ignore the wanted direction, so the estimate averages changes in every direction. "
            "We use weights of order 1, where the direction and the posture count alike."
        )
    out.append(
        "- Our stall rule ends a trial whose best distance has not improved for a while; a longer window "
        "lets more ASMM trials escape (it changes GSMM little, as its plateaus are true minima) and costs time."
    )
    return out


def _chain_line(s: dict, chain: dict) -> str:
    """The protocol's line on the chain: the arm preset and its height, or the robot and its file."""
    reach = (f"reach {chain['reach']:.3f} m, the largest distance of the end point from the centre of its "
             "workspace")
    if s.get("urdf") is None:
        return (f"- Arm: the {chain['n_dof']}-DOF human arm preset (`{chain['name']}`) for a body height of "
                f"{s['height']} m (from the shoulder to the tip of the hand {ARM_LENGTH_FRACTION * s['height']:.3f} m; "
                f"{reach}).")
    links = f"from its link `{s['base']}`" if s.get("base") else "from its root link"
    joints = ", ".join(f"`{name}`" for name in chain["joint_names"])
    return (f"- Robot: `{chain['name']}`, {chain['n_dof']} DOF ({joints}), read from the URDF file "
            f"`{s['urdf']}` {links} to the origin of `{s['tip']}` (the end point); {reach}.")


def _tolerance(tolerance, chain: dict) -> str:
    """The tolerance in metres and as a share of the chain's workspace radius (the report's reach), as the settings
    gave it first."""
    metres, share = chain["tolerance"], 100.0 * chain["tolerance"] / chain["reach"]
    if isinstance(tolerance, str):  # "5%"
        return f"{metres:.3g} m ({tolerance} of the reach)"
    return f"{metres:g} m ({share:.1f} % of the reach)"


def _joint_weights(learning: dict) -> str:
    """The joints' part of W as words: the paper's uniform weight or the measured per-joint one."""
    scale = learning["joint_scale"]
    if scale == "uniform":
        return f"{learning['joint_weight']} on each joint angle [rad]"
    if scale == "sensitivity":
        how = "its sensitivity measured in each run (mean end-point displacement per radian over the joints' mean)"
    else:
        how = "the factors " + ", ".join(f"{v:.3g}" for v in scale)
    return f"{learning['joint_weight']} on each joint angle [rad] times {how}"
