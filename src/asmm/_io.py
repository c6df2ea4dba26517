"""Safe file output: every file asmm writes goes through :func:`atomic_write`."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["atomic_write", "publish"]


def publish(tmp, path) -> None:
    """Give the finished temporary file ``tmp`` normal permissions and rename it to ``path`` (atomic)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # the permissions of a file opened normally, not mkstemp's 0600
    os.replace(tmp, path)


@contextlib.contextmanager
def atomic_write(path, mode: str = "w"):
    """Open a temporary file beside ``path``; on success rename it to ``path``.

    If the block raises, the temporary file is removed and an existing
    ``path`` is left as it was, so nothing is ever half-written.

    Parameters
    ----------
    path : path-like
        The file to write; its folder must exist.
    mode : {"w", "wb"}
        Text (UTF-8) or binary.

    Raises
    ------
    InvalidInputError
        If the folder of ``path`` does not exist.
    """
    path = Path(path)
    if path.is_dir():
        raise InvalidInputError(f"output file must not be an existing directory, got {str(path)!r}")
    if not path.parent.is_dir():
        raise InvalidInputError(f"output file must be in an existing directory, got {str(path)!r}")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        publish(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
