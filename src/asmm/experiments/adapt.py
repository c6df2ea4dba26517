"""Run the adaptation experiment and write ``adapt.json``, ``adapt_curves.png`` and ``adapt.md`` into a folder."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InvalidInputError
from ..fileio import atomic_write
from .adapt_report import render_adapt_report, write_curves
from .adaptation import run_adaptation

__all__ = ["adapt"]


def adapt(settings, out_dir, workers: int = 1, progress=None, command: str = "asmm adapt") -> list[Path]:
    """Run the adaptation experiment and write ``adapt.json``, ``adapt_curves.png`` and ``adapt.md``.

    Parameters
    ----------
    settings : AdaptSettings
    out_dir : path
        Folder for the outputs; created if missing.
    workers : int
        Processes to use; the records do not depend on it.
    progress : callable, optional
        ``progress(done, total, label)``.
    command : str
        The command line, quoted in the report.

    Returns
    -------
    list of Path
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InvalidInputError(f"out must be a directory, got the file {str(out_dir)!r}")
    out_dir.mkdir(parents=True, exist_ok=True)
    result = run_adaptation(settings, workers=workers, progress=progress).to_json()
    json_path = out_dir / "adapt.json"
    with atomic_write(json_path) as handle:
        handle.write(json.dumps(result, indent=1, allow_nan=False) + "\n")
    curves = write_curves(result, out_dir / "adapt_curves.png")
    report = out_dir / "adapt.md"
    with atomic_write(report) as handle:
        handle.write(render_adapt_report(result, command))
    return [json_path, curves, report]
