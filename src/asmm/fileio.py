"""Safe file output: every file asmm writes goes through :func:`atomic_write` (or :func:`atomic_path`),
and every output folder of several files through :func:`fresh_folder`.

The rules (see ``docs/reliability.md``):

* an output file is written to a temporary file beside it, named
  ``.<name>.asmm-tmp-<pid>-<random><suffix>``, and renamed to its name when complete, so no file
  with its final name is ever half-written;
* a temporary file (or folder) left by a process that is no longer running (killed with SIGKILL,
  say) is removed by the next write of the same output;
* an output file may only be a regular file or a new name: a folder, a device, a FIFO, a socket
  and a symbolic link are refused (a link is not followed: give the file it points to);
* a folder of outputs is written whole into a fresh temporary folder beside it and swapped in at
  the end (see :func:`fresh_folder`), so it never mixes the files of two runs.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import stat
import tempfile
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["atomic_write", "atomic_path", "publish", "check_output_file", "check_output_folder", "check_not_input",
           "remove_stale", "fresh_folder", "TMP_MARK"]

#: What every temporary name of asmm contains, followed by the pid of the process that made it.
TMP_MARK = ".asmm-tmp-"


def publish(tmp, path, exclusive: bool = False) -> None:
    """Give the finished temporary file ``tmp`` normal permissions and rename it to ``path`` (atomic).

    With ``exclusive``, ``path`` is made only if it does not exist yet (a hard link, then ``tmp``
    goes), else :class:`FileExistsError`: of two runs that publish at once, one wins.
    """
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # the permissions of a file opened normally, not mkstemp's 0600
    if exclusive:
        os.link(tmp, path)
        os.unlink(tmp)
    else:
        os.replace(tmp, path)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return pid > 0  # another user's process (or a pid out of range: not ours to judge)
    return True


def remove_stale(folder, name: str) -> list:
    """Remove the temporary files and folders of ``name`` in ``folder`` left by processes no longer running.

    Parameters
    ----------
    folder : path-like
    name : str
        The output's file name; its temporaries are ``.<name>.asmm-tmp-<pid>-*``.

    Returns
    -------
    list of Path
        What was removed.
    """
    folder = Path(folder)
    removed = []
    pattern = re.compile(re.escape(f".{name}{TMP_MARK}") + r"(\d+)-")
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        match = pattern.match(entry.name)
        if not match or _alive(int(match.group(1))):
            continue
        path = Path(entry.path)
        try:
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(path)
            else:
                path.unlink()
            removed.append(path)
        except OSError:
            pass  # another run removed it first, or it is not ours to remove
    return removed


def _kind(mode: int) -> str:
    for test, word in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory")):
        if test(mode):
            return word
    return "not a regular file"


def check_output_file(path, name: str = "output file") -> Path:
    """``path`` as a :class:`~pathlib.Path` if a file may be written there.

    It must be a new name or an existing regular file (not a symbolic link) in an existing,
    writable folder.

    Raises
    ------
    InvalidInputError
        Otherwise, saying what is there.
    """
    path = Path(path)
    if path.is_symlink():
        raise InvalidInputError(f"{name} must not be a symbolic link (it is not followed: give the file it points to, "
                                f"{os.readlink(path)!r}), got {str(path)!r}")
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise InvalidInputError(f"{name} {str(path)!r} cannot be examined: {exc.strerror}") from None
    if mode is not None and stat.S_ISDIR(mode):
        raise InvalidInputError(f"{name} must not be an existing directory, got {str(path)!r}")
    if mode is not None and not stat.S_ISREG(mode):
        raise InvalidInputError(f"{name} must be a regular file or a new name, got {_kind(mode)} {str(path)!r}")
    if not path.parent.is_dir():
        raise InvalidInputError(f"{name} must be in an existing directory, got {str(path)!r}")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{name} must be in a writable directory, got {str(path)!r} "
                                f"(no permission to write in {str(path.parent)!r})")
    return path


def check_output_folder(path, name: str = "output folder") -> Path:
    """``path`` as a :class:`~pathlib.Path` if a folder of outputs may be written there.

    It must be a new name or an existing folder (a symbolic link to a folder is followed), whose
    parent folder can be created and written.

    Raises
    ------
    InvalidInputError
        Otherwise.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        kind = "the file" if path.is_file() else _kind(os.stat(path).st_mode)
        raise InvalidInputError(f"{name} must be a directory or a new name, got {kind} {str(path)!r}")
    parent = path.resolve().parent if path.is_symlink() else path.parent
    probe = parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{name} must be in a writable directory, got {str(path)!r} "
                                f"(no permission to write in {str(probe)!r})")
    return path


