"""Safe file input and output: every file asmm writes goes through :func:`atomic_write` (or
:func:`atomic_path`), every output folder of several files through :func:`fresh_folder`, and every
file asmm reads back or is given to read (a sweep's state files, a URDF file) through
:func:`read_regular_file`.

The rules of output (see ``docs/reliability.md``):

* an output file is written to a temporary file beside it, named
  ``.<name>.asmm-tmp-<pid>-<random><suffix>``, and renamed to its name when complete, so no file
  with its final name is ever half-written;
* a temporary file (or folder) left by a process that is no longer running (killed with SIGKILL,
  say) is removed by the next write of the same output;
* an output file may only be a regular file or a new name: a folder, a device, a FIFO, a socket
  and a symbolic link are refused (a link is not followed: give the file it points to);
* a folder of outputs is written whole into a fresh temporary folder beside it and swapped in at
  the end (see :func:`fresh_folder`), so it never mixes the files of two runs; on Linux the swap is
  one atomic exchange of the two folders (``renameat2(RENAME_EXCHANGE)``);
* the folder keeps the list of the files asmm wrote in it (:data:`MANIFEST`, with their sizes and
  SHA-256), so that a file of yours whose name is one asmm writes is refused before any work
  instead of being replaced (see :func:`check_output_folder`).

The rule of input: a file is read only if it is a regular file of at most a given size, checked
before it is read (a FIFO, which would block, a device, a socket or a folder is refused unread, and
a symbolic link too unless the user named it, as a URDF file).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import functools
import hashlib
import json
import os
import re
import shutil
import stat
import sys
import tempfile
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["file_kind", "atomic_write", "atomic_path", "publish", "check_output_file", "check_output_folder", "check_not_input",
           "remove_stale", "fresh_folder", "exchange", "read_regular_file", "TMP_MARK", "MANIFEST"]

#: What every temporary name of asmm contains, followed by the pid of the process that made it.
TMP_MARK = ".asmm-tmp-"
#: The file of an output folder that lists the files asmm wrote there (name, size and SHA-256).
MANIFEST = ".asmm-outputs.json"
_MANIFEST_FORMAT = "asmm-outputs"
#: Longest manifest read [bytes]; a longer one is not asmm's.
_MAX_MANIFEST = 1 << 20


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


def remove_stale(folder, name: str | None = None) -> list:
    """Remove the temporary files and folders of ``name`` in ``folder`` left by processes no longer running.

    Parameters
    ----------
    folder : path-like
    name : str, optional
        The output's file name; its temporaries are ``.<name>.asmm-tmp-<pid>-*``.  None: of any name
        (one scan for a folder written file by file, see :func:`atomic_write`'s ``clean``).

    Returns
    -------
    list of Path
        What was removed.
    """
    folder = Path(folder)
    removed = []
    pattern = re.compile((r"\..+" if name is None else re.escape(f".{name}")) + re.escape(TMP_MARK) + r"(\d+)-")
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


def file_kind(mode: int) -> str:
    """What a file of ``stat`` mode ``mode`` is, for messages: ``"a FIFO"``, ``"a character device"``..."""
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
        raise InvalidInputError(f"{name} must be a regular file or a new name, got {file_kind(mode)} {str(path)!r}")
    if not path.parent.is_dir():
        raise InvalidInputError(f"{name} must be in an existing directory, got {str(path)!r}")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{name} must be in a writable directory, got {str(path)!r} "
                                f"(no permission to write in {str(path.parent)!r})")
    return path


def read_regular_file(path, limit: int, name: str = "file", follow_symlinks: bool = False) -> bytes:
    """The bytes of the regular file ``path``, of at most ``limit`` bytes, never following a symbolic link.

    For the state files asmm reads back (a sweep's points, say): a symbolic link (to
    ``/dev/zero``, say), a FIFO (which would block), a device or a socket is refused without
    being read, and a longer file before it is read (or after reading at most ``limit + 1`` bytes,
    if it grew meanwhile).  With ``follow_symlinks`` (an input the user names, a URDF file) a link
    to a regular file is read, one to anything else refused as that.

    Parameters
    ----------
    path : path-like
    limit : int
        Most bytes accepted.
    name : str
        How the file is named in messages.
    follow_symlinks : bool
        Read a symbolic link's target (if it is a regular file) instead of refusing the link.

    Returns
    -------
    bytes

    Raises
    ------
    FileNotFoundError
        If nothing is at ``path``.
    InvalidInputError
        ``"<name> must be a regular file of at most <limit> bytes, got <what came>"``.
    """
    path = Path(path)
    expected = f"{name} must be a regular file of at most {limit:,} bytes" + (
        "" if follow_symlinks else " (a symbolic link is not followed)")
    try:
        info = os.stat(path) if follow_symlinks else os.lstat(path)
        mode = info.st_mode
        if stat.S_ISLNK(mode):
            raise InvalidInputError(f"{expected}, got a symbolic link {str(path)!r}")
        if not stat.S_ISREG(mode):
            raise InvalidInputError(f"{expected}, got {file_kind(mode)} {str(path)!r}")
        if info.st_size > limit:
            raise InvalidInputError(f"{expected}, got {str(path)!r} of more than {limit:,} bytes ({info.st_size:,})")
        flags = os.O_RDONLY | (0 if follow_symlinks else getattr(os, "O_NOFOLLOW", 0)) | getattr(os, "O_NONBLOCK", 0) \
            | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
        with os.fdopen(os.open(path, flags), "rb") as handle:
            mode = os.fstat(handle.fileno()).st_mode
            if not stat.S_ISREG(mode):  # replaced between the lstat and the open
                raise InvalidInputError(f"{expected}, got {file_kind(mode)} {str(path)!r}")
            data = handle.read(limit + 1)
    except FileNotFoundError:
        raise
    except OSError as exc:  # a link put there meanwhile (ELOOP), no permission
        raise InvalidInputError(f"{expected}, got {str(path)!r}, which cannot be read: {exc.strerror}") from None
    if len(data) > limit:
        raise InvalidInputError(f"{expected}, got {str(path)!r} of more than {limit:,} bytes")
    return data


def check_output_folder(path, name: str = "output folder", outputs=None) -> Path:
    """``path`` as a :class:`~pathlib.Path` if a folder of outputs may be written there.

    It must be a new name or an existing folder, not a symbolic link (as for
    :func:`check_output_file`: give the folder it points to), whose parent folder can be created and written.

    Parameters
    ----------
    path : path-like
    name : str
        How the folder is named in messages (``"--out"``).
    outputs : callable, optional
        ``outputs(file_name) -> bool``: whether the command writes a file of that name (as for
        :func:`fresh_folder`).  When given, an existing folder must not hold a file of such a name
        that an earlier asmm run did not write (see :func:`fresh_folder`): it would be replaced.

    Raises
    ------
    InvalidInputError
        Otherwise, naming the file in the way.
    """
    path = Path(path)
    if path.is_symlink():
        raise InvalidInputError(f"{name} must not be a symbolic link (it is not followed: give the folder it points to, "
                                f"{os.readlink(path)!r}), got {str(path)!r}")
    if path.exists() and not path.is_dir():
        kind = "the file" if path.is_file() else file_kind(os.stat(path).st_mode)
        raise InvalidInputError(f"{name} must be a directory or a new name, got {kind} {str(path)!r}")
    probe = path.parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{name} must be in a writable directory, got {str(path)!r} "
                                f"(no permission to write in {str(probe)!r})")
    if outputs is not None and path.is_dir():
        _refuse_clashes(path, outputs, name)
    return path


def _sha256(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _manifest(folder: Path) -> dict | None:
    """What the manifest of ``folder`` lists: file name to a list of ``(bytes, sha256)``; None without a readable one."""
    try:
        with open(folder / MANIFEST, "rb") as handle:
            text = handle.read(_MAX_MANIFEST + 1)
        data = json.loads(text) if len(text) <= _MAX_MANIFEST else None
        files = data["files"] if isinstance(data, dict) and data.get("format") == _MANIFEST_FORMAT else None
        return {n: [(int(v["bytes"]), str(v["sha256"])) for v in versions] for n, versions in files.items()}
    except (OSError, ValueError, TypeError, KeyError, AttributeError, RecursionError):
        return None


def _write_manifest(path: Path, files: dict) -> None:
    """Write the manifest ``path`` listing ``files`` (name to a list of ``(bytes, sha256)``)."""
    data = {"format": _MANIFEST_FORMAT, "format_version": 1,
            "files": {n: [{"bytes": b, "sha256": h} for b, h in versions] for n, versions in sorted(files.items())}}
    with atomic_write(path) as handle:
        handle.write(json.dumps(data, indent=1) + "\n")


def _listing(folder: Path) -> dict:
    """Every regular file of ``folder`` (the manifest aside) with its size and SHA-256, as the manifest lists them."""
    return {e.name: [(e.stat().st_size, _sha256(e.path))] for e in os.scandir(folder)
            if e.name != MANIFEST and e.is_file(follow_symlinks=False)}


def _sort_out(folder: Path, outputs) -> tuple:
    """The entries of ``folder``: those an earlier asmm run wrote (name to ``(bytes, sha256)``), and the others.

    A file is asmm's when the manifest lists it with its present size and SHA-256 (the manifest
    itself is in neither part).  A folder without a readable manifest (written by an earlier
    version of asmm) is asmm's whole if every entry is a regular file of a name ``outputs``
    accepts, and holds nothing of asmm's otherwise.

    Returns
    -------
    mine : dict of str to (int, str)
    others : dict of str to str
        Each other entry with why it is not asmm's.
    """
    entries = list(os.scandir(folder))
    listed = _manifest(folder)
    mine, others = {}, {}
    if listed is None:
        legacy = all(outputs(e.name) and e.is_file(follow_symlinks=False) for e in entries)
        for e in entries:
            if legacy:
                mine[e.name] = (e.stat(follow_symlinks=False).st_size, _sha256(e.path))
            else:
                others[e.name] = (f"the folder also holds files that are not asmm's and no list of asmm's outputs "
                                  f"({MANIFEST}) that names it")
        return mine, others
    for e in entries:
        if e.name == MANIFEST:
            continue
        if not e.is_file(follow_symlinks=False):
            others[e.name] = "it is not a regular file"
            continue
        size = e.stat(follow_symlinks=False).st_size
        versions = listed.get(e.name)
        if not versions:
            others[e.name] = f"it is not in the folder's list of asmm's outputs ({MANIFEST})"
            continue
        digest = _sha256(e.path) if any(b == size for b, _ in versions) else None
        if digest is None or (size, digest) not in versions:
            others[e.name] = "it was changed since asmm wrote it"
            continue
        mine[e.name] = (size, digest)
    return mine, others


def _refuse_clashes(folder: Path, outputs, name: str, written=()) -> tuple:
    """Refuse a folder holding a file that is not asmm's under a name asmm writes; what :func:`_sort_out` found."""
    mine, others = _sort_out(folder, outputs)
    for entry, why in sorted(others.items()):
        if outputs(entry) or entry in written:
            raise InvalidInputError(
                f"{name} {str(folder)!r} holds {entry!r}, which asmm writes but did not write there ({why}): it would "
                f"be replaced; move it away or give another {name}")
    return mine, others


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
def atomic_path(path, suffix: str = ".tmp", exclusive: bool = False, clean: bool = True):
    """Yield a temporary file name beside ``path``; on success the file is renamed to ``path``.

    For writers that want a file name rather than a handle (ffmpeg, say).
    If the block raises, the temporary file is removed and an existing
    ``path`` is left as it was, so nothing is ever half-written.  Temporary files of
    ``path`` left by killed processes are removed first (unless ``clean`` is False: a writer of many
    files into one folder calls :func:`remove_stale` for the folder once instead of a scan per file).
    With ``exclusive``, an existing ``path`` is never replaced (see :func:`publish`).

    Raises
    ------
    InvalidInputError
        If ``path`` is a directory, a device, a FIFO, a socket or a symbolic link, or its folder
        does not exist or cannot be written (see :func:`check_output_file`).
    FileExistsError
        With ``exclusive``, if ``path`` exists when the file is complete.
    """
    path = check_output_file(path)
    if clean:
        remove_stale(path.parent, path.name)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}{TMP_MARK}{os.getpid()}-", suffix=suffix, dir=path.parent)
    except OSError as exc:
        raise _naming(exc, path) from None
    os.close(fd)
    try:
        yield tmp
        publish(tmp, path, exclusive)
    except OSError as exc:  # a full disk, a file too large...: say which file could not be written
        raise _naming(exc, path) from None
    finally:
        Path(tmp).unlink(missing_ok=True)


