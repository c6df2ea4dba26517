"""asmm sweep: the grid's parsing and checks, the table, resuming after a stop, and the folder's fixed settings."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from asmm.cli import main
from asmm.errors import InvalidInputError
from asmm.experiments import ReproduceSettings, run_protocol
from asmm.experiments import sweep as sweep_module
from asmm.experiments.sweep import TABLE_COLUMNS, SweepCost, SweepSettings, read_summary, sweep, sweep_cost
from asmm.experiments.sweep_params import parse_grid

#: The smallest protocol the settings allow that still reaches a few targets: seconds for a grid.
TINY = ["--runs", "2", "--targets", "4", "--sizes", "50,100"]
TINY_PROTOCOL = ReproduceSettings(runs=2, n_targets=4, sizes=(50, 100))


def _rows(path):
    with open(path, newline="") as handle:
        return list(csv.reader(handle))


# ---------------------------------------------------------------------- parsing
def test_the_grid_keeps_its_order_and_normalises_the_values():
    grid = parse_grid(["n_neighbors=40,20", "tolerance=5.0%,0.05", "direction_weight=1,2"])
    settings = SweepSettings(grid, TINY_PROTOCOL)
    assert list(settings.grid) == ["n_neighbors", "tolerance", "direction_weight"]
    assert settings.grid["tolerance"] == ("5%", 0.05) and settings.grid["direction_weight"] == (1.0, 2.0)
    assert settings.n_points == 2 * 2 * 2 * 2
    first, second = settings.settings()[:2]
    assert first == {"n_neighbors": 40, "tolerance": "5%", "direction_weight": 1.0}
    assert second["direction_weight"] == 2.0  # the last parameter varies fastest
    assert SweepSettings({"direction_weight": [1, 2]}, TINY_PROTOCOL).grid == {"direction_weight": (1.0, 2.0)}


@pytest.mark.parametrize("params, extra, message", [
    ([], [], "param (--param) must be given at least once"),
    (["epsilon"], [], "param (--param) must be NAME=V1,V2,..."),
    (["epsilonn=0.1"], [], "param (--param) must name a learning setting (n_neighbors, bandwidth"),
    (["epsilonn=0.1"], [], "or a loop setting (dt, max_speed"),
    (["epsilonn=0.1"], [], "got 'epsilonn'"),
    (["n_samples=100"], [], "every point is evaluated at each size N of the protocol's sizes (--sizes)"),
    (["n_neighbors=40,abc"], [], "param (--param) n_neighbors must be integers separated by commas, got 'abc'"),
    (["n_neighbors=4.5"], [], "n_neighbors must be integers separated by commas, got '4.5'"),
    (["epsilon=0.1,x"], [], "param (--param) epsilon must be numbers separated by commas, got 'x'"),
    (["epsilon="], [], "param (--param) epsilon must have at least one value after '='"),
    (["epsilon=0.1,,0.2"], [], "epsilon must have values separated by single commas, got an empty value in '0.1,,0.2'"),
    (["epsilon=0.1,0.10"], [], "param (--param) epsilon must have distinct values, got 0.1 twice"),
    (["epsilon=0.1", "epsilon=0.2"], [], "param (--param) epsilon must be given once with all its values"),
    (["epsilon=0.1,-1"], [], "epsilon must be values its setting accepts, got '-1.0': epsilon must be >= 0, got -1.0"),
    (["dt=nan"], [], "dt must be values its setting accepts, got 'nan': dt must be finite"),
    (["novelty=joint,other"], [], "novelty must be values its setting accepts, got 'other': novelty must be one of"),
    (["tolerance=5%,200%"], [], "tolerance must be values its setting accepts, got '200%'"),
    (["n_neighbors=40,200"], [], "n_neighbors must be values its setting accepts, got '200': n_samples must be >= n_neighbors=200, got 100"),
    (["joint_weight=0,1", "direction_weight=0,1"], [],
     ("param (--param) values joint_weight=0.0, direction_weight=0.0 must make valid settings together, got: "
      "joint_weight and direction_weight must not both be 0")),
    (["epsilon=0.1,0.2"], ["--epsilon", "0.3"], "param (--param) epsilon is swept with --param and fixed with --epsilon"),
    ([f"epsilon={','.join(str(0.01 * i) for i in range(1, 200))}"], ["--runs", "1000"],
     "grid must have at most 1,000 points (settings x runs; each point learns a map"),
    ([f"epsilon={','.join(str(0.001 * i) for i in range(1, 20001))}"], [],  # 20,000 values: refused at once
     "run a part of the grid at a time into the same --out, whose points are kept), got 20,000 settings x 2 runs"),
    ([f"epsilon={','.join(str(0.01 * i) for i in range(1, 102))}"], ["--sizes", "100000", "--runs", "1"],
     "101 points (settings x 1 runs) of maps of up to 100,000 samples, 10,100,000 samples learned in all"),
    # every swept value is bounded: no run of unbounded memory, no overflow, no traceback from deep inside
    (["batch_size=20000000"], [], "param (--param) batch_size must be <= 4,096 (the learning compares every two "
                                  "candidates of a batch"),
    (["batch_size=100000000000"], [], "param (--param) batch_size must be <= 4,096"),
    (["batch_size=1e11"], [], "param (--param) batch_size must be integers separated by commas, got '1e11'"),
    (["step=1e-300"], [], "param (--param) step must be between 1e-09 and 1 rad (a probe must move the end point"),
    (["step=0.01,5"], [], "param (--param) step must be between 1e-09 and 1 rad"),
    (["epsilon=0.1,3"], [], "param (--param) epsilon must be between 0 and 2 (a candidate's novelty is a distance"),
    (["onset=1e300"], [], "param (--param) onset must be between 0.001 and 1000 s"),
    (["dt=1e300"], [], "param (--param) dt must be between 0.0001 and 1 s"),
    (["go_exponent=1e300"], [], "param (--param) go_exponent must be between 1 and 16"),
    (["stall_steps=1000000000000000000"], [], "param (--param) stall_steps must be <= 100,000"),
    (["bandwidth=1e-300"], [], "param (--param) bandwidth must be between 0.001 and 1000"),
    (["joint_weight=1e300"], [], "param (--param) joint_weight must be between 0 and 1e+06"),
    (["tolerance=1e300"], [], "param (--param) tolerance must be between 0 and 0.9"),
    (["joint_scale=1:1"], [], "param (--param) joint_scale must have 7 factors joined by ':' (one per joint of the "
                              "chain), got 2: 1.0:1.0"),
    (["joint_scale=1:1:1:1:1:1:1e300"], [], "param (--param) joint_scale must be between 0 and 1e+06"),
    (["epsilon=0.1"], ["--sizes", ",".join(str(n) for n in range(50, 151))],
     "sizes (--sizes) must be at most 100 numbers for a sweep (every point is evaluated at each"),
    (["epsilon=0.1"], ["--workers", "0"], "workers (--workers) must be >= 1, got 0"),
    (["epsilon=0.1"], ["--dask-address", "nowhere"], "dask_address (--dask-address) must be 'local' or a Dask scheduler "
                                                     "address"),
])
def test_bad_grids_are_refused_before_any_work(tmp_path, capsys, params, extra, message):
    out = tmp_path / "out"
    argv = ["sweep", *[a for p in params for a in ("--param", p)], *TINY, *extra, "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_a_big_grid_runs_with_yes(tmp_path, monkeypatch):
    given = []

    def stand_in(settings, out, **kw):
        given.append(settings)
        os.makedirs(out)
        summary = {"points": settings.n_points, "computed": 0, "reused": 0, "damaged_points_recomputed": [],
                   "figures_skipped": 0}
        (tmp_path / "s" / "sweep.json").write_text(json.dumps(summary))
        return []

    monkeypatch.setattr(sweep_module, "sweep", stand_in)
    values = ",".join(str(0.01 * i) for i in range(1, 102))
    argv = ["sweep", "--param", f"epsilon={values}", "--sizes", "100000", "--runs", "1", "--yes", "--out",
            str(tmp_path / "s")]
    assert main(argv) == 0
    assert given and given[0].n_points == 101


# ---------------------------------------------------------------------- the table
def test_a_tiny_sweep_writes_the_table_the_figure_and_its_settings(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--param", "direction_weight=0.5,2", "--param", "n_neighbors=20,40", *TINY, "--workers", "1",
            "--out", str(out)]
    assert main(argv) == 0
    assert "8 points: 8 computed, 0 already in" in capsys.readouterr().out
    rows = _rows(out / "sweep.csv")
    assert rows[0] == ["direction_weight", "n_neighbors", *TABLE_COLUMNS]
    assert len(rows) == 1 + 2 * 2 * 2 * 2  # settings x runs x sizes
    assert [r[:4] for r in rows[1:5]] == [["0.5", "20", "0", "50"], ["0.5", "20", "0", "100"],
                                          ["0.5", "20", "1", "50"], ["0.5", "20", "1", "100"]]
    assert all(0.0 <= float(r[4]) <= 1.0 for r in rows[1:])
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [".asmm-outputs.json", "points", "sweep.csv", "sweep.json", "sweep_error_rate.png"]
        + (["sweep.parquet"] if _has_pyarrow() else []))
    assert len(list((out / "points").glob("*.json"))) == 8 + 1  # one file per point, and the fixed settings
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["grid"] == {"direction_weight": [0.5, 2.0], "n_neighbors": [20, 40]} and meta["runs"] == 2
    assert meta["fixed"]["n_targets"] == 4 and meta["fixed"]["swept"] == ["direction_weight", "n_neighbors"]
    assert "direction_weight" not in meta["fixed"]["learning"] and meta["versions"]["asmm"]
    assert (meta["points"], meta["computed"], meta["reused"]) == (8, 8, 0)


def _has_pyarrow():
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def test_the_parquet_table_has_the_csv_rows(tmp_path):
    # sweep.parquet is written only where pyarrow is installed (an option for users; the test extra installs it)
    pq = pytest.importorskip("pyarrow.parquet", reason="sweep.parquet is written only where pyarrow is installed")
    settings = SweepSettings({"tolerance": (0.05, "5%")}, TINY_PROTOCOL)
    sweep(settings, tmp_path)
    table = pq.read_table(tmp_path / "sweep.parquet").to_pylist()
    rows = _rows(tmp_path / "sweep.csv")
    assert [list(r) for r in (t.keys() for t in table[:1])] == [rows[0]]
    assert [r["tolerance"] for r in table] == ["0.05"] * 4 + ["5%"] * 4  # a column of metres and shares, as text
    assert table[0]["error_rate"] == float(rows[1][rows[0].index("error_rate")])


def test_one_parameter_draws_a_line_and_three_a_heat_map_per_value_of_the_third(tmp_path):
    settings = SweepSettings({"direction_weight": (1.0, 2.0), "n_neighbors": (20, 40), "tolerance": (0.05, "5%")},
                             ReproduceSettings(runs=1, n_targets=3, sizes=(50,)))
    paths = sweep(settings, tmp_path)
    names = sorted(p.name for p in paths if p.suffix == ".png")
    assert names == ["sweep_error_rate_tolerance=0.05.png", "sweep_error_rate_tolerance=5pct.png"]


def test_a_point_at_the_protocols_settings_gives_the_protocols_records(tmp_path):
    protocol = ReproduceSettings(runs=2, n_targets=4, sizes=(50, 100), w_sweep=(), fig9_tries=0)
    records = [r for r in run_protocol(protocol).records if r["controller"] == "asmm"]
    rows = sweep_module.run_sweep(SweepSettings({"direction_weight": (protocol.learning.direction_weight,)}, protocol),
                                  tmp_path).rows
    key = lambda r: (r["run"], r["n_samples"])
    assert [(key(r), r["error_rate"], r["mean_residual_distance"]) for r in sorted(rows, key=key)] == \
        [(key(r), r["error_rate"], r["mean_residual_distance"]) for r in sorted(records, key=key)]


# ---------------------------------------------------------------------- resuming
class _Counting:
    """A stand-in for a task that counts its calls (the serial pool runs tasks in this process)."""

    def __init__(self, task, fail_at=None):
        self.task, self.calls, self.fail_at = task, 0, fail_at

    def __call__(self, *args):
        self.calls += 1
        if self.calls == self.fail_at:
            raise KeyboardInterrupt  # a Ctrl-C in the middle of the sweep
        return self.task(*args)


def _mtimes(folder):
    return {p.name: p.stat().st_mtime_ns for p in (folder / "points").glob("*.json")}


def test_an_interrupted_sweep_restarts_without_computing_the_finished_points(tmp_path, monkeypatch):
    settings = SweepSettings({"direction_weight": (0.5, 1.0, 2.0)}, TINY_PROTOCOL)  # 6 points, 2 evaluations each
    stopped = _Counting(sweep_module.task_eval_asmm, fail_at=6)  # in the third point's second evaluation
    monkeypatch.setattr(sweep_module, "task_eval_asmm", stopped)
    with pytest.raises(KeyboardInterrupt):
        sweep(settings, tmp_path)
    finished = _mtimes(tmp_path)
    assert len(finished) == 1 + 2 and not (tmp_path / "sweep.csv").exists()  # settings.json and two points
    learning = _Counting(sweep_module.task_learn)
    monkeypatch.setattr(sweep_module, "task_learn", learning)
    monkeypatch.setattr(sweep_module, "task_eval_asmm", stopped.task)
    sweep(settings, tmp_path)
    assert learning.calls == 4  # only the missing points were learned
    after = _mtimes(tmp_path)
    assert len(after) == 1 + 6 and all(after[name] == t for name, t in finished.items())  # not rewritten
    table = (tmp_path / "sweep.csv").read_text()
    # the same table as a sweep run at one go, with none of the points lost and none twice
    fresh = tmp_path / "fresh"
    sweep(settings, fresh)
    assert (fresh / "sweep.csv").read_text() == table
    assert json.loads((tmp_path / "sweep.json").read_text())["computed"] == 4
    # deleted points are computed again, the others read
    for point in [p for p in (tmp_path / "points").glob("*.json") if p.name != "settings.json"][:2]:
        point.unlink()
    learning.calls = 0
    sweep(settings, tmp_path)
    assert learning.calls == 2 and (tmp_path / "sweep.csv").read_text() == table


def test_a_killed_sweep_keeps_its_finished_points(tmp_path):
    out = tmp_path / "s"
    argv = [sys.executable, "-m", "asmm.cli", "sweep", "--param", "direction_weight=0.5,1,2,4,8", *TINY, "--workers", "1",
            "--out", str(out)]
    child = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while len(list((out / "points").glob("*.json"))) < 3 and time.monotonic() < deadline and child.poll() is None:
            time.sleep(0.05)
        os.kill(child.pid, signal.SIGKILL)
    finally:
        code = child.wait()
    finished = _mtimes(out)
    assert code == -signal.SIGKILL  # killed while it ran, not finished first
    assert 3 <= len(finished) < 1 + 10  # the fixed settings and the points finished before the kill, not all
    assert main(argv[3:]) == 0
    after = _mtimes(out)
    assert len(after) == 1 + 10 and all(after[name] == t for name, t in finished.items())
    assert not list((out / "points").glob(".*asmm-tmp*"))  # a write the kill cut short was cleared by the next
    assert len(_rows(out / "sweep.csv")) == 1 + 10 * 2


def test_a_folder_of_other_fixed_settings_is_refused_and_a_larger_grid_reuses_its_points(tmp_path, capsys):
    out = str(tmp_path / "s")
    base = ["sweep", "--param", "direction_weight=0.5,2", *TINY, "--workers", "1", "--out", out]
    assert main(base) == 0
    before = _mtimes(tmp_path / "s")
    capsys.readouterr()
    assert main([*base, "--seed", "1"]) == 2
    err = capsys.readouterr().err
    assert "holds the points of a sweep with other fixed settings" in err and "seed (0 there, 1 here)" in err
    assert main(["sweep", "--param", "epsilon=0.1,0.2", *TINY, "--out", out]) == 2
    err = capsys.readouterr().err
    assert "learning.direction_weight (swept there, 2.0 here)" in err and "learning.epsilon (0.1 there, swept here)" in err
    assert _mtimes(tmp_path / "s") == before
    # more values and more runs: only the new points are computed
    assert main(["sweep", "--param", "direction_weight=0.5,2,4", *TINY[2:], "--runs", "3", "--workers", "1",
                 "--out", out]) == 0
    assert "9 points: 5 computed, 4 already in" in capsys.readouterr().out
    assert len(_rows(tmp_path / "s" / "sweep.csv")) == 1 + 9 * 2


def test_a_damaged_point_is_computed_again(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--param", "direction_weight=2", *TINY, "--workers", "1", "--out", str(out)]
    assert main(argv) == 0
    table = (out / "sweep.csv").read_text()
    point = next(p for p in (out / "points").glob("*.json") if p.name != "settings.json")
    point.write_text('{"records": "edited"}')
    capsys.readouterr()
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert f"points/{point.name} did not hold its point: computed again" in captured.err
    assert "2 points: 1 computed, 1 already in" in captured.out and (out / "sweep.csv").read_text() == table
    data = json.loads(point.read_text())
    point.write_text(json.dumps({**data, "format": data["format"] + 1}))  # a point of another format is not read
    assert main(argv) == 0
    assert f"points/{point.name} did not hold its point: computed again" in capsys.readouterr().err


def test_sweep_settings_refuse_what_is_not_a_grid():
    with pytest.raises(InvalidInputError, match="grid must map at least one setting"):
        SweepSettings({}, TINY_PROTOCOL)
    with pytest.raises(InvalidInputError, match="param epsilon must have a sequence of values, got 0.1"):
        SweepSettings({"epsilon": 0.1}, TINY_PROTOCOL)
    with pytest.raises(InvalidInputError, match="learner must be 'grnn' for a sweep"):
        SweepSettings({"epsilon": (0.1,)}, ReproduceSettings(runs=1, n_targets=2, sizes=(50,), learner="mlp"))


def test_the_cost_of_a_sweep_counts_every_point():
    settings = SweepSettings({"epsilon": (0.1, 0.2, 0.3)}, TINY_PROTOCOL)  # 3 settings x 2 runs, N = 50 and 100
    assert sweep_cost(settings) == SweepCost(points=6, samples=6 * 100, reaches=6 * 2 * 4)


def test_the_summary_is_read_back_as_a_regular_file_of_json(tmp_path):
    out = tmp_path / "s"
    sweep(SweepSettings({"direction_weight": (2.0,)}, ReproduceSettings(runs=1, n_targets=2, sizes=(50,))), out)
    summary = read_summary(out)
    assert (summary["points"], summary["computed"] + summary["reused"]) == (1, 1)
    (out / "sweep.json").write_text("{")
    with pytest.raises(InvalidInputError, match="sweep.json must hold the JSON a sweep wrote"):
        read_summary(out)
    (out / "sweep.json").write_text("[1]")
    with pytest.raises(InvalidInputError, match="sweep.json must hold a JSON object, got list"):
        read_summary(out)
    if hasattr(os, "symlink"):
        (out / "sweep.json").unlink()
        os.symlink("/dev/zero", out / "sweep.json")
        with pytest.raises(InvalidInputError, match="sweep.json must be a regular file"):
            read_summary(out)
