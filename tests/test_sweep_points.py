"""asmm.experiments.sweep_points: a sweep's state files, read back only as the regular files asmm wrote."""

import contextlib
import csv
import json
import logging
import os
import shutil
import signal
import time

import pytest

from asmm.cli import main
from asmm.errors import InvalidInputError
from asmm.experiments.sweep_points import MAX_STATE_BYTES, PointStore, plain


def _rows(path):
    with open(path, newline="") as handle:
        return list(csv.reader(handle))


def test_a_store_writes_a_point_and_refuses_another_sweeps_folder(tmp_path):
    store = PointStore(tmp_path, {"seed": 0})
    store.claim()
    assert json.loads((tmp_path / "points" / "settings.json").read_text()) == {"format": 1, "fixed": {"seed": 0}}
    record = {"n_samples": 50, "n_targets": 4, "error_rate": 0.25, "mean_time_to_target": 12.0,
              "mean_residual_distance": 0.1}
    assert store.write("k", {"epsilon": 0.1}, 0, [record], 1.5) == [record]
    with pytest.raises(InvalidInputError, match=r"seed \(0 there, 1 here\)"):
        PointStore(tmp_path, {"seed": 1}).claim()
    assert plain({"a": (1, 2)}) == {"a": [1, 2]}


ONE_POINT = ["sweep", "--param", "direction_weight=2", "--runs", "1", "--targets", "4", "--sizes", "50,100",
             "--workers", "1"]


@pytest.fixture(scope="module")
def one_point(tmp_path_factory):
    """A finished sweep of one point: its folder and ``sweep.csv``."""
    out = tmp_path_factory.mktemp("one") / "s"
    assert main([*ONE_POINT, "--out", str(out)]) == 0
    return out, (out / "sweep.csv").read_text()


def _copy(one_point, tmp_path):
    """A copy of the one-point sweep's folder, and the name of its point file."""
    out = tmp_path / "s"
    shutil.copytree(one_point[0], out, symlinks=True)
    name = next(p.name for p in (out / "points").iterdir() if p.name != "settings.json")
    return out, out / "points" / name


