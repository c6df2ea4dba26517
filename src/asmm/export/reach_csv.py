"""CSV export of one reach (:class:`~asmm.control.loop.ReachResult`): the trajectory of ``asmm reach --out``.

One row per step of the loop: the step, its time [s], every joint angle [rad], the end point
[m] and its distance to the target [m]; numbers to 9 significant digits, the time to 0.1 ms.

Examples
--------
>>> from types import SimpleNamespace
>>> trajectory_header(SimpleNamespace(joint_names=("shoulder", "elbow")))
['step', 'time_s', 'shoulder_rad', 'elbow_rad', 'x_m', 'y_m', 'z_m', 'distance_m']
"""

from __future__ import annotations

import csv
from pathlib import Path

from ..errors import InvalidInputError
from ..fileio import atomic_write

__all__ = ["trajectory_header", "write_trajectory"]


def trajectory_header(chain) -> list:
    """The columns of the file: ``step``, ``time_s``, ``<joint>_rad`` per joint, ``x_m``, ``y_m``, ``z_m``, ``distance_m``."""
    return ["step", "time_s", *[f"{n}_rad" for n in chain.joint_names], "x_m", "y_m", "z_m", "distance_m"]


def write_trajectory(path, chain, result) -> Path:
    """Write the trajectory of the reach ``result`` of ``chain`` to the CSV file ``path``, atomically.

    Parameters
    ----------
    path : path-like
    chain : KinematicChain
        The chain that reached: its ``forward`` gives the end points.
    result : ReachResult
        With ``q`` of shape (steps + 1, n_dof) [rad] and ``distance`` of shape (steps + 1,) [m].

    Returns
    -------
    Path
    """
    q = getattr(result, "q", None)
    if q is None or getattr(q, "ndim", 0) != 2 or q.shape != (result.steps + 1, chain.n_dof):
        raise InvalidInputError(f"result must be a ReachResult of the chain's {chain.n_dof} joints, got {result!r}")
    path = Path(path)
    ends = chain.forward(q)
    with atomic_write(path) as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(trajectory_header(chain))
        for i in range(result.steps + 1):
            writer.writerow(
                [i, f"{i * result.dt:.4f}", *(f"{v:.9g}" for v in q[i]), *(f"{v:.9g}" for v in ends[i]), f"{result.distance[i]:.9g}"]
            )
    return path
