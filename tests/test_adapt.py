import json

import numpy as np
import pytest

from asmm.cli import main
from asmm.errors import InvalidInputError
from asmm.fileio import MANIFEST
from asmm.experiments import AdaptSettings, run_adaptation
from asmm.experiments.adaptation import CONTROLLERS, PHASES, RECORD_KEYS
from asmm.experiments.adapt_report import fit_time_constant, summarise


def test_adapt_quick_writes_the_three_files_with_the_exact_keys(tmp_path, capsys):
    out = tmp_path / "adapt"
    assert main(["adapt", "--quick", "--workers", "1", "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"adapt.json", "adapt_curves.png", "adapt.md", MANIFEST}
    result = json.loads((out / "adapt.json").read_text())
    assert set(result) == {"settings", "records"}
    assert all(set(r) == set(RECORD_KEYS) for r in result["records"])
    assert {r["controller"] for r in result["records"]} == set(CONTROLLERS)
    assert {r["phase"] for r in result["records"]} == set(PHASES)
    before, after, washout = result["settings"]["reaches"]
    online = [r for r in result["records"] if r["controller"] == "asmm-online"]
    assert [r["reach"] for r in online] == [*range(before), *range(after), *range(washout)]
    assert all(r["time_to_target"] is None or r["reached"] for r in result["records"])
    assert (out / "adapt_curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "adapt.md").read_text()
    assert "Krakauer" in report and "after-effect" in report
    assert " s:" in capsys.readouterr().out  # the time it took


def test_the_online_asmm_recovers_on_rotation_and_the_frozen_one_does_not():
    settings = AdaptSettings(changes=("rotation",), reaches=(8, 80, 1), runs=1, n_samples=3000)
    records = run_adaptation(settings).records

    def error(controller, reaches):
        values = [r["initial_direction_error_deg"] for r in records
                  if r["controller"] == controller and r["phase"] == "after" and r["reach"] in reaches]
        return float(np.mean([v for v in values if v is not None]))

    late = range(50, 80)
    # the frozen map and the nominal GSMM keep the rotation's bias; the online map loses much of it
    assert error("asmm-online", late) < error("asmm-frozen", late) - 8.0
    assert error("asmm-online", late) < error("gsmm-nominal", late) - 8.0
    assert error("asmm-online", late) < error("asmm-online", range(0, 10))


def test_fit_time_constant_finds_a_decay():
    n = np.arange(200)
    fit = fit_time_constant(5.0 + 30.0 * np.exp(-n / 40.0))
    assert fit["tau"] == pytest.approx(40.0, rel=1e-3)
    assert fit["plateau"] == pytest.approx(5.0, abs=1e-3)
    assert fit_time_constant(np.full(50, 3.0))["tau"] is None  # nothing decays


def hand_made(before, after, washout, change="rotation"):
    """Records of every controller with the given signed errors per phase (the unsigned ones their size)."""
    records = []
    for controller in CONTROLLERS:
        for phase, values in (("before", before), ("after", after), ("washout", washout)):
            for i, v in enumerate(values):
                records.append({"controller": controller, "change": change, "run": 0, "phase": phase, "reach": i,
                                "reached": True, "time_to_target": 1.0, "initial_direction_error_deg": abs(v),
                                "initial_direction_signed_deg": v, "path_ratio": 1.1})
    return {"records": records}


def test_summary_of_a_hand_made_result():
    n = np.arange(200)
    row = summarise(hand_made(np.full(50, 4.0), 4.0 + 30.0 * np.exp(-n / 40.0), np.full(100, 4.0 - 12.0)))[0]
    assert row["signed_before"] == pytest.approx(4.0)  # the controller's own level is the biases' zero
    assert row["bias_after_first"] > 25.0 and row["bias_after_late"] == pytest.approx(0.0, abs=1.0)
    assert row["recovered"] and row["after_effect_shown"] and row["bias_washout_first"] == pytest.approx(-12.0)
    assert row["fit_tau"] == pytest.approx(40.0, rel=1e-3) and row["fit_amplitude"] == pytest.approx(30.0, rel=1e-3)
    assert (row["n_after_first"], row["n_after_late"], row["n_washout_first"]) == (10, 50, 10)


def test_the_rules_of_recovery_and_after_effect():
    from asmm.experiments.adapt_report import render_adapt_report

    kept = summarise(hand_made(np.full(50, 30.0), np.full(200, 60.0), np.full(100, 31.0)))[0]  # the rotation's bias kept
    assert not kept["recovered"] and not kept["after_effect_shown"] and kept["fit_tau"] is None
    same_side = summarise(hand_made(np.zeros(50), 30.0 * np.exp(-np.arange(200) / 20.0), np.full(100, 8.0)))[0]
    assert same_side["recovered"] and not same_side["after_effect_shown"]  # a washout bias on the change's side is none
    short = summarise(hand_made(np.zeros(8), np.full(30, 5.0), np.full(3, -9.0)))[0]
    assert (short["n_after_late"], short["n_washout_first"]) == (30, 3) and short["recovered"] and short["after_effect_shown"]
    result = hand_made(np.full(50, 30.0), np.full(200, 60.0), np.full(100, 31.0))
    result["settings"] = {"reaches": [50, 200, 100], "runs": 1, "n_samples": 100, "learner": "grnn", "reach_distance": 0.1,
                          "start_deg": [0], "start_jitter": 0.0, "initial_window": 0.1, "workers": 1, "seconds": 1.0,
                          "versions": {"asmm": "x", "machine": "y"}, "loop": {"tolerance": 0.01, "max_steps": 10, "dt": 0.02},
                          "online": {"novelty": "n", "epsilon": 0.1, "contradiction": 0.1, "forget": 1, "min_samples": 1}}
    report = render_adapt_report(result, "asmm adapt")
    assert "recovers (" not in report and "does not recover (a bias of +30.0 deg over the last 50 reaches" in report
    assert "| rotation | asmm-online | +30.0 | +30.0 (10) | +30.0 (50) | no |" in report
    assert "with no decaying" not in report and "no decaying exponential could be fitted" in report


def test_a_rotation_of_the_sensed_hand_gives_a_positive_bias_to_a_controller_that_cannot_adapt():
    settings = AdaptSettings(changes=("rotation",), reaches=(16, 16, 1), runs=1, n_samples=3000)
    rows = {r["controller"]: r for r in summarise({"records": run_adaptation(settings).records})}
    assert 15.0 < rows["gsmm-nominal"]["bias_after_first"] < 45.0  # the sensed hand turned +30 deg, counter-clockwise
    assert 15.0 < rows["asmm-frozen"]["bias_after_first"] < 45.0
    assert all(isinstance(r["initial_direction_signed_deg"], float) or r["initial_direction_signed_deg"] is None
               for r in run_adaptation(AdaptSettings(changes=("rotation",), reaches=(2, 2, 1), runs=1, n_samples=500)).records)


@pytest.mark.parametrize(
    "values, message",
    [
        (dict(changes=("melt",)), "change must be one of"),
        (dict(reaches=(1, 2)), "reaches must be 3 numbers"),
        (dict(reaches=(5, 0, 5)), "reaches must be >= 1"),
        (dict(runs=0), "runs must be >= 1"),
        (dict(n_samples=10), "n_samples must be >= 40"),
        (dict(learner="svm"), "learner must be one of"),
    ],
)
def test_bad_settings_are_refused(values, message):
    with pytest.raises(InvalidInputError, match=message):
        AdaptSettings(**values)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--runs", "0"], "runs (--runs) must be >= 1, got 0"),
        (["--reaches", "0"], "reaches (--reaches) must be >= 1, got 0"),
        (["--reaches", "1,2"], "argument --reaches: expected N"),
        (["--samples", "5"], "n_samples (--samples) must be >= 40"),
        (["--change", "melt"], "argument --change: invalid choice"),
        (["--workers", "0"], "workers (--workers) must be >= 1, got 0"),
        (["--learner", "svm"], "argument --learner: invalid choice"),
    ],
)
def test_adapt_bad_input_exits_2_with_the_option_named(argv, message, capsys, tmp_path):
    try:
        status = main(["adapt", *argv, "--out", str(tmp_path / "o")])
    except SystemExit as exc:
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2
    assert message in err
    assert "Traceback" not in err


def test_records_are_the_same_serial_or_parallel():
    settings = AdaptSettings(changes=("tool", "stiff-elbow"), reaches=(2, 3, 2), runs=1, n_samples=300)
    assert run_adaptation(settings, workers=2).records == run_adaptation(settings, workers=1).records


def test_runaway_sizes_are_refused_before_any_work(tmp_path, capsys):
    for argv, message in ((["--reaches", "99999999999"], "reaches (--reaches) must be <= 10,000"),
                          (["--runs", "5000"], "runs (--runs) must be <= 1,000"),
                          (["--workers", "2147483648"], "workers (--workers) must be <= 256")):
        assert main(["adapt", "--quick", *argv, "--out", str(tmp_path / "out")]) == 2
        assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
