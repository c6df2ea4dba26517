"""Writing a motor program as a gesture file (the format of :mod:`asmm.gestures.gesture_file`).

:func:`gesture_file_text` gives the YAML text of a
:class:`~asmm.gestures.program.MotorProgram`; reading it back with
:func:`~asmm.gestures.gesture_file.parse_gesture_text` gives the same program
(positions, paths and palm normals as raw numbers, hand shapes in degrees).
The live viewer writes what it recorded this way.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from ..errors import InvalidInputError
from ..fileio import atomic_write
from .program import MotorProgram

__all__ = ["gesture_file_text", "write_gesture_file"]


def _numbers(values, digits: int = 6) -> list:
    return [round(float(v), digits) for v in np.asarray(values, dtype=float).ravel()]


def _target(target) -> dict:
    out = {"hand": target.side}
    if target.at:
        out["at"] = round(float(target.at), 6)
    if target.rest:
        out["rest"] = True
    if target.position is not None:
        out["position"] = _numbers(target.position)
    if target.path is not None:
        out["path"] = [{"t": round(float(row[0]), 6), "position": _numbers(row[1:])} for row in target.path]
    if target.palm is not None:
        out["palm"] = _numbers(target.palm)
    if target.shape is not None:
        out["shape"] = {finger: _numbers(np.degrees(angles), 4) for finger, angles in target.shape.items()}
    if target.sync is not None:
        out["sync"] = target.sync
    if target.expressivity is not None:
        out["expressivity"] = _expressivity(target.expressivity)
    return out


def _expressivity(expressivity) -> dict:
    return {"speed": expressivity.speed, "tension": expressivity.tension, "fluidity": expressivity.fluidity}


def gesture_file_text(program: MotorProgram, comment: str = "") -> str:
    """The gesture file of ``program``, as YAML text.

    Parameters
    ----------
    program : MotorProgram
    comment : str
        Written first, each line as a ``#`` comment.

    Returns
    -------
    str

    Examples
    --------
    >>> from asmm.gestures.program import Gesture, HandTarget, MotorProgram
    >>> text = gesture_file_text(MotorProgram([Gesture("g", [HandTarget("right", position=[0.2, 0.3, 1.3])])]))
    >>> print(text.strip())
    name: ''
    gestures:
    - name: g
      expressivity: {speed: 1.0, tension: 0.5, fluidity: 0.5}
      hold: 0.4
      timeout: 6.0
      targets:
      - hand: right
        position: [0.2, 0.3, 1.3]
    """
    if not isinstance(program, MotorProgram):
        raise InvalidInputError(f"program must be a MotorProgram, got {program!r}")
    document = {"name": program.name, "gestures": [
        {"name": g.name,
         "expressivity": _expressivity(g.expressivity),
         "hold": round(float(g.hold), 6), "timeout": round(float(g.timeout), 6),
         "targets": [_target(t) for t in g.targets]}
        for g in program.gestures]}
    text = yaml.dump(document, sort_keys=False, default_flow_style=None, width=120, allow_unicode=True)
    header = "".join(f"# {line}\n" if line else "#\n" for line in comment.splitlines())
    return header + text


def write_gesture_file(program: MotorProgram, path, comment: str = ""):
    """Write :func:`gesture_file_text` of ``program`` to ``path`` (atomically); returns the path."""
    path = Path(path)
    with atomic_write(path) as handle:
        handle.write(gesture_file_text(program, comment))
    return path
