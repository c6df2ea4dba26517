"""The result of a gesture: time-stamped joint angles of every chain of the character.

One data path: the scheduler (:mod:`asmm.gestures.scheduler`) drives the
controllers and produces a :class:`Motion`; pictures, video, BVH and figures
only read it.  Derived quantities (bone frames, end-point paths and speeds)
are computed from the joint angles on demand.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..character.arm import WRIST_FRAME, chain_name, split_chain_name
from ..character.body import Character
from ..character.hand import PALM_NORMALS
from ..errors import InvalidInputError
from ..validation import as_float_array

__all__ = ["Motion", "TargetMark", "Caption"]


@dataclass(frozen=True)
class TargetMark:
    """A target handed to a chain, for drawing and reports.

    Attributes
    ----------
    chain : str
        Name of the arm whose wrist the target is for.
    start, end : float
        When the target was handed over and when the next one replaced it [s].
    position : ndarray of shape (3,)
        Target wrist position [m] (for a moving target, the end of its path).
    label : str
        What the gesture file called it (a place name, a shape name...).
    reached_at : float or None
        When the wrist first came within the tolerance of it [s] (for a moving target, of its end).
    moving : bool
        Whether the target moved (a path, or a target dragged live).
    time_scale : float
        How much faster than neutral the movement to it was planned: the expressivity's speed times the
        synchronisation's slowing (1 for a neutral target that was not slowed to arrive with another).
    """

    chain: str
    start: float
    end: float
    position: np.ndarray
    label: str = ""
    reached_at: float | None = None
    moving: bool = False
    time_scale: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "position", as_float_array(self.position, "position", shape=(3,)))
        if not (np.isfinite(self.time_scale) and self.time_scale > 0):
            raise InvalidInputError(f"a target mark's time_scale must be a positive number, got {self.time_scale!r}")
        if not (np.isfinite(self.start) and np.isfinite(self.end) and self.start <= self.end):
            raise InvalidInputError(f"a target mark needs finite start <= end [s], got {self.start!r}, {self.end!r}")


@dataclass(frozen=True)
class Caption:
    """A line of text shown from ``start`` to ``end`` [s] (the name of the gesture being played)."""

    start: float
    end: float
    text: str


@dataclass(frozen=True, eq=False)
class Motion:
    """Time-stamped joint angles of every chain.

    Parameters
    ----------
    character : Character
    times : array_like of shape (T,)
        Sample times [s], increasing, one per control step.
    q : mapping of chain name to array_like of shape (T, n_dof)
        Joint angles [rad] of every chain of the character.
    targets : sequence of TargetMark
    captions : sequence of Caption
    errors : mapping of chain name to array_like of shape (T,), optional
        Error E of each chain's loop at each sample (squared distance [m^2] for
        arms, squared angle error [rad^2] for fingers); NaN where no target.

    Raises
    ------
    InvalidInputError
        On missing chains, mismatched shapes or non-increasing times.
    """

    character: Character
    times: np.ndarray
    q: Mapping[str, np.ndarray]
    targets: tuple = ()
    captions: tuple = ()
    errors: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        times = as_float_array(self.times, "times", shape=(None,))
        if times.shape[0] < 1 or np.any(np.diff(times) <= 0):
            raise InvalidInputError("times must be a non-empty increasing sequence")
        q = {}
        for name, chain in self.character.chains.items():
            if name not in self.q:
                raise InvalidInputError(f"q must give the angles of every chain, missing {name!r}")
            q[name] = as_float_array(self.q[name], f"q[{name!r}]", shape=(times.shape[0], chain.n_dof))
        errors = {name: as_float_array(e, f"errors[{name!r}]", shape=(times.shape[0],), finite=False)
                  for name, e in self.errors.items()}
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "targets", tuple(self.targets))
        object.__setattr__(self, "captions", tuple(self.captions))
        object.__setattr__(self, "errors", errors)

    @property
    def n_frames(self) -> int:
        """Number of samples T."""
        return self.times.shape[0]

    @property
    def dt(self) -> float:
        """Sampling period [s] (the median step between samples)."""
        return float(np.median(np.diff(self.times))) if self.n_frames > 1 else 0.0

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.times[-1] - self.times[0])

    def bone_frames(self) -> dict:
        """World frame of every bone at every sample: bone name -> array (T, 4, 4)."""
        return self.character.bone_frames(self.q)

    def end_points(self, chain: str) -> np.ndarray:
        """World end-point path of one chain [m], shape (T, 3).

        For a finger, its tip (the finger rides on the wrist of its arm).
        """
        if chain not in self.character.chains:
            raise InvalidInputError(f"chain must be one of {list(self.character.chains)}, got {chain!r}")
        c = self.character.chains[chain]
        side, part = split_chain_name(chain)
        if part == "arm":
            return c.forward(self.q[chain])
        wrist = self.character.wrist_frames(side, self.q[chain_name(side, "arm")])
        local = c.forward(self.q[chain])
        return np.einsum("tij,tj->ti", wrist[:, :3, :3], local) + wrist[:, :3, 3]

    def control_points(self, chain: str) -> np.ndarray:
        """World path of the point each chain's loop controls [m], shape (T, 3).

        The wrist centre for an arm (its position loop places the wrist, the
        palm sub-loop turns the hand about it), the tip for a finger.
        """
        if chain in self.character.chains and split_chain_name(chain)[1] == "arm":
            return self.character.chains[chain].frames(self.q[chain])[:, WRIST_FRAME, :3, 3]
        return self.end_points(chain)

    def palm_normals(self, side: str) -> np.ndarray:
        """World direction the palm of ``side`` faces at each sample, unit vectors of shape (T, 3)."""
        wrist = self.character.wrist_frames(side, self.q[chain_name(side, "arm")])
        return wrist[:, :3, :3] @ np.array(PALM_NORMALS[side])

    def speed(self, chain: str) -> np.ndarray:
        """Speed of the controlled point (:meth:`control_points`) between samples [m/s], shape (T - 1,)."""
        path = self.control_points(chain)
        return np.linalg.norm(np.diff(path, axis=0), axis=1) / np.diff(self.times)

    def slice(self, start: float, end: float) -> "Motion":
        """The samples with ``start <= t <= end`` [s], targets and captions that overlap them."""
        keep = (self.times >= start) & (self.times <= end)
        if not keep.any():
            raise InvalidInputError(f"no sample between {start} s and {end} s")
        return Motion(
            self.character,
            self.times[keep],
            {k: v[keep] for k, v in self.q.items()},
            tuple(t for t in self.targets if t.end >= start and t.start <= end),
            tuple(c for c in self.captions if c.end >= start and c.start <= end),
            {k: v[keep] for k, v in self.errors.items()},
        )
