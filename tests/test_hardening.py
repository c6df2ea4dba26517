"""Hostile and careless inputs: each refused with exit 2 (or ModelFileError) and a clear message, in bounded
time and memory, with nothing clobbered and nothing left behind (docs/reliability.md)."""

import io
import json
import os
import re
import signal
import stat
import struct
import subprocess
import sys
import time
import zipfile
import zlib

import numpy as np
import pytest

from asmm import InvalidInputError, ModelFileError, human_arm
from asmm.cli import main
from asmm.control import ASMMMap, LearningSettings, learn_asmm_map
from asmm.control.learned_map import _digest
from asmm.fileio import MANIFEST, TMP_MARK, atomic_write, exchange, fresh_folder


def run(argv, capsys):
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own errors
        status = exc.code
    return status, capsys.readouterr().err


@pytest.fixture(scope="module")
def small_map():
    return learn_asmm_map(human_arm(), LearningSettings(n_samples=100), rng=0)


@pytest.fixture
def map_file(tmp_path, small_map):
    return small_map.save(tmp_path / "m.npz")


# ---------------------------------------------------------------------- command line
@pytest.mark.parametrize(
    "argv, message",
    [
        (["learn", "--samples", "100", "--out", "h.npz", "--height", "1e-10"], "height (--height) must be between 0.5 and 2.75 m"),
        (["learn", "--samples", "100", "--out", "h.npz", "--height", "1e308"], "height (--height) must be between"),
        (["reach", "--gsmm", "--target", "0.3", "0.3", "0.8", "--height", "1e300"], "height (--height) must be between"),
        (["reach", "--gsmm", "--target", "0.3", "0.3", "0.8", "--max-steps", "99999999999"],
         "max_steps (--max-steps) must be <= 100,000"),
        (["reproduce", "--out", "d", "--workers", "2147483648"], "workers (--workers) must be <= 256"),
        (["reproduce", "--out", "d", "--workers", "100000000"], "workers (--workers) must be <= 256"),
        (["learn", "--samples", "100000000", "--out", "h.npz"], "n_samples (--samples) must be <= 2,000,000"),
        (["learn", "--samples", "300000", "--out", "h.npz"], "pass --yes to run it anyway"),
        (["reproduce", "--sizes", "99999999999999", "--out", "d"], "sizes (--sizes) must be <= 2,000,000"),
        (["reproduce", "--sizes", "1000,300000", "--out", "d"], "pass --yes"),
        (["demo", "--fps", "100000"], "fps (--fps) must be <= 120"),
        (["reach", "--model", ".", "--target", "0.3", "0.3", "0.8"], "is a directory, not a map file"),
        (["reach", "--model", "/dev/null", "--target", "0.3", "0.3", "0.8"], "is not a regular file"),
        (["learn", "--samples", "100", "--out", "/proc/nowhere/h.npz"], "--out must be in an existing directory"),
        (["learn", "--samples", "100", "--out", "/dev/null"], "--out must be a regular file or a new name, got a character device"),
    ],
)
def test_limits_and_unclear_cases_exit_2_before_any_work(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    started = time.perf_counter()
    status, err = run(argv, capsys)
    assert status == 2 and message in err, err
    assert "Traceback" not in err
    assert time.perf_counter() - started < 10
    assert not [p for p in tmp_path.iterdir() if p.name != "d"]  # nothing written


def test_a_text_file_as_model_is_not_a_zip(tmp_path, capsys):
    text = tmp_path / "t.npz"
    text.write_text("hello")
    status, err = run(["reach", "--model", str(text), "--target", "0.3", "0.3", "0.8"], capsys)
    assert status == 2 and "not a readable .npz (zip) archive" in err and "allow_pickle" not in err


def test_workers_above_the_cores_are_warned_about(capsys, tmp_path, monkeypatch):
    import asmm.experiments as experiments
    from asmm import parallel

    monkeypatch.setattr(experiments, "reproduce", lambda settings, out, workers, **kw: [])
    monkeypatch.setattr(parallel, "core_count", lambda: 2)
    status, err = run(["reproduce", "--quick", "--workers", "8", "--out", str(tmp_path / "r")], capsys)
    assert status == 0 and "more than the 2 cores" in err


def test_the_workers_are_at_most_the_tasks():
    from asmm.experiments import QUICK, ReproduceSettings
    from asmm.experiments.protocol import useful_workers

    assert useful_workers(ReproduceSettings(**QUICK)) == 13


# ---------------------------------------------------------------------- writes
def test_out_refuses_a_fifo_a_symlink_and_an_input(tmp_path, capsys, map_file):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "target.csv")
    reach = ["reach", "--model", str(map_file), "--target", "0.3", "0.3", "0.8", "--out"]
    for out, message in ((fifo, "got a FIFO"), (link, "must not be a symbolic link"), (map_file, "which is --model")):
        before = map_file.read_bytes()
        status, err = run([*reach, str(out)], capsys)
        assert status == 2 and message in err, err
        assert map_file.read_bytes() == before
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and link.is_symlink() and not (tmp_path / "target.csv").exists()