def _naming(error: OSError, path: Path) -> OSError:
    """``error`` naming ``path`` (the file being written) if it names no file, or the temporary one of it."""
    if isinstance(error, FileExistsError) or (error.filename is not None and TMP_MARK not in str(error.filename)):
        return error
    named = type(error)(error.errno, f"{error.strerror or error} (writing {str(path)!r})") if error.errno else \
        OSError(f"{error} (writing {str(path)!r})")
    return named


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", exclusive: bool = False, clean: bool = True):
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
    clean : bool
        Remove the stale temporary files of ``path`` first (see :func:`atomic_path`).

    Raises
    ------
    InvalidInputError, FileExistsError
        As :func:`atomic_path`.
    """
    with atomic_path(path, exclusive=exclusive, clean=clean) as tmp:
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
    name : str
        How the folder is named in messages.

    Notes
    -----
    The new folder gets a manifest, :data:`MANIFEST`, listing its files with their sizes and
    SHA-256: a later run tells the files asmm wrote from the others by it.  A folder without a
    manifest (of an earlier version) counts as asmm's when every file in it has a name ``outputs``
    accepts.

    When ``path`` does not exist, or holds only files asmm wrote, the new folder replaces it whole:
    on Linux by one exchange of the two folders (``renameat2`` with ``RENAME_EXCHANGE``), so that
    ``path`` is never missing; elsewhere by two renames, between which it is missing for a moment.
    The earlier files go, and a run stopped midway leaves ``path`` as it was.  When ``path`` also
    holds other files (yours), those are kept: each new file is renamed into ``path`` (each rename
    is atomic) and the earlier run's files that this run did not write are removed.  A file that is
    not asmm's under a name ``outputs`` accepts is refused before the work (and again before the
    swap): it would be replaced.  If the block raises, the temporary folder is removed and ``path``
    is left as it was.

    Raises
    ------
    InvalidInputError
        As :func:`check_output_folder`.
    """
    path = check_output_folder(path, name, outputs)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(path.parent, path.name)
    work = Path(tempfile.mkdtemp(prefix=f".{path.name}{TMP_MARK}{os.getpid()}-", dir=path.parent))
    try:
        yield work
        _swap_in(work, path, outputs, name)
    finally:
        shutil.rmtree(work, ignore_errors=True)  # after an exchange, the earlier folder


