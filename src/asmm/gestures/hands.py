"""Two hands sent to one place (paper section 7, synchronisation): they meet side by side.

A signer who brings both hands to the centre of the signing space puts each on
its own side of the midline, palms facing and nearly touching; sent to one
point, two wrists would pass through each other.  :func:`meeting_targets` moves
two wrist targets handed over together apart across the body when they are
nearer than :data:`HAND_SEPARATION`; :func:`meet_hands` does it to the units
of a hand-over, turns palms that were given no orientation towards each other,
moves the hands further apart where, as each arm alone would end, a hand would
cross the midline between them, and gives each arm that midline to keep to.
"""

from __future__ import annotations

import numpy as np

from ..character.arm import chain_name
from ..character.volumes import REFERENCE_HEIGHT, limb_capsules
from ..validation import as_float_array, check_positive
from .program import Expressivity
from .targets import palm_direction
from .units import Unit, run_alone

__all__ = ["HAND_SEPARATION", "MEETING_GAP", "meeting_targets", "meet_hands"]

#: Least distance [m] across the body between the wrist targets of two hands handed over together (at the
#: reference height): twice the radius of a hand's capsule (:func:`~asmm.character.volumes.limb_capsules`)
#: and 1 cm, so the hands meet side by side, palms about 1 cm apart, instead of at one point.
HAND_SEPARATION = 2.0 * max(limb_capsules("right")[2].radii(REFERENCE_HEIGHT)) + 0.01

#: Least gap [m] between the midline of two hands that meet and either arm's forearm or hand, in the postures
#: their targets are moved to (the two hands' capsules about twice this apart).
MEETING_GAP = 0.012


def meeting_targets(right, left, height: float = REFERENCE_HEIGHT) -> tuple[np.ndarray, np.ndarray] | None:
    """The wrist targets of the right and left hand moved apart across the body, or None when they are far enough.

    Parameters
    ----------
    right, left : array_like of shape (3,)
        Wrist targets [m]; the right hand is on the ``+x`` side of the body.
    height : float
        Body height [m]: the separation scales with it.

    Returns
    -------
    (ndarray, ndarray) or None
        Both targets shifted along ``x``, symmetrically, so that ``right[0] - left[0]`` is the separation.

    Examples
    --------
    >>> right, left = meeting_targets([0.0, 0.3, 1.2], [0.0, 0.3, 1.2])
    >>> right.round(3).tolist(), left.round(3).tolist()
    ([0.035, 0.3, 1.2], [-0.035, 0.3, 1.2])
    >>> meeting_targets([0.2, 0.3, 1.2], [-0.2, 0.3, 1.2]) is None
    True
    """
    right = as_float_array(right, "right", shape=(3,))
    left = as_float_array(left, "left", shape=(3,))
    separation = HAND_SEPARATION * check_positive(height, "height") / REFERENCE_HEIGHT
    gap = float(right[0] - left[0])
    if gap >= separation:
        return None
    shift = np.array([(separation - gap) / 2.0, 0.0, 0.0])
    return right + shift, left - shift


def meet_hands(units: list, ctrl, height: float, expressivity: Expressivity, horizon: float, dt: float) -> None:
    """Fixed wrist targets of both hands among ``units`` that meet are moved apart (:func:`meeting_targets`), a
    hand given no palm then faces the other (its own direction, the forearm's, would cross the other's), and
    both are moved apart further while, in the postures each arm alone ends in (a dry run), a forearm or hand
    would come nearer the midline between them than :data:`MEETING_GAP`: each then keeps to its own side of it
    (``midline``, :meth:`~asmm.character.arm_controller.ArmController.set_position`), and two hands that meet end
    mirrored whichever arrives first."""
    fixed = {u.chain: u for u in units if u.part == "position" and not callable(u.target)}
    right, left = fixed.get(chain_name("right", "arm")), fixed.get(chain_name("left", "arm"))
    moved = None if right is None or left is None else meeting_targets(right.target, left.target, height)
    if moved is None:
        return
    right.target, left.target = moved
    midline = float(0.5 * (moved[0][0] + moved[1][0]))
    for side, unit in (("right", right), ("left", left)):
        if not any(u.chain == unit.chain and u.part == "palm" for u in units):
            own = expressivity if unit.source.expressivity is None else unit.source.expressivity
            units.append(Unit(unit.chain, "palm", unit.group, own.apply(ctrl[unit.chain].neutral_params[1]),
                               palm_direction("inward", side)))
    for _ in range(2):  # the postures change a little with the targets: a second look
        gaps = [min(run_alone(ctrl[u.chain], [v for v in units if v.chain == u.chain], horizon, dt).side_gaps(midline))
                for u in (right, left)]
        shift = MEETING_GAP - min(gaps)
        if shift <= 1e-3:
            break
        right.target, left.target = right.target + [shift, 0.0, 0.0], left.target - [shift, 0.0, 0.0]
    right.midline = left.midline = midline
