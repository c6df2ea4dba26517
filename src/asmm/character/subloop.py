"""One loop of a real-time controller: a direction model, the engine with the current parameters, one row of state.

A controller of the character (:class:`~asmm.character.arm_controller.ArmController`,
:class:`~asmm.character.fingers.AngleController`) keeps the state of its loops as one row of a
:class:`~asmm.control.loop_state.LoopState` (joint angles, filter, the time since the target was given)
and advances it one control step at a time while targets come and go, with the same engine that runs
whole reaches in batch (:class:`~asmm.control.loop.SensoryMotorLoop`).  :class:`SubLoop` also tells when
the loop has come to rest after a target (:meth:`SubLoop.settled`).
"""

from __future__ import annotations

import numpy as np

from ..control.direction import DirectionModel
from ..control.loop import SensoryMotorLoop
from ..control.loop_state import LoopState
from ..control.settings import LoopParameters
from .parameters import SETTLED_SPEED, SETTLED_STEPS, STALL_BAND

__all__ = ["SubLoop", "drive_joints"]


class SubLoop:
    """One loop of a controller: its direction model, the engine with the current parameters, and one row of state."""

    def __init__(self, model: DirectionModel, q0: np.ndarray, params: LoopParameters):
        self.neutral = params
        self.loop = SensoryMotorLoop(model, params)
        self.state = LoopState.at_rest(np.clip(q0, model.lower, model.upper))
        self.has_target = False
        self.slow_steps = 0  # consecutive steps slower than SETTLED_SPEED
        self.best = (np.inf, 0)  # smallest distance to the target and the step it was seen (the stall rule)
        self.distance = np.inf  # the distance to the target seen at the last step

    @property
    def q(self) -> np.ndarray:
        """The moved coordinates [rad], shape (n_dof,) (a view of the state)."""
        return self.state.q[0]

    @property
    def params(self) -> LoopParameters:
        return self.loop.params

    @property
    def elapsed(self) -> float:
        """Time since the target was given [s] (the GO signal's clock)."""
        return float(self.state.steps[0]) * self.loop.params.dt

    def settled(self) -> bool:
        """As near as it gets after a target, once the GO signal is up.

        Slower than :data:`~asmm.character.parameters.SETTLED_SPEED` for
        :data:`~asmm.character.parameters.SETTLED_STEPS` steps, or stalled (the distance has not shrunk by
        ``stall_distance`` for ``stall_steps`` steps, the stall rule of :class:`~asmm.control.loop.SensoryMotorLoop`,
        and is still about as near as it has been: a loop held back by an obstacle or a stop may creep or
        tremble without coming nearer; one that moves away is not settled).
        """
        p = self.params
        stalled = (self.has_target and int(self.state.steps[0]) - self.best[1] >= p.stall_steps
                   and self.distance <= self.best[0] + STALL_BAND * max(p.stall_distance, p.tolerance))
        return self.elapsed > p.onset and (self.slow_steps >= SETTLED_STEPS or stalled)

    def retarget(self, params: LoopParameters, previous_reached: bool) -> None:
        """Take new parameters for a new target.

        The GO signal starts again from zero for a new movement; a target
        taken up while the loop is still on its way to the previous one
        (co-articulation: not reached, not at rest) keeps the GO signal up, so
        the motion flows on.
        """
        self.loop = SensoryMotorLoop(self.loop.direction_model, params)  # settled() reads the new onset
        if not self.has_target or previous_reached or self.settled():
            self.state.steps[:] = 0
        self.state.new_target()
        self.best = (np.inf, int(self.state.steps[0]))
        self.has_target = True

    def step(self, q_in: np.ndarray | None, target, model: DirectionModel | None = None) -> None:
        """One step towards ``target`` seen from angles ``q_in`` (the loop's own by default); no target brings it to rest.

        ``model`` replaces the loop's direction model for this step (one over the same coordinates).
        """
        model = self.loop.direction_model if model is None else model
        if target is None:
            self.loop.advance(self.state, np.zeros_like(self.state.q), np.zeros(1))
        else:
            q = self.state.q if q_in is None else q_in[None]
            direction, distance = model.direction(q, np.asarray(target, dtype=np.float64).reshape(1, -1))
            self.saw(float(distance[0]))
            self.loop.advance(self.state, direction, distance)
        self.moved()

    def saw(self, distance: float) -> None:
        """Before a step towards a target: keep the distance seen [error units] and the best one (the stall rule)."""
        self.distance = distance
        if distance < self.best[0] - self.params.stall_distance:
            self.best = (distance, int(self.state.steps[0]))

    def moved(self) -> None:
        """After a step: count the steps slower than :data:`~asmm.character.parameters.SETTLED_SPEED`."""
        v = self.state.v[0]
        self.slow_steps = self.slow_steps + 1 if float(np.sqrt(v @ v)) < SETTLED_SPEED else 0


def drive_joints(sub: SubLoop, velocity: np.ndarray) -> None:
    """One step of ``sub`` at the joint ``velocity`` [rad/s] of shape (n_dof,) (a joint-space plan tracked)."""
    sub.loop.drive(sub.state, velocity[None], np.array([float(np.sqrt(velocity @ velocity))]))
    sub.moved()
