import json

from asmm.experiments import QUICK, ReproduceSettings, run_protocol


def test_same_seed_same_results_serial_or_parallel():
    settings = ReproduceSettings(**{**QUICK, "runs": 2, "n_targets": 25})
    serial = run_protocol(settings, workers=1).to_json()
    again = run_protocol(settings, workers=1).to_json()
    parallel = run_protocol(settings, workers=2).to_json()
    dump = lambda r: json.dumps(r, sort_keys=True)  # noqa: E731
    assert dump(serial) == dump(again) == dump(parallel)
    other = run_protocol(ReproduceSettings(**{**QUICK, "runs": 2, "n_targets": 25, "seed": 1}), workers=1).to_json()
    assert dump(other["records"]) != dump(serial["records"])


def test_error_rate_falls_with_more_samples():
    settings = ReproduceSettings(runs=2, n_targets=60, sizes=(200, 4000), w_sweep=(), fig9_tries=0)
    records = run_protocol(settings, workers=1).records
    mean = lambda n: sum(r["error_rate"] for r in records if r["controller"] == "asmm" and r["n_samples"] == n) / 2  # noqa: E731
    assert mean(4000) < mean(200)
