"""Fuzzing of the command line, gesture files and model files: exit 2 (or a ModelFileError/GestureFileError)
or success, never a traceback.  Bounded to about a minute in all (docs/reliability.md)."""

import io
import json
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from asmm import ModelFileError, human_arm
from asmm.errors import GestureFileError
from asmm.cli import main
from asmm.control import ASMMMap, LearningSettings, learn_asmm_map
from asmm.control.learned_map import _digest
from asmm.gestures import parse_gesture_text

def fuzz(max_examples: int):
    """Hypothesis settings of a bounded, reproducible fuzz test."""
    return settings(max_examples=max_examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

NUMBERS = st.one_of(
    st.floats(0.2, 2.0).map(lambda v: f"{v:.3f}"),  # plausible values, so that some commands run through
    st.sampled_from(["0", "-1", "1e-10", "1e308", "1e300", "nan", "inf", "-inf", "2147483648", "99999999999",
                     "1.75", "0.3", "5%", "200%", "x", "", "1,2", "0x10", "1_0"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10 ** 12, max_value=10 ** 12).map(str),
)


STATUSES = []  # of the commands run, to see that the fuzz does not only meet refusals


def _status(argv, capsys):
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own refusals
        status = exc.code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return status, err


@fuzz(30)
@given(height=st.one_of(st.just("1.75"), st.just("1.6"), NUMBERS), tolerance=st.one_of(st.just("0.05"), st.just("5%"), NUMBERS),
       steps=st.one_of(st.just("50"), st.just("20"), NUMBERS),
       target=st.one_of(st.just(["0.3", "0.3", "0.8"]), st.just(["0.2", "0.4", "1.1"]),
                        st.lists(NUMBERS, min_size=3, max_size=3)),
       start=st.one_of(st.none(), st.lists(NUMBERS, min_size=1, max_size=8)))
def test_reach_options(height, tolerance, steps, target, start, capsys, tmp_path):
    argv = ["reach", "--gsmm", "--target", *target, "--height", height, "--tolerance", tolerance]
    # long reaches are legitimate but slow: the fuzz keeps them short
    argv += ["--max-steps", steps if not steps.lstrip("-").isdigit() or int(steps) < 1 or int(steps) > 10 ** 5 else "50"]
    if start is not None:
        argv += ["--start", *start]
    status, err = _status([a if not a.startswith("-") or a[2:3].isalpha() else f" {a}" for a in argv], capsys)
    assert status in (0, 1, 2), err
    assert status != 2 or "error" in err
    STATUSES.append(status)


@fuzz(20)
@given(samples=st.one_of(st.integers(-5, 120).map(str), NUMBERS),
       neighbors=st.one_of(st.none(), st.none(), NUMBERS), epsilon=st.one_of(st.none(), st.none(), NUMBERS),
       height=st.one_of(st.none(), st.none(), NUMBERS))
def test_learn_options(samples, neighbors, epsilon, height, capsys, tmp_path):
    if samples.lstrip("-").isdigit() and int(samples) > 120:
        samples = "120"  # a big map is legitimate but slow
    argv = ["learn", "--samples", samples, "--out", str(tmp_path / "m.npz")]
    for option, value in (("--neighbors", neighbors), ("--epsilon", epsilon), ("--height", height)):
        if value is not None:
            argv += [option, f" {value}" if value.startswith("-") else value]
    status, err = _status(argv, capsys)
    assert status in (0, 2), err
    STATUSES.append(status)


@fuzz(40)
@given(fps=NUMBERS, size=st.one_of(st.sampled_from(["720x960", "0x0", "100000x2", "32x32", "x", "4096x4096"]),
                                   st.text(max_size=12)),
       workers=NUMBERS, sizes=st.one_of(NUMBERS, st.lists(st.integers(-3, 10 ** 15), min_size=1, max_size=4)
                                        .map(lambda v: ",".join(map(str, v)))))
def test_demo_and_reproduce_options(fps, size, workers, sizes, capsys, tmp_path, monkeypatch):
    import asmm.animation
    import asmm.cli.animation_commands
    import asmm.experiments

    ran = []
    monkeypatch.setattr(asmm.cli.animation_commands, "wrist_maps", lambda *a: ran.append("maps") or {})
    monkeypatch.setattr(asmm.animation, "animate", lambda *a, **k: ran.append("animate") or _Nothing())
    monkeypatch.setattr(asmm.experiments, "reproduce", lambda *a, **k: ran.append("reproduce") or [])
    quote = lambda v: f" {v}" if v.startswith("-") else v  # noqa: E731
    status, err = _status(["demo", "--fps", quote(fps), "--size", quote(size), "--out", str(tmp_path / "d")], capsys)
    assert status in (0, 2), err
    status, err = _status(["reproduce", "--quick", "--workers", quote(workers), "--sizes", quote(sizes),
                           "--out", str(tmp_path / "r")], capsys)
    assert status in (0, 2), err


class _Nothing:
    summary = {"gestures": [], "duration_s": 0.0}
    files = {}


# ---------------------------------------------------------------------- gesture files
FRAGMENTS = st.sampled_from([
    "name: x\n", "gestures:\n", "  - name: g\n", "    targets:\n", "      - {hand: right, place: chest}\n",
    "      - {hand: both, place: chin right near, palm: up, shape: flat, sync: s}\n", "    hold: 1e-1\n",
    "    hold: -3\n", "    duration: .nan\n", '"\\ud800"', "&a [*a, *a]\n", "!!python/object:os.system\n", "<<: *a\n",
    "[[[[[[[[", "}", "\t", "\x00", "\ufeff", "- ", ": ", "'", '"', "#", "\n", "  ", "1:30", "010", "~", "yes",
])


@fuzz(600)
@given(st.one_of(st.lists(FRAGMENTS, max_size=25).map("".join), st.text(max_size=200)))
def test_gesture_text(text):
    try:
        parse_gesture_text(text)
    except GestureFileError as exc:
        assert str(exc)


@fuzz(100)
@given(st.binary(max_size=300))
def test_gesture_bytes(data):
    try:
        parse_gesture_text(data)
    except GestureFileError:
        pass


# ---------------------------------------------------------------------- model files
@pytest.fixture(scope="module")
def map_bytes(tmp_path_factory):
    learned = learn_asmm_map(human_arm(), LearningSettings(n_samples=60, n_neighbors=5), rng=0)
    return learned.save(tmp_path_factory.mktemp("fuzz") / "m.npz").read_bytes()


@fuzz(300)
@given(edits=st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255)), min_size=1, max_size=4),
       cut=st.one_of(st.none(), st.floats(0, 1)))
