"""One control step of every controller of the character (the scheduler's and the live viewer's step)."""

from __future__ import annotations

from ..control.loop_state import RowParameters
from .arm_controller import ArmController
from .fingers import AngleController, step_together

__all__ = ["step_controllers"]


def step_controllers(controllers) -> None:
    """One control step of every controller: the arms one by one, the angle-driven loops together.

    Each arm is first given the others' forearms and hands as obstacles (:attr:`ArmController.others`).
    The :class:`AngleController` of chains with as many joints and loop parameters that differ only in
    their time scale (:class:`~asmm.control.loop_state.RowParameters`) are stepped as the rows of one loop
    (:func:`~asmm.character.fingers.step_together`): the same arithmetic row by row as
    :meth:`AngleController.step`, in a few array operations instead of a few per chain (the ten fingers
    of a character).

    Parameters
    ----------
    controllers : iterable of AngleController or ArmController
    """
    controllers = list(controllers)
    arms = [c for c in controllers if isinstance(c, ArmController)]
    if len(arms) > 1:  # every arm keeps out of the others as they are at the start of the step
        capsules = [c.capsules() for c in arms]
        for i, c in enumerate(arms):
            c.others = tuple(x for j, own in enumerate(capsules) if j != i for x in own)
    groups: dict = {}
    for c in controllers:
        if isinstance(c, AngleController):
            groups.setdefault((c.chain.n_dof, RowParameters.key(c.params)), []).append(c)
        else:
            c.step()
    for group in groups.values():
        if len(group) == 1:
            group[0].step()
        else:
            step_together(group)