#: ``renameat2``'s flag that swaps two names, and the "current folder" file descriptor.
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


@functools.lru_cache(maxsize=1)
def _renameat2():
    """The C library's ``renameat2`` (Linux, glibc 2.28 and later), or None."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        function = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return None
    function.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    function.restype = ctypes.c_int
    return function


def exchange(a, b) -> bool:
    """Swap the names of the two existing paths ``a`` and ``b`` in one atomic step.

    Returns
    -------
    bool
        True when swapped; False where the system cannot (not Linux, an old C library or kernel,
        a file system without the exchange), having changed nothing.

    Raises
    ------
    OSError
        If the exchange failed otherwise (a path missing, say).
    """
    function = _renameat2()
    if function is None:
        return False
    if function(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _swap_in(work: Path, path: Path, outputs, name: str) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(work, 0o777 & ~umask)  # mkdtemp's folder is 0700
    new = _listing(work)
    _write_manifest(work / MANIFEST, new)
    if not path.exists():
        try:
            os.rename(work, path)
            return
        except OSError:
            pass  # another run made it meanwhile: replaced as below
    mine, others = _refuse_clashes(path, outputs, name, new)  # again: a file of yours may have come meanwhile
    if not others and not path.is_symlink():
        try:
            if exchange(work, path):
                return  # the earlier folder is now ``work``, removed by fresh_folder
        except OSError:
            pass  # gone meanwhile (another run's swap): as below
        aside = Path(tempfile.mkdtemp(prefix=f".{path.name}{TMP_MARK}{os.getpid()}-", dir=path.parent))
        try:
            os.rename(path, aside / "old")
            os.rename(work, path)
            return
        except OSError:
            if not path.exists() and (aside / "old").is_dir():
                os.rename(aside / "old", path)  # another run swapped first: this run's files go in one by one
            path.mkdir(exist_ok=True)
            mine, others = _refuse_clashes(path, outputs, name, new)
        finally:
            shutil.rmtree(aside, ignore_errors=True)
    # one by one, the manifest first listing both runs' files, so that a run stopped midway leaves them known
    both = {n: [*new.get(n, []), *([mine[n]] if n in mine else [])] for n in {*new, *mine}}
    _write_manifest(path / MANIFEST, both)
    for file in sorted(new):
        os.replace(work / file, path / file)
    for file in mine:
        if file not in new:
            Path(path / file).unlink(missing_ok=True)
    os.replace(work / MANIFEST, path / MANIFEST)