def check_not_input(path, inputs: dict, name: str = "--out") -> None:
    """Refuse an output ``path`` that is one of the command's input files.

    Parameters
    ----------
    path : path-like
    inputs : dict of str to path-like or None
        The inputs, by the option that names them (``{"--model": "m.npz"}``).

    Raises
    ------
    InvalidInputError
        If ``path`` is the same file as an input.
    """
    for option, source in inputs.items():
        if source is None:
            continue
        try:
            same = os.path.samefile(path, source)
        except (OSError, ValueError):
            same = False
        if same or Path(os.path.abspath(path)) == Path(os.path.abspath(source)):
            raise InvalidInputError(f"{name} must not be an input of the same command, got {str(path)!r}, "
                                    f"which is {option}")


@contextlib.contextmanager
def atomic_path(path, suffix: str = ".tmp", exclusive: bool = False):
    """Yield a temporary file name beside ``path``; on success the file is renamed to ``path``.

    For writers that want a file name rather than a handle (ffmpeg, say).
    If the block raises, the temporary file is removed and an existing
    ``path`` is left as it was, so nothing is ever half-written.  Temporary files of
    ``path`` left by killed processes are removed first.  With ``exclusive``, an existing
    ``path`` is never replaced (see :func:`publish`).

    Raises
    ------
    InvalidInputError
        If ``path`` is a directory, a device, a FIFO, a socket or a symbolic link, or its folder
        does not exist or cannot be written (see :func:`check_output_file`).
    FileExistsError
        With ``exclusive``, if ``path`` exists when the file is complete.
    """
    path = check_output_file(path)
    remove_stale(path.parent, path.name)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}{TMP_MARK}{os.getpid()}-", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        publish(tmp, path, exclusive)
    finally:
        Path(tmp).unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", exclusive: bool = False):
    """Open a temporary file beside ``path``; on success rename it to ``path``.

    If the block raises, the temporary file is removed and an existing
    ``path`` is left as it was, so nothing is ever half-written.

    Parameters
    ----------
    path : path-like
        The file to write; its folder must exist.
    mode : {"w", "wb"}
        Text (UTF-8) or binary.
    exclusive : bool
        Write ``path`` only if it does not exist yet (see :func:`publish`).

    Raises
    ------
    InvalidInputError, FileExistsError
        As :func:`atomic_path`.
    """
    with atomic_path(path, exclusive=exclusive) as tmp:
        with open(tmp, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())


@contextlib.contextmanager
def fresh_folder(path, outputs, name: str = "output folder"):
    """Yield a fresh temporary folder to write a run's outputs in; on success it becomes ``path``.

    Parameters
    ----------
    path : path-like
        The output folder.
    outputs : callable
        ``outputs(file_name) -> bool``: whether a file name is one the command writes (of this run
        or an earlier one).

    Notes
    -----
    When ``path`` does not exist, or holds only files ``outputs`` accepts (an earlier run's), the
    new folder replaces it whole: the earlier files go, and a run stopped midway leaves ``path`` as
    it was.  When ``path`` also holds other files (the user's), those are kept: each new file is
    renamed into ``path`` (each rename is atomic) and the earlier run's files that this run did not
    write are removed.  If the block raises, the temporary folder is removed and ``path`` is left as
    it was.

    Raises
    ------
    InvalidInputError
        As :func:`check_output_folder`.
    """
    path = check_output_folder(path, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(path.parent, path.name)
    work = Path(tempfile.mkdtemp(prefix=f".{path.name}{TMP_MARK}{os.getpid()}-", dir=path.parent))
    try:
        yield work
        _swap_in(work, path, outputs)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _swap_in(work: Path, path: Path, outputs) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(work, 0o777 & ~umask)  # mkdtemp's folder is 0700
    if not path.exists():
        try:
            os.rename(work, path)
            return
        except OSError:
            pass  # another run made it meanwhile: replaced as below
    old = list(os.scandir(path))
    if all(outputs(e.name) and e.is_file(follow_symlinks=False) for e in old) and not path.is_symlink():
        aside = Path(tempfile.mkdtemp(prefix=f".{path.name}{TMP_MARK}{os.getpid()}-", dir=path.parent))
        try:
            os.rename(path, aside / "old")
            os.rename(work, path)
            return
        except OSError:
            if not path.exists() and (aside / "old").is_dir():
                os.rename(aside / "old", path)  # another run swapped first: this run's files go in one by one
            path.mkdir(exist_ok=True)
            old = list(os.scandir(path))
        finally:
            shutil.rmtree(aside, ignore_errors=True)
    new = {p.name for p in work.iterdir()}
    for name in sorted(new):
        os.replace(work / name, path / name)
    for entry in old:
        if entry.name not in new and outputs(entry.name) and entry.is_file(follow_symlinks=False):
            Path(entry.path).unlink(missing_ok=True)