def test_stale_temporary_files_are_removed_by_the_next_write(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".m.npz{TMP_MARK}{dead.pid}-abc.tmp"
    stale.write_text("left by a killed run")
    mine = tmp_path / f".m.npz{TMP_MARK}{os.getpid()}-abc.tmp"  # a live process's: kept
    mine.write_text("in progress")
    with atomic_write(tmp_path / "m.npz") as handle:
        handle.write("x")
    assert not stale.exists() and mine.exists()


def test_a_killed_save_leaves_nothing_after_the_next_run(tmp_path):
    code = ("import time, asmm.fileio as f\n"
            f"with f.atomic_write({str(tmp_path / 'out.txt')!r}) as h:\n"
            "    h.write('x'); h.flush(); print('ready', flush=True); time.sleep(60)\n")
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "ready"
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert [p.name for p in tmp_path.iterdir() if TMP_MARK in p.name]  # left behind by the kill
    with atomic_write(tmp_path / "out.txt") as handle:
        handle.write("y")
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def _names(folder):
    """The files of an output folder, its manifest aside."""
    return sorted(p.name for p in folder.iterdir() if p.name != MANIFEST)


def _owned(name):
    return name.endswith(".txt")


def test_an_output_folder_is_swapped_in_whole(tmp_path):
    out = tmp_path / "out"
    with fresh_folder(out, _owned) as work:
        (work / "a.txt").write_text("1")
        (work / "b.txt").write_text("1")
    with pytest.raises(RuntimeError):
        with fresh_folder(out, _owned) as work:
            (work / "a.txt").write_text("2")
            raise RuntimeError("killed midway")
    assert _names(out) == ["a.txt", "b.txt"] and (out / "a.txt").read_text() == "1"
    with fresh_folder(out, _owned) as work:
        (work / "a.txt").write_text("3")
    assert _names(out) == ["a.txt"]  # b.txt was the earlier run's
    (out / "notes.md").write_text("the user's")
    with fresh_folder(out, _owned) as work:
        (work / "c.txt").write_text("4")
    assert _names(out) == ["c.txt", "notes.md"]
    listed = json.loads((out / MANIFEST).read_text())["files"]
    assert list(listed) == ["c.txt"] and listed["c.txt"][0]["bytes"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_the_swap_exchanges_the_folders_at_once(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "x").write_text("a")
    if not exchange(a, b):
        pytest.skip("this system has no renameat2(RENAME_EXCHANGE): the swap falls back to two renames")
    assert (b / "x").read_text() == "a" and not list(a.iterdir())
    out = tmp_path / "out"
    with fresh_folder(out, _owned) as work:
        (work / "a.txt").write_text("0")
    watcher = subprocess.Popen([sys.executable, "-c", (
        "import os, sys, time\n"
        f"out, stop = {str(out)!r}, {str(tmp_path / 'stop')!r}\n"
        "print('ready', flush=True)\n"
        "looks = missing = 0\n"
        "while not os.path.exists(stop):\n"
        "    looks += 1\n"
        "    missing += not os.path.isdir(out)\n"
        "print(looks, missing, flush=True)\n")], stdout=subprocess.PIPE, text=True)
    assert watcher.stdout.readline().strip() == "ready"
    for i in range(300):
        with fresh_folder(out, _owned) as work:
            (work / "a.txt").write_text(str(i))
    (tmp_path / "stop").touch()
    looks, missing = (int(v) for v in watcher.stdout.readline().split())
    watcher.wait()
    assert looks > 100 and missing == 0, (looks, missing)
    assert (out / "a.txt").read_text() == "299"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b", "out", "stop"]  # every earlier folder removed


def test_the_swap_falls_back_to_two_renames(tmp_path, monkeypatch):
    from asmm import fileio

    monkeypatch.setattr(fileio, "_renameat2", lambda: None)
    out = tmp_path / "out"
    for i in range(3):
        with fresh_folder(out, _owned) as work:
            (work / f"{i}.txt").write_text(str(i))
    assert _names(out) == ["2.txt"] and [p.name for p in tmp_path.iterdir()] == ["out"]


def test_a_file_of_the_user_under_an_output_name_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.md").write_text("the user's")
    (out / "a.txt").write_text("the user's too")  # never written by asmm: no manifest lists it
    with pytest.raises(InvalidInputError, match="holds 'a.txt', which asmm writes but did not write there"), \
            fresh_folder(out, _owned):
        raise AssertionError("the work must not start")
    (out / "a.txt").unlink()
    with fresh_folder(out, _owned) as work:
        (work / "a.txt").write_text("asmm's")
    (out / "a.txt").write_text("edited by the user")
    with pytest.raises(InvalidInputError, match="'a.txt'.*it was changed since asmm wrote it"), \
            fresh_folder(out, _owned):
        raise AssertionError("the work must not start")
    (out / "a.txt").unlink()
    (out / "summary.md").write_text("the user's summary")
    started = time.perf_counter()
    status, err = run(["demo", "--gsmm", "--out", str(out)], capsys)
    assert status == 2 and "--out" in err and "holds 'summary.md'" in err and "move it away" in err, err
    assert time.perf_counter() - started < 10
    assert (out / "summary.md").read_text() == "the user's summary" and _names(out) == ["notes.md", "summary.md"]


def test_a_folder_of_an_earlier_version_without_manifest_is_replaced_whole(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    for name in ("a.txt", "b.txt"):  # an earlier version's outputs, listed nowhere
        (out / name).write_text("old")
    with fresh_folder(out, _owned) as work:
        (work / "a.txt").write_text("new")
    assert _names(out) == ["a.txt"] and (out / "a.txt").read_text() == "new"


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")  # the test kills a forked parent (POSIX only)
def test_protocol_workers_end_with_a_killed_parent(tmp_path):
    code = ("import os, time, concurrent.futures as cf\n"
            "from asmm.parallel import watch_parent\n"
            "pool = cf.ProcessPoolExecutor(2, initializer=watch_parent, initargs=(os.getpid(),))\n"
            "fs = [pool.submit(time.sleep, 60) for _ in range(2)]\n"
            "time.sleep(1.0)\n"
            "print(' '.join(str(p) for p in pool._processes), flush=True)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    pids = [int(p) for p in parent.stdout.readline().split()]
    assert len(pids) == 2
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    _assert_end(pids)


def _assert_end(pids, seconds=5):
    """Wait up to ``seconds`` for the processes ``pids`` to end; assert they have."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(_running(p) for p in pids):
        time.sleep(0.1)
    assert not any(_running(p) for p in pids)


def _running(pid):
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_sigterm_stops_reproduce_and_its_workers(tmp_path):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    child = subprocess.Popen([sys.executable, "-m", "asmm.cli", "reproduce", "--runs", "2", "--targets", "40",
                              "--sizes", "3000,6000", "--workers", "2", "--out", str(tmp_path / "r")],
                             stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 20
    kids = []
    while time.monotonic() < deadline and len(kids) < 2:
        kids = _children(child.pid)
        time.sleep(0.2)
    assert len(kids) >= 2
    child.send_signal(signal.SIGTERM)
    assert child.wait(timeout=10) == 143
    assert "terminated" in child.stderr.read()
    _assert_end(kids)
    assert not (tmp_path / "r").exists() and not list(tmp_path.iterdir())


def _children(pid):
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as handle:
                    if int(handle.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(entry))
            except (OSError, IndexError, ValueError):
                pass
    return out


# ---------------------------------------------------------------------- model files
def _members(path):
    with zipfile.ZipFile(path) as archive:
        return {info.filename: archive.read(info) for info in archive.infolist()}


def _write_members(path, members, compression=zipfile.ZIP_DEFLATED):
    with zipfile.ZipFile(path, "w", compression) as archive:
        for name, data in members.items():
            archive.writestr(name, data)


def _npy(array):
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.asarray(array), allow_pickle=False)
    return buffer.getvalue()


def _craft(path, change_arrays=None, change_meta=None):
    """Rewrite a map file with some arrays or metadata changed and its checksum made again."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays.pop("metadata")[()]))
    if change_arrays:
        change_arrays(arrays)
    if change_meta:
        change_meta(meta)
    try:
        meta["sha256"] = _digest({k: np.asarray(v, dtype=float) for k, v in arrays.items()}, meta)
    except (TypeError, ValueError):
        pass
    members = {f"{k}.npy": _npy(v) for k, v in arrays.items()}
    members["metadata.npy"] = _npy(np.array(json.dumps(meta)))
    _write_members(path, members)


@pytest.mark.parametrize(
    "change_meta, message",
    [
        (lambda m: m["settings"].update(n_neighbors=0), "n_neighbors must be >= 1"),
        (lambda m: m["settings"].update(n_neighbors=-3), "n_neighbors must be >= 1"),
        (lambda m: m["settings"].update(n_neighbors=4.5), "n_neighbors must be an integer"),
        (lambda m: m["settings"].update(n_neighbors="forty"), "n_neighbors must be an integer"),
        (lambda m: m["settings"].update(n_neighbors=10 ** 12), "n_samples must be >= n_neighbors"),
        (lambda m: m["settings"].update(n_neighbors=500, n_samples=1000), "at least n_neighbors=500 samples"),
        (lambda m: m["settings"].update(bandwidth=0), "bandwidth must be > 0"),
        (lambda m: m["settings"].update(bandwidth=float("nan")), "bandwidth must be finite"),
        (lambda m: m["settings"].update(bandwidth="x"), "bandwidth must be a real number"),
        (lambda m: m["settings"].update(joint_weight=-1), "joint_weight must be >= 0"),
        (lambda m: m.update(settings=[1]), "settings must be a dictionary"),
        (lambda m: m.update(settings=None), "settings must be a dictionary"),
        (lambda m: m.update(chain_name=""), "chain_name must be a name"),
        (lambda m: m.update(joint_names="abc"), "joint_names must be"),
        (lambda m: m.update(format_version=True), "format_version True"),
    ],
)
def test_edited_metadata_is_refused_even_with_a_new_checksum(map_file, change_meta, message):
    _craft(map_file, change_meta=change_meta)
    with pytest.raises(ModelFileError, match=message) as info:
        ASMMMap.load(map_file)
    assert str(map_file) in str(info.value)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda a: a["inputs"].__setitem__((0, 0), np.inf), "inputs must contain only finite numbers"),
        (lambda a: a["outputs"].__setitem__((0, 0), np.nan), "outputs must contain only finite numbers"),
        (lambda a: a.update(lower=a["lower"][:3]), "joint_names must be 3 strings"),
        (lambda a: a.update(upper=a["upper"][:3]), "upper must have shape"),
        (lambda a: a.update(inputs=a["inputs"][:5], outputs=a["outputs"][:5]), "at least n_neighbors=40 samples"),
        (lambda a: a.update(inputs=a["inputs"] > 0), "of dtype bool, expected float64"),
        (lambda a: a.update(lower=a["lower"].astype(np.int64)), "of dtype int64, expected float64"),
        (lambda a: a.update(outputs=a["outputs"].astype(np.float16)), "of dtype float16, expected float64"),
        (lambda a: a.update(upper=np.zeros(7, dtype="datetime64[s]")), "expected float64"),
    ],
)
def test_crafted_arrays_are_refused(map_file, change, message):
    _craft(map_file, change_arrays=change)
    with pytest.raises(ModelFileError, match=message):
        ASMMMap.load(map_file)


def _as_version_2(path, change=None):
    """Rewrite a map file as format 2 (a checksum of the arrays only), its metadata first changed by ``change``."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays.pop("metadata")[()]))
    meta["format_version"] = 2
    if change:
        change(meta)
    meta["sha256"] = _digest(arrays)
    _write_members(path, {**{f"{k}.npy": _npy(v) for k, v in arrays.items()}, "metadata.npy": _npy(np.array(json.dumps(meta)))})


def test_an_old_format_is_refused_unless_asked_for(map_file, capsys, tmp_path):
    _as_version_2(map_file, lambda m: m["settings"].update(bandwidth=3.0))  # an edit the old checksum cannot see
    with pytest.raises(ModelFileError, match="format version 2, whose checksum covers the arrays only") as info:
        ASMMMap.load(map_file)
    assert str(map_file) in str(info.value) and "asmm upgrade-map" in str(info.value)
    assert ASMMMap.load(map_file, allow_old=True).settings.bandwidth == 3.0  # read when asked
    reach = ["reach", "--model", str(map_file), "--target", "0.3", "0.3", "0.8"]
    status, err = run(reach, capsys)
    assert status == 2 and "format version 2" in err and "--allow-old-format" in err, err
    status, err = run([*reach, "--allow-old-format"], capsys)
    assert status in (0, 1) and "error" not in err, err
    new = tmp_path / "new.npz"
    assert main(["upgrade-map", str(map_file), "--out", str(new)]) == 0
    out = capsys.readouterr().out
    assert "(format version 2) holds:" in out and "'bandwidth': 3.0" not in out and "bandwidth=3.0" in out
    assert "chain 'right_arm'" in out and "100 samples" in out and f"wrote {new} (format version 3" in out
    upgraded = ASMMMap.load(new)  # format 3: its checksum covers the settings now
    np.testing.assert_array_equal(upgraded.inputs, ASMMMap.load(map_file, allow_old=True).inputs)
    status, err = run(["upgrade-map", str(map_file), "--out", str(map_file)], capsys)
    assert status == 2 and "which is the map file given" in err


def test_a_version_3_file_edited_into_version_2_is_refused(map_file):
    _craft(map_file, change_meta=lambda m: m.update(format_version=2))  # the checksum of a version 3 writer
    with pytest.raises(ModelFileError, match="format version 2"):
        ASMMMap.load(map_file)
    with pytest.raises(ModelFileError, match="was altered: its checksum does not match its arrays"):
        ASMMMap.load(map_file, allow_old=True)


def test_a_flipped_byte_is_a_model_file_error(map_file):
    data = bytearray(map_file.read_bytes())
    with zipfile.ZipFile(map_file) as archive:
        info = archive.getinfo("inputs.npy")
    data[info.header_offset + 30 + len(info.filename) + 200] ^= 0xFF
    map_file.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="damaged|altered"):
        ASMMMap.load(map_file)


def test_a_huge_declared_shape_is_refused_before_reading(map_file):
    members = _members(map_file)
    header = b"{'descr': '<f8', 'fortran_order': False, 'shape': (3000000000, 10), }"
    header += b" " * (118 - len(header)) + b"\n"
    members["inputs.npy"] = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header + b"\0" * 80
    _write_members(map_file, members)
    with pytest.raises(ModelFileError, match="header declares shape"):
        ASMMMap.load(map_file)


def test_an_encrypted_entry_is_refused(map_file):
    data = bytearray(map_file.read_bytes())
    with zipfile.ZipFile(map_file) as archive:
        info = archive.getinfo("lower.npy")
    data[info.header_offset + 6] |= 0x1  # the local header's flag
    for at in range(len(data) - 4):  # every central directory record of lower.npy
        if data[at:at + 4] == b"PK\x01\x02" and data[at + 46:at + 46 + 9] == b"lower.npy":
            data[at + 8] |= 0x1
    map_file.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="encrypted"):
        ASMMMap.load(map_file)


def test_a_zip_bomb_is_refused_at_once(map_file):
    members = _members(map_file)
    members["inputs.npy"] = _npy(np.zeros((4_000_000, 10)))  # 320 MB of zeros, a few hundred kB compressed
    _write_members(map_file, members)
    started = time.perf_counter()
    with pytest.raises(ModelFileError, match="zip bomb"):
        ASMMMap.load(map_file)
    assert time.perf_counter() - started < 2


def _write_zip(path, entries):
    """Write a zip archive of ``entries``: ``(name, method, crc32, uncompressed size, chunks of the stored data)``."""
    central = []
    with open(path, "wb") as out:
        for name, method, crc, usize, chunks in entries:
            offset, raw, size = out.tell(), name.encode(), sum(len(c) for c in chunks)
            fields = (method, 0, 0x21, crc, size, usize, len(raw))  # method, time, date (1980-01-01), sizes
            out.write(struct.pack("<4s2B4HL2L2H", b"PK\x03\x04", 20, 0, 0, *fields, 0) + raw)
            out.writelines(chunks)
            central.append(struct.pack("<4s4B4HL2L5H2L", b"PK\x01\x02", 20, 3, 20, 0, 0, *fields, 0, 0, 0, 0,
                                       0o644 << 16, offset) + raw)
        start = out.tell()
        out.write(b"".join(central))
        out.write(struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, len(central), len(central), out.tell() - start, start, 0))


def _zip_bomb(path, source, mebibytes=3070):
    """Write ``path``: the map file ``source`` with ``inputs.npy`` made of ``mebibytes`` MiB of zeros, deflated.

    The deflate stream is one compressed MiB of zeros written again and again (each ends with a
    full flush, so they are the same bytes): about 1 kB a MiB, the zeros never held in memory.
    ``mebibytes`` must be a multiple of 5, for whole rows of 10 float64.  Returns the uncompressed
    size of ``inputs.npy``.
    """
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": ((mebibytes << 20) // 80, 10)})
    header = header.getvalue()
    mib = bytes(1 << 20)
    packer = zlib.compressobj(9, zlib.DEFLATED, -15)
    head = packer.compress(header) + packer.flush(zlib.Z_FULL_FLUSH)
    block = packer.compress(mib) + packer.flush(zlib.Z_FULL_FLUSH)
    assert packer.compress(mib) + packer.flush(zlib.Z_FULL_FLUSH) == block
    crc = zlib.crc32(header)
    for _ in range(mebibytes):
        crc = zlib.crc32(mib, crc)
    size = len(header) + (mebibytes << 20)
    members = _members(source)
    entries = [(name, zipfile.ZIP_STORED, zlib.crc32(data), len(data), [data])
               for name, data in members.items() if name != "inputs.npy"]
    entries.append(("inputs.npy", zipfile.ZIP_DEFLATED, crc, size, [head, *[block] * mebibytes, packer.flush()]))
    _write_zip(path, entries)
    return sum(e[3] for e in entries)


def test_a_3_mb_zip_bomb_through_the_command_is_refused_in_bounded_time_and_memory(map_file, tmp_path):
    bomb = tmp_path / "bomb.npz"
    declared = _zip_bomb(bomb, map_file)
    assert 2.5e6 < bomb.stat().st_size < 3.5e6 and declared > 3.2e9  # 3 MB that decompress to 3.2 GB
    with zipfile.ZipFile(bomb) as archive, archive.open("inputs.npy") as handle:  # a well-formed archive
        assert np.lib.format.read_magic(handle) == (1, 0)
        assert np.lib.format.read_array_header_1_0(handle)[0] == (40239104, 10) and not any(handle.read(1 << 20))
    err = tmp_path / "err.txt"
    status, took, peak = _measured([sys.executable, "-m", "asmm.cli", "reach", "--model", str(bomb),
                                    "--target", "0.3", "0.2", "0.1"], err)
    message = err.read_text()
    assert status == 2, message
    assert f"asmm reach: error: model (--model) file {str(bomb)!r} declares {declared:,} bytes uncompressed" in message
    assert "a damaged file or a zip bomb" in message and "Traceback" not in message
    assert took < 10 and peak < 500e6, (took, peak)


def _measured(command, stderr_path):
    """Run ``command`` (its stderr into ``stderr_path``); its exit status, wall time [s] and peak memory [bytes].

    It is started by a small Python process that waits for it with ``os.wait4``: the peak resident
    memory of a process started straight from this one would count this one's (an exec keeps the
    high-water mark of the process it replaces).
    """
    code = ("import json, os, subprocess, sys, time\n"
            "started = time.perf_counter()\n"
            "with open(sys.argv[1], 'w') as err:\n"
            "    child = subprocess.Popen(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=err)\n"
            "    _, status, usage = os.wait4(child.pid, 0)\n"
            "print(json.dumps([os.waitstatus_to_exitcode(status), time.perf_counter() - started, usage.ru_maxrss]))\n")
    done = subprocess.run([sys.executable, "-S", "-c", code, str(stderr_path), *command], capture_output=True,
                          text=True, timeout=120, check=True)
    status, took, peak_kb = json.loads(done.stdout)
    return status, took, peak_kb * 1024  # ru_maxrss is in kB on Linux


# ---------------------------------------------------------------------- the cache and the chain of a map
def test_a_map_of_the_left_arm_is_refused_for_the_right_one(tmp_path, capsys):
    from asmm.character.cache import CacheRepairWarning, cached_map, map_cache_path
    from asmm.character.arm import arm_wrist_chain

    small = LearningSettings(n_samples=100, batch_size=64)
    right, left = arm_wrist_chain(human_arm()), arm_wrist_chain(human_arm(side="left"))
    cached_map(left, small, 0, tmp_path)
    map_cache_path(left, small, 0, tmp_path).replace(map_cache_path(right, small, 0, tmp_path))
    with pytest.warns(CacheRepairWarning, match="is not a map of 'right_arm_wrist'"):
        got, learned = cached_map(right, small, 0, tmp_path)
    assert learned and got.chain_name == "right_arm_wrist"
    left_map = learn_asmm_map(human_arm(side="left"), LearningSettings(n_samples=100), rng=0)
    path = left_map.save(tmp_path / "left.npz")
    status, err = run(["reach", "--model", str(path), "--target", "0.3", "0.3", "0.8"], capsys)
    assert status == 2 and "learned on 'left_arm', not on 'right_arm'" in err


# ---------------------------------------------------------------------- gesture files
@pytest.mark.parametrize("where", ["name", "gesture"])
def test_a_lone_surrogate_is_refused_with_its_place(tmp_path, capsys, where):
    name, gesture = ('"a\\ud800"', "wave") if where == "name" else ("ok", '"w\\udc00"')
    path = tmp_path / "g.yaml"
    path.write_text(f"name: {name}\ngestures:\n  - name: {gesture}\n    targets:\n      - {{hand: right, place: chest}}\n")
    status, err = run(["animate", str(path), "--out", str(tmp_path / "out")], capsys)
    assert status == 2 and "lone surrogate" in err
    assert ("line 1, column 7" if where == "name" else "line 3, column 11") in err
    assert not (tmp_path / "out").exists()


def test_a_large_legal_gesture_file_reads_in_seconds(tmp_path):
    from asmm.gestures import load_gesture_file

    lines = ["name: big", "gestures:"]
    lines += [f"- targets: [{{hand: right, place: chin, sync: s{i}}}, {{hand: left, place: chest}}]" for i in range(20000)]
    path = tmp_path / "big.yaml"
    path.write_text("\n".join(lines) + "\n")
    started = time.process_time()
    program, _ = load_gesture_file(path)
    assert len(program.gestures) == 20000
    assert time.process_time() - started < 30  # about 15 s of CPU before libyaml; 3 to 6 s on a loaded machine


# ---------------------------------------------------------------------- long renders
def test_a_long_render_is_refused_before_any_work_without_yes(tmp_path, capsys):
    lines = ["name: long", "gestures:"]
    lines += [f"  - {{name: g{i}, hold: 5, targets: [{{hand: right, place: chin}}]}}" for i in range(100)]
    path = tmp_path / "long.yaml"
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    started = time.perf_counter()
    status, err = run(["animate", str(path), "--gsmm", "--fps", "120", "--size", "4096x4096", "--out", str(out)], capsys)
    assert status == 2 and "would take at least" in err and "more than the 10 min" in err, err
    assert "--fps 120, --size 4096x4096" in err and "pass --yes to render it anyway" in err
    assert "frames of 4096x4096 px" in err and " GB of files" in err
    assert time.perf_counter() - started < 10  # refused from the gestures' holds, before the motion is played
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["long.yaml"]


def test_a_long_render_is_refused_once_the_motion_is_known(tmp_path, capsys, monkeypatch):
    from asmm import estimates
    from asmm.cli import support

    path = tmp_path / "one.yaml"
    path.write_text("name: one\ngestures:\n  - {name: reach, targets: [{hand: right, place: chest right near}]}\n")
    out = tmp_path / "out"
    tiny = ["animate", str(path), "--gsmm", "--size", "64x96", "--fps", "5", "--no-gif", "--out", str(out)]
    monkeypatch.setattr(estimates, "RENDER_CONFIRM", 1e-3)  # any render takes longer than that
    monkeypatch.setattr(support, "check_render", lambda program, args: None)  # past the check before the work
    status, err = run(tiny, capsys)
    assert status == 2 and "would take about" in err and "pass --yes" in err, err
    frames = re.search(r"\(([0-9]+) frames of 64x96 px: ([0-9.]+) s of motion at 5 frames/s\)", err)
    seconds = float(frames.group(2)) if frames else 0.0  # printed to 0.1 s
    assert frames and int(frames.group(1)) - 1 in {int((seconds + d) * 5 + 1e-9) for d in (-0.05, 0.0, 0.05)} and int(frames.group(1)) > 2, err  # the motion's
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["one.yaml"]  # nothing left
    monkeypatch.setattr(estimates, "RENDER_NOTICE", 1e-3)
    status, err = run([*tiny, "--yes"], capsys)
    assert status == 0 and "asmm animate: rendering about" in err and f"{frames.group(1)} frames of 64x96 px" in err, err
    assert (out / "motion.mp4").is_file()


def test_a_gif_larger_than_half_the_memory_is_refused_even_with_yes(tmp_path, capsys, monkeypatch):
    from asmm import estimates

    monkeypatch.setattr(estimates, "machine_memory", lambda: 2_000_000)  # a machine of 2 MB
    out = tmp_path / "out"
    status, err = run(["demo", "--gsmm", "--size", "512x512", "--yes", "--out", str(out)], capsys)
    assert status == 2 and "the GIF would keep" in err and "even with --yes; pass --no-gif" in err, err
    assert not out.exists()


def test_the_render_estimate_and_the_bounds_of_a_program():
    from asmm.animation import demo_program, duration_bounds
    from asmm.estimates import render_estimate
    from asmm.gestures.scheduler import Scheduler
    from asmm.character.body import Character

    character = Character()
    program = demo_program(character)
    low, high = duration_bounds(program)
    motion = Scheduler(character).run(program)
    assert low <= motion.duration <= high
    estimate = render_estimate(motion.duration, 25, (540, 720), gif=True, stills=9)
    assert estimate.frames == int(motion.duration * 25 + 1e-9) + 1 and 3 < estimate.seconds < 30  # measured: 9 s here
    gif_frames = int(motion.duration * 12.5 + 1e-9) + 1  # the GIF at half the rate and size
    assert 1e6 < estimate.bytes < 20e6 and estimate.memory == gif_frames * 270 * 360
    big = render_estimate(600, 120, (4096, 4096))
    assert big.seconds > 3600 * 10 and "h " in big.describe()
    with pytest.raises(InvalidInputError, match="duration must be a finite number"):
        render_estimate(float("nan"))


# ---------------------------------------------------------------------- a demo killed midway
def _descendants(pid):
    found, todo = [], [pid]
    while todo:
        kids = _children(todo.pop())
        found += kids
        todo += kids
    return found


def test_a_demo_killed_midway_leaves_the_previous_run_as_it_was(tmp_path):
    out = tmp_path / "demo"
    env = {**os.environ, "ASMM_CACHE_DIR": str(tmp_path / "cache")}  # the maps learned by the first run, then reused
    command = [sys.executable, "-m", "asmm.cli", "demo", "--size", "64x96", "--fps", "10", "--out", str(out)]
    first = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120, check=False)
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert {"motion.mp4", "motion.gif", "summary.md", MANIFEST} <= set(before)
    child = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    working = []
    while time.monotonic() < deadline and not working:  # until its fresh folder holds a file: the work is under way
        working = [p for p in tmp_path.iterdir() if TMP_MARK in p.name and p.is_dir() and any(p.iterdir())]
        time.sleep(0.05)
    assert working and child.poll() is None
    helpers = _descendants(child.pid)  # the frame workers and ffmpeg, if they have started
    child.send_signal(signal.SIGKILL)
    child.wait()
    _assert_end(helpers, 10)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # the previous run's files, byte for byte
    assert [p.name for p in tmp_path.iterdir() if TMP_MARK in p.name]  # what the kill left behind
    again = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120, check=False)
    assert again.returncode == 0, again.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "demo"]  # the stale folder removed
    assert sorted(p.name for p in out.iterdir()) == sorted(before)
    assert not [p for p in out.iterdir() if TMP_MARK in p.name]
