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


def test_summary_of_a_hand_made_result():
    records = []
    for controller in CONTROLLERS:
        for phase, n, value in (("before", 10, 10.0), ("after", 60, None), ("washout", 10, 25.0)):
            for i in range(n):
                v = (10.0 + 30.0 * np.exp(-i / 10.0)) if value is None else value
                records.append({"controller": controller, "change": "rotation", "run": 0, "phase": phase, "reach": i,
                                "reached": True, "time_to_target": 1.0, "initial_direction_error_deg": v, "path_ratio": 1.1})
    row = summarise({"records": records})[0]
    assert row["recovered"] and row["after_effect"] == pytest.approx(15.0)
    assert row["fit_tau"] == pytest.approx(10.0, rel=1e-3)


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
