"""Run the protocol and write ``results.json``, the figures and ``report.md`` into a folder."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InvalidInputError
from ..fileio import atomic_write, check_output_folder, fresh_folder
from ..parallel import check_workers, open_executor
from .paper_figures import write_figures
from .protocol import ReproduceSettings, run_protocol, useful_workers
from .report import render_report
from .tasks import RESIDENT_TASKS

__all__ = ["reproduce"]


def reproduce(settings: ReproduceSettings, out_dir, workers: int = 1, progress=None, command: str = "asmm reproduce",
              dask_address: str | None = None) -> list[Path]:
    """Run the protocol of section 6.3 and write every output file.

    Parameters
    ----------
    settings : ReproduceSettings
    out_dir : path
        Folder for the outputs; created if missing.
    workers : int
        Processes to use (or the workers of ``dask_address="local"``); the results do not depend on it.
    progress : callable, optional
        ``progress(done, total, label)``.
    command : str
        The command line, quoted in the report.
    dask_address : str, optional
        Run the tasks on a Dask cluster: its scheduler's address such as ``tcp://host:8786``, or
        ``"local"`` (see :func:`asmm.parallel.cluster.open_cluster`); by default a process pool.

    Returns
    -------
    list of Path
        ``results.json``, the four figures and ``report.md``.
    """
    if not isinstance(settings, ReproduceSettings):
        raise InvalidInputError(f"settings must be a ReproduceSettings, got {settings!r}")
    out_dir = check_output_folder(out_dir, "out", is_reproduce_output)
    workers = check_workers(workers)
    with open_executor(workers, dask_address, resident=RESIDENT_TASKS, tasks=useful_workers(settings)) as executor:
        result = run_protocol(settings, workers=workers, progress=progress, executor=executor).to_json()
    with fresh_folder(out_dir, is_reproduce_output, "out") as work:
        results_path = work / "results.json"
        with atomic_write(results_path) as handle:
            handle.write(json.dumps(result, indent=1, allow_nan=False) + "\n")
        figures = write_figures(result, work)
        report_path = work / "report.md"
        with atomic_write(report_path) as handle:
            handle.write(render_report(result, command))
        written = [results_path, *figures, report_path]
    return [out_dir / p.name for p in written]


#: The files :func:`reproduce` writes.
REPRODUCE_FILES = frozenset({"results.json", "report.md"})


def is_reproduce_output(name: str) -> bool:
    """Whether a file name is one :func:`reproduce` writes (its results, report and figures)."""
    return name in REPRODUCE_FILES or (name.startswith("fig") and name.endswith(".png"))
