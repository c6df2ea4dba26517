"""The two arms kept apart: the forearm and hand as capsules, their gaps to the other arm and to a midline.

While the wrist tracks its plan (:class:`~asmm.character.arm_controller.ArmController`), each pair of
this arm's forearm or hand and the other arm's within :data:`~asmm.character.parameters.ARMS_MARGIN`,
and each of the two and the midline between two hands that meet, gives a *contact*: the signed gap
between their surfaces [m] (:func:`~asmm.character.volumes.capsule_contact`) and the unit normal that
opens it.  :func:`keep_apart` bends the wanted wrist velocity so that no gap closes faster than it over
:data:`~asmm.character.parameters.CONTACT_TIME` and pushes the hand off inside
:data:`~asmm.character.parameters.SKIN`.
"""

from __future__ import annotations

import numpy as np

from .arm import WRIST_FRAME
from .hand import human_finger
from .parameters import ARMS_MARGIN, CONTACT_TIME, PUSH, SKIN
from .volumes import capsule_contact, limb_capsules

__all__ = ["limb_geometry", "arm_capsules", "side_gaps", "contacts", "arm_gap", "keep_apart"]


def limb_geometry(side: str, height: float) -> tuple:
    """What the capsules of an arm's forearm and hand are made of, for :func:`arm_capsules`.

    Parameters
    ----------
    side : {"right", "left"}
    height : float
        Body height [m].

    Returns
    -------
    radii : ((float, float), (float, float))
        The forearm's and the hand's radii at their two ends [m] (:func:`~asmm.character.volumes.limb_capsules`).
    knuckle : ndarray of shape (3,)
        The middle finger's knuckle in the frame of the last wrist joint [m].
    """
    _, forearm, hand = limb_capsules(side)
    knuckle = human_finger("middle", height, side).frames(np.zeros(4))[1, :3, 3]
    return (forearm.radii(height), hand.radii(height)), knuckle


def arm_capsules(frames: np.ndarray, knuckle: np.ndarray, radii: tuple) -> tuple:
    """The forearm and the hand of an arm as capsules: two ``(start (3,), end (3,), start radius, end radius)`` [m].

    Parameters
    ----------
    frames : ndarray of shape (7, 4, 4)
        The arm's joint frames.
    knuckle, radii
        Of :func:`limb_geometry`.

    Returns
    -------
    tuple of two capsules
        The forearm from the elbow to the wrist centre, the hand from there to the knuckle.
    """
    elbow, wrist = frames[3, :3, 3], frames[WRIST_FRAME, :3, 3]
    tip = frames[-1, :3, :3] @ knuckle + frames[-1, :3, 3]
    (f0, f1), (h0, h1) = radii
    return (elbow, wrist, f0, f1), (wrist, tip, h0, h1)


def side_gaps(capsules, side: float, x: float) -> tuple:
    """How far each capsule keeps from the plane at ``x`` [m] on its arm's side, surface to plane [m].

    ``side`` is the sign of ``x`` on the arm's side of the body (+1 for the right arm); a gap is negative
    across the plane.
    """
    return tuple(min(side * (c[0][0] - x) - c[2], side * (c[1][0] - x) - c[3]) for c in capsules)


def contacts(capsules, others, midline: float | None, side: float) -> list:
    """The contacts of an arm's forearm and hand: ``(gap [m], unit normal opening it, whether it is the other arm's)``.

    One for each pair of ``capsules`` and ``others`` (the other arm's) whose bounding spheres come within
    :data:`~asmm.character.parameters.ARMS_MARGIN`, and one for each capsule and the ``midline`` plane
    (none when it is None).
    """
    out = []
    if midline is not None:
        normal = np.array([side, 0.0, 0.0])
        out.extend((gap, normal, False) for gap in side_gaps(capsules, side, midline))
    if not others:
        return out
    for own in capsules:
        middle, reach = 0.5 * (own[0] + own[1]), 0.5 * float(np.linalg.norm(own[1] - own[0])) + max(own[2], own[3])
        for other in others:
            centre = 0.5 * (other[0] + other[1])
            bound = reach + 0.5 * float(np.linalg.norm(other[1] - other[0])) + max(other[2], other[3]) + ARMS_MARGIN
            if float(np.linalg.norm(middle - centre)) < bound:
                out.append((*capsule_contact(own, other), True))
    return out


def arm_gap(found: list) -> float:
    """The smallest gap [m] to the other arm among the contacts ``found`` (of :func:`contacts`; inf when none)."""
    return min((gap for gap, _, other in found if other), default=np.inf)


def keep_apart(wanted: np.ndarray, found: list, gain: float) -> np.ndarray:
    """The wanted wrist velocity [m/s] of shape (3,) with every contact of ``found`` approached ever slower
    (its gap over :data:`~asmm.character.parameters.CONTACT_TIME`) and pushed off inside
    :data:`~asmm.character.parameters.SKIN` at ``gain`` [1/s].  A hand at rest at its target passes no
    contact of the other arm (the caller leaves them out): only the moving arm keeps off, so the resting one is
    not pushed along (two arms that both yielded pushed each other along for seconds).
    """
    for gap, normal, _ in found:
        closing = float(wanted @ normal)
        allowed = -max(gap - SKIN, 0.0) / CONTACT_TIME
        if closing < allowed:
            wanted = wanted + (allowed - closing) * normal
        if gap < SKIN:  # (at most as hard as at two skins deep: a hand far across the midline is not flung back)
            wanted = wanted + PUSH * gain * min(SKIN - gap, 3.0 * SKIN) * normal
    return wanted
