"""The state of a sweep: the folder ``points/``, one small JSON file per finished point.

Each finished point is written at once (atomically: written beside, then renamed) as
``points/<key>.json``, named by a digest of everything that determines it;
``points/settings.json``, written before the first point, holds the settings that do not vary over
the grid, and a folder of other fixed settings is refused (see :mod:`asmm.experiments.sweep`).
The files are read back as regular files of at most :data:`MAX_STATE_BYTES` bytes, never through a
symbolic link; a point file that does not hold its point is treated as missing, saying why.
"""

from __future__ import annotations

import json
import logging
import math
import os
import stat
from pathlib import Path

from .. import __version__
from ..errors import InvalidInputError
from ..fileio import atomic_write, read_regular_file, remove_stale
from .protocol import ReproduceSettings

__all__ = ["MAX_STATE_BYTES", "POINTS_FORMAT", "PointStore", "SETTINGS_FILE", "plain"]

_log = logging.getLogger(__name__)

#: Longest file read back from ``points/`` [bytes]; a point file is about 200 bytes per size N.
MAX_STATE_BYTES = 1 << 20
#: The version of the files under ``points/``.
POINTS_FORMAT = 1
#: The file of ``points/`` that holds the fixed settings of the sweep.
SETTINGS_FILE = "settings.json"


def plain(value):
    """``value`` as JSON gives it back (tuples as lists)."""
    return json.loads(json.dumps(value, allow_nan=False))



class PointStore:
    """The ``points/`` folder of an output folder: its fixed settings and one file per finished point."""

    def __init__(self, out_dir: Path, fixed: dict):
        self.folder = out_dir / "points"
        self.fixed = fixed
        self.damaged = {}  # file name: why it did not hold its point

    def claim(self) -> None:
        """Create the folder, or refuse it when it holds the points of a sweep of other fixed settings."""
        if os.path.lexists(self.folder) and (self.folder.is_symlink() or not self.folder.is_dir()):
            raise InvalidInputError(f"out must hold a folder points/ of a sweep's points, got {str(self.folder)!r}, "
                                    "which is not a folder")
        self.folder.mkdir(parents=True, exist_ok=True)
        remove_stale(self.folder)  # once: the points are then written without a scan of the folder each
        path = self.folder / SETTINGS_FILE
        if not os.path.lexists(path):
            if any(self._point_files()):
                raise InvalidInputError(f"out holds points without their {SETTINGS_FILE} in {str(self.folder)!r}: "
                                        "remove the folder or use another --out")
            try:
                with atomic_write(path, exclusive=True) as handle:
                    handle.write(json.dumps({"format": POINTS_FORMAT, "fixed": self.fixed}, indent=1) + "\n")
                return
            except FileExistsError:
                pass  # a sweep started at the same time wrote it first: compared below
        try:
            stored = _json(read_regular_file(path, MAX_STATE_BYTES, f"points/{SETTINGS_FILE}"))
            if (not isinstance(stored, dict) or stored.get("format") != POINTS_FORMAT
                    or not isinstance(stored.get("fixed"), dict)):
                raise ValueError(f"expected the fixed settings of a sweep in format {POINTS_FORMAT}")
            stored = stored["fixed"]
        except (OSError, ValueError) as exc:  # InvalidInputError too: a link, a FIFO, a device, too long
            raise InvalidInputError(f"out has a {SETTINGS_FILE} that cannot be read in {str(self.folder)!r}: {exc}; "
                                    "remove the folder or use another --out") from None
        if stored != self.fixed:
            changes = _differences(stored, self.fixed)
            raise InvalidInputError(
                f"out {str(self.folder.parent)!r} holds the points of a sweep with other fixed settings, which would mix "
                f"with these; expected the same {', '.join(changes)}; use another --out (or remove its points/ to start "
                "over). Only the swept values and --runs may change between runs into one folder")

    def _point_files(self):
        return (p for p in self.folder.glob("*.json") if p.name != SETTINGS_FILE)

    def read(self, key: str, values: dict, run: int, settings: ReproduceSettings) -> list | None:
        """The records of a finished point, or None if it is missing or its file does not hold it.

        A file that does not hold its point is noted in :attr:`damaged` with why, and a warning is logged.

        Raises
        ------
        InvalidInputError
            If something else than a regular file is at the point's name (a symbolic link, a FIFO, a
            device): it is neither read nor replaced.
        """
        path = self.folder / f"{key}.json"
        try:
            data = read_regular_file(path, MAX_STATE_BYTES, f"points/{path.name}")
            return _point_records(_json(data), key, values, run, settings)
        except FileNotFoundError:
            return None
        except InvalidInputError as exc:
            if not _is_regular(path):
                raise InvalidInputError(f"out must hold only the point files asmm wrote in points/: {exc}; asmm neither "
                                        "reads nor replaces it: remove it and run again") from None
            why = str(exc)  # too long, or unreadable
        except (OSError, ValueError) as exc:
            why = str(exc)
        self.damaged[path.name] = why
        _log.warning("points/%s did not hold its point (%s): computed again", path.name, why)
        return None

    def write(self, key: str, values: dict, run: int, records: list, seconds: float) -> list:
        """Write a finished point; returns its records as :meth:`read` gives them back."""
        data = {"format": POINTS_FORMAT, "key": key, "values": values, "run": run, "records": records,
                "seconds": round(seconds, 3), "asmm": __version__}
        text = json.dumps(data, indent=1, allow_nan=False)
        with atomic_write(self.folder / f"{key}.json", clean=False) as handle:
            handle.write(text + "\n")
        return json.loads(text)["records"]


