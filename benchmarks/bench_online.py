"""The online controller of ``asmm adapt`` phase by phase, with settings the command does not expose.

Runs one (change, run) of the adaptation experiment (:mod:`asmm.experiments.adaptation`: the same
maps, starts and targets as ``run_adaptation`` for the same seed, change and run) for two of its
controllers only: ``asmm-online`` (learning while it moves) and ``asmm-frozen`` (the normal arm's
map, never changed). For each phase (before the change, after it, the washout) it prints, per
controller, the share of targets reached and the initial-direction error [deg] over the phase, its
first and its last ``--window`` reaches; for the online one also the memory's size at the end of the
phase, the samples stored and forgotten, and the time per control step: the learning's (the novelty
test, the removal, the insertion) and the rest of the step (the loop and its GRNN query).

Options set what ``asmm adapt`` keeps fixed: the forgetting (``OnlineLearning.contradiction`` and
``forget``) and, with ``--learner mlp``, how many samples of the memory the online perceptron
replays per new one (``AdaptSettings.mlp_replay``; 0: the stream alone).

    python benchmarks/bench_online.py [--change rotation] [--samples 10000] [--reaches 50,300,100]
                                      [--run 0] [--seed 0] [--contradiction 0.6] [--forget 1]
                                      [--learner grnn] [--mlp-replay 3] [--window 5]
"""

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from asmm import human_arm
from asmm.character.changes import BODY_CHANGES, changed_arm
from asmm.control import ASMM, OnlineLearning, SensoryMotorLoop, learn_asmm_map
from asmm.control.online import OnlineDirection
from asmm.control.parametric import OnlineMLP, fit_mlp
from asmm.experiments.adaptation import PHASES, AdaptSettings, _sequence, _stream, reach_metrics


def _row(name: str, metrics: list, window: int) -> str:
    errors = np.array([np.nan if m["initial_direction_error_deg"] is None else m["initial_direction_error_deg"]
                       for m in metrics])
    reached = 100 * np.mean([m["reached"] for m in metrics])
    return (f"| {name} | {reached:.0f} % | {np.nanmean(errors):.1f} | {np.nanmean(errors[:window]):.1f} "
            f"| {np.nanmean(errors[-window:]):.1f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--change", default="rotation", choices=BODY_CHANGES)
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--reaches", default="50,300,100", help="before, after and washout")
    parser.add_argument("--run", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--contradiction", type=float, default=OnlineLearning.contradiction)
    parser.add_argument("--forget", type=int, default=OnlineLearning.forget)
    parser.add_argument("--learner", default="grnn", choices=("grnn", "mlp"))
    parser.add_argument("--mlp-replay", type=int, default=AdaptSettings.mlp_replay)
    parser.add_argument("--window", type=int, default=5, help="reaches averaged at a phase's start and end")
    args = parser.parse_args()
    online_settings = OnlineLearning(contradiction=args.contradiction, forget=args.forget)
    s = AdaptSettings(changes=(args.change,), reaches=tuple(int(v) for v in args.reaches.split(",")),
                      runs=args.run + 1, n_samples=args.samples, seed=args.seed, learner=args.learner,
                      online=online_settings, mlp_replay=args.mlp_replay)
    run, ci = args.run, BODY_CHANGES.index(args.change)
    started = time.perf_counter()
    with threadpool_limits(1):
        arm = human_arm()
        changed = changed_arm(arm, args.change)
        nominal_map = learn_asmm_map(arm, s.learning, rng=_stream(s, 0, run))  # the draws of run_adaptation
        frozen = nominal_map.regressor()
        memory = nominal_map.regressor()
        driver = trainer = None
        if args.learner == "mlp":
            frozen, _ = fit_mlp(nominal_map.inputs, nominal_map.outputs, seed=run)
            driver, _ = fit_mlp(nominal_map.inputs, nominal_map.outputs, seed=run)
            trainer = OnlineMLP(driver, memory=memory, replay=args.mlp_replay, seed=run)
        print(f"{args.change}, N = {args.samples}, reaches {'/'.join(map(str, s.reaches))}, run {run}, seed {args.seed}, "
              f"learner {args.learner}{f' (replay {args.mlp_replay})' if args.learner == 'mlp' else ''}; "
              f"online learning: epsilon {online_settings.epsilon}, contradiction {online_settings.contradiction}, "
              f"forget {online_settings.forget}, min_samples {online_settings.min_samples}")
        rng = _stream(s, 2, ci, run)
        for phase, n in zip(PHASES, s.reaches):
            body = changed if phase == "after" else arm
            q0, targets = _sequence(s, body, n, rng)
            online = OnlineDirection(body, memory, online_settings, driver=driver)
            if trainer is not None:
                online.listeners.append(trainer)
            t0 = time.perf_counter()
            result = SensoryMotorLoop(online, s.loop).reach_batch(targets, q0, record=True)
            seconds = time.perf_counter() - t0
            steps = int(result.steps.sum())
            fixed = ASMM(body, frozen, s.loop).reach_batch(targets, q0, record=True)
            st = online.stats
            print(f"\n{phase}: {n} reaches; online memory at the end {memory.n_samples_fit_} samples "
                  f"({st['stored']} stored, {st['forgotten']} forgotten); {steps} control steps of the online "
                  f"controller: learning {1000 * st['seconds'] / max(steps, 1):.2f} ms a step, the rest of the step "
                  f"{1000 * (seconds - st['seconds']) / max(steps, 1):.2f} ms")
            print(f"| controller | reached | initial-direction error [deg] | first {args.window} | last {args.window} |")
            print("|---|---:|---:|---:|---:|")
            print(_row("asmm-online", reach_metrics(body, result, targets, s.initial_window), args.window))
            print(_row("asmm-frozen", reach_metrics(body, fixed, targets, s.initial_window), args.window))
    print(f"\n{time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    main()