@contextlib.contextmanager
def _within(seconds):
    """Fail instead of hanging (or eating memory) for more than ``seconds`` (where there are alarms)."""
    if not hasattr(signal, "SIGALRM"):
        yield
        return

    def expired(signum, frame):
        raise AssertionError(f"the sweep did not end within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _set_record(field, value):
    def edit(data):
        data["records"][0][field] = value
        return json.dumps(data)
    return edit


@pytest.mark.parametrize("edit, why", [
    (_set_record("error_rate", -7), "error_rate of the record of N=50 must be a number from 0 to 1, got -7"),
    (_set_record("error_rate", float("nan")), "error_rate of the record of N=50 must be a number from 0 to 1, got NaN"),
    (_set_record("error_rate", float("inf")), "must be a number from 0 to 1, got Infinity"),
    (_set_record("error_rate", None), "error_rate of the record of N=50 must be a number from 0 to 1, got null"),
    (_set_record("error_rate", "0.5"), 'error_rate of the record of N=50 must be a number from 0 to 1, got "0.5"'),
    (_set_record("error_rate", True), "must be a number from 0 to 1, got true"),
    (_set_record("error_rate", 10 ** 400), "must be a number from 0 to 1, got 1000000"),
    (_set_record("error_rate", 0.3), "error_rate of the record of N=50 must be a share of its 4 targets, got 0.3"),
    (_set_record("mean_residual_distance", -1.0), "mean_residual_distance of the record of N=50 must be null or a "
                                                  "number >= 0, got -1.0"),
    (_set_record("mean_time_to_target", 1e9), "mean_time_to_target of the record of N=50 must be null or a number "
                                              "from 0 to 400"),
    (_set_record("n_targets", 5), "n_targets of the record of N=50 must be 4, got 5"),
    (lambda data: json.dumps({**data, "run": "0"}), 'run must be 0, got "0"'),
    (lambda data: json.dumps({**data, "records": data["records"][:1]}), "records must be a list of 2 (one per size N)"),
    (lambda data: "[" * 100_000, "not JSON asmm wrote: nested too deeply"),
    (lambda data: " " * (MAX_STATE_BYTES + 1), "must be a regular file of at most 1,048,576 bytes"),
    (lambda data: "\udcff", "not JSON"),
])
def test_a_point_file_with_a_bad_value_is_computed_again(one_point, tmp_path, capsys, caplog, edit, why):
    out, point = _copy(one_point, tmp_path)
    written = point.read_text()
    point.write_bytes(edit(json.loads(written)).encode("utf-8", "surrogateescape"))
    capsys.readouterr()
    with caplog.at_level(logging.WARNING, logger="asmm.experiments.sweep_points"), _within(60):
        assert main([*ONE_POINT, "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert f"points/{point.name} did not hold its point: computed again" in captured.err
    assert "1 points: 1 computed, 0 already in" in captured.out and "Traceback" not in captured.err
    assert why in caplog.text and "computed again" in caplog.text
    assert why in json.loads((out / "sweep.json").read_text())["damaged_points_why"][point.name]
    assert (out / "sweep.csv").read_text() == one_point[1]  # the point computed again: valid values only
    assert json.loads(point.read_text())["records"] == json.loads(written)["records"]  # written again
    rows = _rows(out / "sweep.csv")
    assert all(0.0 <= float(r[rows[0].index("error_rate")]) <= 1.0 for r in rows[1:])


def _put(path, kind):
    path.unlink()
    if kind == "fifo":
        os.mkfifo(path)
    else:
        os.symlink({"zero": "/dev/zero", "dangling": str(path) + ".nowhere"}[kind], path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs and /dev/zero are POSIX")
@pytest.mark.parametrize("kind, got", [("fifo", "got a FIFO"), ("zero", "got a symbolic link"),
                                       ("dangling", "got a symbolic link")])
@pytest.mark.parametrize("which", ["point", "settings.json"])
def test_a_fifo_or_a_link_among_the_state_files_is_refused_within_seconds(one_point, tmp_path, capsys, kind, got, which):
    out, point = _copy(one_point, tmp_path)
    path = point if which == "point" else out / "points" / "settings.json"
    _put(path, kind)
    capsys.readouterr()
    started = time.monotonic()
    with _within(20):
        assert main([*ONE_POINT, "--out", str(out)]) == 2
    assert time.monotonic() - started < 10
    err = capsys.readouterr().err
    expected = ("out (--out) must hold only the point files asmm wrote in points/" if which == "point" else
                "out (--out) has a settings.json that cannot be read in")
    assert expected in err and "Traceback" not in err
    assert f"must be a regular file of at most 1,048,576 bytes (a symbolic link is not followed), {got}" in err
    assert "Traceback" not in err
    assert os.path.lexists(path) and path.is_symlink() == (kind != "fifo")  # neither read nor replaced


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs and /dev/zero are POSIX")
def test_a_fifo_or_a_link_of_another_name_in_points_is_left_alone(one_point, tmp_path, capsys):
    out, _point = _copy(one_point, tmp_path)
    os.mkfifo(out / "points" / "other.json")
    os.symlink("/dev/zero", out / "points" / "zero.json")
    capsys.readouterr()
    with _within(60):
        assert main([*ONE_POINT, "--out", str(out)]) == 0
    assert "1 points: 0 computed, 1 already in" in capsys.readouterr().out
    assert (out / "sweep.csv").read_text() == one_point[1]


@pytest.mark.parametrize("text, why", [
    ("[" * 100_000, "nested too deeply"),
    (" " * (MAX_STATE_BYTES + 1), "of more than 1,048,576 bytes"),
    ('{"format": 1, "fixed": []}', "expected the fixed settings of a sweep in format 1"),
    ("{", "not JSON"),
])
def test_an_unreadable_settings_file_is_refused(one_point, tmp_path, capsys, text, why):
    out, _point = _copy(one_point, tmp_path)
    (out / "points" / "settings.json").write_text(text)
    capsys.readouterr()
    assert main([*ONE_POINT, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "out (--out) has a settings.json that cannot be read in" in err and why in err and "Traceback" not in err