def _is_regular(path: Path) -> bool:
    """Whether ``path`` is a regular file itself (not through a symbolic link)."""
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _json(data: bytes):
    """The JSON value of a state file's bytes; ValueError if there is none (nesting too deep included)."""
    try:
        return json.loads(data.decode("utf-8"))
    except RecursionError:
        raise ValueError("not JSON asmm wrote: nested too deeply") from None
    except ValueError as exc:
        raise ValueError(f"not JSON: {exc}") from None


def _point_records(data, key: str, values: dict, run: int, settings: ReproduceSettings) -> list:
    """The records of the point file ``data`` of the point ``key``, each value checked; ValueError saying what is wrong."""
    if not isinstance(data, dict):
        raise ValueError(f"expected a JSON object, got {_shown(data)}")
    for name, expected in (("format", POINTS_FORMAT), ("key", key), ("run", run), ("values", plain(values))):
        if type(data.get(name)) is not type(expected) or data.get(name) != expected:
            raise ValueError(f"{name} must be {_shown(expected)}, got {_shown(data.get(name, _MISSING))}")
    records, sizes = data.get("records"), settings.sizes
    if not isinstance(records, list) or len(records) != len(sizes):
        raise ValueError(f"records must be a list of {len(sizes)} (one per size N), got {_shown(records)}")
    return [_record(r, n, settings) for r, n in zip(records, sizes)]


def _record(record, n: int, settings: ReproduceSettings) -> dict:
    """One record of a point file at the size ``n``, checked; ValueError saying what is wrong."""
    if not isinstance(record, dict):
        raise ValueError(f"the record of N={n} must be a JSON object, got {_shown(record)}")
    for name, expected in (("n_samples", n), ("n_targets", settings.n_targets)):
        if type(record.get(name)) is not int or record.get(name) != expected:
            raise ValueError(f"{name} of the record of N={n} must be {expected}, got {_shown(record.get(name, _MISSING))}")
    rate = _number(record, "error_rate", n, 1.0)
    time_to_target = _number(record, "mean_time_to_target", n, float(settings.loop.max_steps), optional=True)
    residual = _number(record, "mean_residual_distance", n, math.inf, optional=True)
    misses = rate * settings.n_targets
    if abs(misses - round(misses)) > 1e-6:
        raise ValueError(f"error_rate of the record of N={n} must be a share of its {settings.n_targets} targets, "
                         f"got {rate!r}")
    if (time_to_target is None) != (rate == 1.0) or (residual is None) != (rate == 0.0):
        raise ValueError(f"the record of N={n} must have a mean_time_to_target unless no target was reached, and a "
                         f"mean_residual_distance unless all were, got error_rate {rate!r} with "
                         f"{_shown(time_to_target)} and {_shown(residual)}")
    return {"n_samples": n, "n_targets": settings.n_targets, "error_rate": rate,
            "mean_time_to_target": time_to_target, "mean_residual_distance": residual}


def _number(record: dict, name: str, n: int, high: float, optional: bool = False) -> float | None:
    """``record[name]`` as a finite float from 0 to ``high`` (or None when ``optional``); ValueError otherwise."""
    value = record.get(name, _MISSING)
    if value is None and optional:
        return None
    try:
        number = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
    except OverflowError:  # an integer of hundreds of digits
        number = math.nan
    if not (math.isfinite(number) and 0.0 <= number <= high):
        expected = f"{'null or ' if optional else ''}a number " + (f"from 0 to {high:g}" if high < math.inf else ">= 0")
        raise ValueError(f"{name} of the record of N={n} must be {expected}, got {_shown(value)}")
    return number


_MISSING = object()  # a key that a file does not have


def _differences(stored: dict, current: dict, prefix: str = "") -> list:
    """The dotted names whose values differ, as ``"seed (0 there, 1 here)"``."""
    out = []
    for key in sorted(set(stored) | set(current), key=str):
        a, b = stored.get(key, _SWEPT), current.get(key, _SWEPT)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key} ({_shown(a)} there, {_shown(b)} here)")
    return out


_SWEPT = object()  # a setting that one of two sweeps varies


def _shown(value) -> str:
    """``value`` for a message: JSON, cut after 80 characters."""
    if value is _SWEPT or value is _MISSING:
        return "swept" if value is _SWEPT else "nothing"
    text = json.dumps(value)
    return text if len(text) <= 80 else text[:77] + "..."
