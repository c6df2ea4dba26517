"""Run the adaptation experiment and write ``adapt.json``, ``adapt_curves.png`` and ``adapt.md`` into a folder."""

from __future__ import annotations

import json
from pathlib import Path

from ..fileio import atomic_write, check_output_folder, fresh_folder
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
    out_dir = check_output_folder(out_dir, "out", ADAPT_FILES.__contains__)
    result = run_adaptation(settings, workers=workers, progress=progress).to_json()
    with fresh_folder(out_dir, ADAPT_FILES.__contains__, "out") as work:  # swapped in whole, as reproduce does
        json_path = work / "adapt.json"
        with atomic_write(json_path) as handle:
            handle.write(json.dumps(result, indent=1, allow_nan=False) + "\n")
        curves = write_curves(result, work / "adapt_curves.png")
        report = work / "adapt.md"
        with atomic_write(report) as handle:
            handle.write(render_adapt_report(result, command))
        written = [json_path, curves, report]
    return [out_dir / p.name for p in written]


#: The files :func:`adapt` writes.
ADAPT_FILES = frozenset({"adapt.json", "adapt_curves.png", "adapt.md"})
