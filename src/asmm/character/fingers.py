"""The fingers' controllers: the direct, angle-driven GSMM of a chain whose target is a set of joint angles.

:class:`AngleController` steps one loop (a :class:`~asmm.character.subloop.SubLoop`) with the
direction model :class:`~asmm.control.direction.AngleGradient`: the sensory space is the joint space
itself, ``E = |q - q_c|^2`` [rad^2], so the gradient is ``q - q_c``.  :func:`step_together` steps the
loops of several fingers as the rows of one loop.
"""

from __future__ import annotations

import copy
import threading

import numpy as np

from ..control.direction import AngleGradient
from ..control.loop import advance_rows
from ..control.loop_state import LoopState, RowParameters
from ..control.settings import LoopParameters
from ..validation import as_float_array
from .parameters import FINGER_PARAMETERS
from .subloop import SubLoop

__all__ = ["AngleController", "step_together"]


#: The stacked parameters and limits of the last groups of loops stepped together, by the loops.
_ROWS: dict = {}
#: How many groups are kept (a character has one or two; its dry runs' copies a few more).
_ROWS_KEPT = 16
_ROWS_LOCK = threading.Lock()


def step_together(group: list) -> None:
    """:meth:`AngleController.step` of several controllers at once, as the rows of one loop.

    The controllers must have as many joints and loop parameters that differ only in their time scale
    (:meth:`~asmm.control.loop_state.RowParameters.key`): the same arithmetic row by row as
    :meth:`AngleController.step`, in a few array operations instead of a few per chain (the ten fingers
    of a character, :func:`~asmm.character.stepping.step_controllers`).

    Parameters
    ----------
    group : list of AngleController
    """
    loops = [c._loop for c in group]
    state = LoopState(*(np.concatenate([getattr(sub.state, name) for sub in loops])
                        for name in ("q", "w", "v", "steps", "closing_rate", "seen")))
    has_target = np.array([c.target is not None for c in group])
    goal = np.stack([sub.state.q[0] if c.target is None else c.target for c, sub in zip(group, loops)])
    # the angle gradient is q_c - q whatever the chain: one model serves every row
    direction, distance = loops[0].loop.direction_model.direction(state.q, goal)
    direction[~has_target] = 0.0
    distance[~has_target] = 0.0
    for sub, seen, has in zip(loops, distance.tolist(), has_target):
        if has:
            sub.saw(seen)
    engines = tuple(sub.loop for sub in loops)  # an engine is replaced whole when its parameters change
    with _ROWS_LOCK:  # keyed by the engines themselves (by identity): kept alive, they cannot be mistaken for others
        kept = _ROWS.get(engines)
        if kept is None:
            kept = (RowParameters.stack([e.params for e in engines]), np.stack([e.lower for e in engines]),
                    np.stack([e.upper for e in engines]))
            if len(_ROWS) >= _ROWS_KEPT:
                _ROWS.pop(next(iter(_ROWS)))
            _ROWS[engines] = kept
    advance_rows(state, direction, distance, *kept)
    for i, sub in enumerate(loops):
        row = slice(i, i + 1)
        sub.state = LoopState(state.q[row], state.w[row], state.v[row], state.steps[row], state.closing_rate[row], state.seen[row])
        sub.moved()


class AngleController:
    """The angle-driven GSMM of one chain: its target is a set of joint angles.

    Parameters
    ----------
    chain : chain
        Anything with ``n_dof``, ``lower`` and ``upper``.
    params : LoopParameters, optional
        Neutral parameters (:data:`FINGER_PARAMETERS` by default).
    q0 : array_like of shape (n_dof,), optional
        Initial angles [rad] (zeros), clipped to the limits.
    """

    def __init__(self, chain, params: LoopParameters | None = None, q0=None):
        self.chain = chain
        q0 = np.zeros(chain.n_dof) if q0 is None else as_float_array(q0, "q0", shape=(chain.n_dof,))
        self._loop = SubLoop(AngleGradient(chain), q0, FINGER_PARAMETERS if params is None else params)
        self.target: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        """Current joint angles [rad], shape (n_dof,)."""
        return self._loop.q

    @property
    def params(self) -> LoopParameters:
        """The loop parameters in use (after expressivity and synchronisation)."""
        return self._loop.params

    @property
    def neutral_params(self) -> LoopParameters:
        return self._loop.neutral

    def set_target(self, angles, params: LoopParameters | None = None) -> None:
        """Give a new target [rad] (clipped to the limits); a target taken up on the way to the previous one keeps the GO signal up."""
        angles = as_float_array(angles, "angles", shape=(self.chain.n_dof,))
        previous_reached = self.reached()
        self.target = np.clip(angles, self.chain.lower, self.chain.upper)
        self._loop.retarget(self._loop.neutral if params is None else params, previous_reached)

    def distance(self) -> float:
        """|q - q_c| [rad], NaN without a target."""
        if self.target is None:
            return float("nan")
        error = self.target - self.q
        return float(np.sqrt(error @ error))

    def error(self) -> float:
        """E = |q - q_c|^2 [rad^2], NaN without a target."""
        return self.distance() ** 2

    def reached(self) -> bool:
        """Whether the chain is within its tolerance of the target."""
        return self.target is not None and self.distance() < self._loop.params.tolerance

    def settled(self) -> bool:
        """Whether the loop has come to rest after its target was given (reached or as near as it gets)."""
        return self.target is not None and self._loop.settled()

    def step(self) -> None:
        """Advance one control step."""
        self._loop.step(None, self.target)

    def copy(self) -> "AngleController":
        """An independent copy sharing the (read-only) chain and direction model (for a dry run)."""
        model = self._loop.loop.direction_model
        return copy.deepcopy(self, {id(self.chain): self.chain, id(model): model})
