"""The sub-loops a hand-over concerns, and the dry run that predicts them on copies of the controllers.

A :class:`Unit` is one sub-loop given a target (an arm's wrist, its palm, its
rest, a finger's shape) with the loop parameters it is played with.  The
scheduler synchronises units by running copies of their controllers ahead
(:func:`dry_run`: the internal model of paper section 7), and two hands that
meet are placed by running each arm alone (:func:`run_alone`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..character.arm_controller import ArmController
from ..character.stepping import step_controllers
from .program import HandTarget

__all__ = ["Unit", "apply_unit", "position_reached", "unit_arrived", "dry_run", "run_alone"]


@dataclass
class Unit:
    """One sub-loop that received a target: for the dry run and synchronisation."""

    chain: str
    part: str  # "position", "rest" (both sub-loops of an arm), "palm" or "shape"
    group: str
    params: object
    target: object
    path_end: float = 0.0  # a moving target has arrived only once its path has ended [s]
    source: HandTarget | None = None  # the target of a position unit, for its mark
    palm_params: object = None  # a rest unit's parameters of the palm sub-loop (it drives both)
    midline: float | None = None  # x [m] of the plane between two hands that meet (ArmController.set_position)

    @property
    def slots(self) -> set:
        """The (chain, sub-loop) pairs this unit drives: a rest drives both sub-loops of its arm."""
        parts = ("position", "palm") if self.part == "rest" else (self.part,)
        return {(self.chain, part) for part in parts}

    def scaled(self, factor: float) -> None:
        """Slow the unit's loops by ``factor`` (<= 1), see :meth:`LoopParameters.time_scaled`."""
        self.params = self.params.time_scaled(factor)
        if self.palm_params is not None:
            self.palm_params = self.palm_params.time_scaled(factor)


def apply_unit(controller, unit: Unit, params) -> None:
    if unit.part == "position":
        controller.set_position(unit.target, params, midline=unit.midline)
    elif unit.part == "rest":
        controller.set_rest(params, unit.palm_params)
    elif unit.part == "palm":
        controller.set_palm(unit.target, params)
    else:
        controller.set_target(unit.target, params)


def position_reached(arm, path_end: float) -> bool:
    """The wrist is within tolerance of its target (every joint of a resting arm within tolerance of rest), and a
    moving target has reached the end of its path."""
    if arm.resting:
        return arm.rest_reached()
    return arm.time_on_target() >= path_end - 1e-9 and arm.position_reached()


def unit_arrived(controller, unit: Unit, posture: bool = True) -> bool:
    """Reached, or come to rest as near as the loop gets (a palm orientation beyond the joint limits, say).

    A wrist has arrived once the swivel has found its natural posture too (or comes no nearer), unless
    ``posture`` is False (the synchronisation's prediction: the hands arrive together, the elbows settle after).
    """
    part = unit.part
    if part == "position":
        wrist = position_reached(controller, unit.path_end) or (
            controller.time_on_target() >= unit.path_end and controller.position_settled())
        return wrist and (not posture or controller.posture_settled())
    if part == "rest":
        return controller.rest_reached() or controller.rest_settled()
    if part == "palm":
        return controller.palm_reached() or controller.palm_settled()
    return controller.reached() or controller.settled()


def dry_run(ctrl, handed: list, units: list, horizon: float, dt: float) -> dict:
    """Predicted arrival time [s] of each (chain, part) of ``units`` (None if not within ``horizon``).

    The controllers of ``units`` are copied, given every target of ``handed``
    that concerns them, and run ahead.
    """
    copies = {name: ctrl[name].copy() for name in {u.chain for u in units}}
    for unit in handed:
        if unit.chain in copies:
            apply_unit(copies[unit.chain], unit, unit.params)
    arrival = {(u.chain, u.part): None for u in units}
    steps = int(np.ceil(horizon / dt))
    for k in range(1, steps + 1):
        step_controllers(copies.values())
        for u in units:
            if arrival[(u.chain, u.part)] is None and unit_arrived(copies[u.chain], u, posture=False):
                arrival[(u.chain, u.part)] = k * dt
        if all(v is not None for v in arrival.values()):
            break
    return arrival


def run_alone(arm: ArmController, units: list, horizon: float, dt: float) -> ArmController:
    """A copy of ``arm`` given ``units`` and run alone (no other arm, no midline) until its wrist and palm arrive."""
    twin = arm.copy()
    twin.others = ()
    for unit in units:
        apply_unit(twin, unit, unit.params)
    twin.midline = None
    for _ in range(int(np.ceil(horizon / dt))):
        step_controllers([twin])
        if all(unit_arrived(twin, u) for u in units):
            break
    return twin
