import pytest

from asmm import InvalidInputError
from asmm.fileio import atomic_write


def test_atomic_write_replaces_only_on_success(tmp_path):
    path = tmp_path / "f.txt"
    with atomic_write(path) as handle:
        handle.write("first")
    with pytest.raises(RuntimeError):
        with atomic_write(path) as handle:
            handle.write("second, unfinished")
            raise RuntimeError("interrupted")
    assert path.read_text() == "first"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


def test_atomic_write_needs_an_existing_folder(tmp_path):
    with pytest.raises(InvalidInputError, match="existing directory"):
        with atomic_write(tmp_path / "missing" / "f.bin", "wb"):
            pass


def test_an_exclusive_write_never_replaces_a_file(tmp_path):
    path = tmp_path / "settings.json"
    with atomic_write(path, exclusive=True) as handle:
        handle.write("first")
    with pytest.raises(FileExistsError), atomic_write(path, exclusive=True) as handle:
        handle.write("second")
    assert path.read_text() == "first" and [p.name for p in tmp_path.iterdir()] == ["settings.json"]


def test_the_stale_temporaries_of_a_whole_folder_go_in_one_scan(tmp_path):
    import os

    from asmm.fileio import TMP_MARK, remove_stale

    dead = tmp_path / f".a.json{TMP_MARK}999999999-x.tmp"  # no such process
    alive = tmp_path / f".b.json{TMP_MARK}{os.getpid()}-y.tmp"
    mine = tmp_path / "c.json"
    for path in (dead, alive, mine):
        path.write_text("x")
    assert remove_stale(tmp_path) == [dead]
    assert sorted(tmp_path.iterdir()) == sorted([alive, mine])


def test_a_failed_write_names_the_file(tmp_path, monkeypatch):
    import errno

    from asmm.fileio import atomic_write

    def full(fd):
        raise OSError(errno.EFBIG, "File too large")  # what a full disk or a size limit says, naming no file

    monkeypatch.setattr("os.fsync", full)
    target = tmp_path / "out.txt"
    with pytest.raises(OSError, match=r"\[Errno 27\] File too large \(writing '.*out\.txt'\)"):
        with atomic_write(target) as handle:
            handle.write("x")
    assert not target.exists() and list(tmp_path.iterdir()) == []  # and nothing half-written is left