def test_damaged_model_files(edits, cut, map_bytes, tmp_path):
    data = bytearray(map_bytes)
    for where, value in edits:
        data[min(int(where * len(data)), len(data) - 1)] = value
    if cut is not None:
        data = data[:int(cut * len(data))]
    path = tmp_path / "m.npz"
    path.write_bytes(bytes(data))
    try:
        ASMMMap.load(path)
    except ModelFileError as exc:
        assert str(path) in str(exc)


JSON_VALUES = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10 ** 13, 10 ** 13), st.floats(), st.text(max_size=8)),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=6,
)


@fuzz(300)
@given(field=st.sampled_from(["settings", "n_candidates", "chain_name", "joint_names", "chain_source", "format_version",
                              "n_neighbors", "bandwidth", "joint_weight", "joint_scale", "epsilon", "n_samples"]),
       value=JSON_VALUES)
def test_crafted_metadata_with_a_valid_checksum(field, value, map_bytes, tmp_path):
    with zipfile.ZipFile(io.BytesIO(map_bytes)) as archive:
        members = {i.filename: archive.read(i) for i in archive.infolist()}
    with np.load(io.BytesIO(map_bytes), allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != "metadata"}
        meta = json.loads(str(data["metadata"][()]))
    (meta["settings"] if field in meta["settings"] else meta)[field] = value
    meta["sha256"] = _digest(arrays, meta)
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.array(json.dumps(meta)), allow_pickle=False)
    members["metadata.npy"] = buffer.getvalue()
    path = tmp_path / "m.npz"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, blob in members.items():
            archive.writestr(name, blob)
    try:
        loaded = ASMMMap.load(path)
    except ModelFileError as exc:
        assert str(path) in str(exc)
    else:
        loaded.regressor()  # what loads is usable


def test_the_command_line_fuzz_also_ran_commands_through():
    """Run after the fuzz tests above (file order): some of the generated commands were legal and ran."""
    if not STATUSES:  # run alone (-k), the fuzz tests that fill STATUSES did not run: nothing to check
        pytest.skip("the command-line fuzz tests did not run in this session")
    assert 0 in STATUSES or 1 in STATUSES
