"""The volumes of the body: the fixed torso and head as ellipsoids, the limbs as capsules.

The same shapes are drawn by the renderer and checked by the controllers, so
that what the loops keep out of the body is what a viewer sees:

* the fixed body (:func:`body_ellipsoids`): head, neck, shoulder girdle,
  chest, abdomen, pelvis and legs, axis-aligned ellipsoids scaled with the
  body height;
* the limbs (:data:`LIMB_CAPSULES`): upper arm, forearm and hand of each arm,
  capsules between two bones with a radius at each end.

:func:`ellipsoid_gap` gives a conservative signed distance of points to the
ellipsoids (negative inside); :func:`limb_intrusions` measures, frame by
frame, how deep each limb's axis goes into a core of the body.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .body import LANDMARK_FRACTIONS, Character
from .arm import REFERENCE_HEIGHT, SIDES

__all__ = [
    "REFERENCE_HEIGHT",
    "Ellipsoid",
    "body_ellipsoids",
    "OBSTACLE_PARTS",
    "LimbCapsule",
    "LIMB_CAPSULES",
    "limb_capsules",
    "ellipsoid_gap",
    "EllipsoidStack",
    "stack_ellipsoids",
    "segment_gap",
    "capsule_contact",
    "limb_intrusions",
    "CORE_MARGIN",
]

# REFERENCE_HEIGHT (of :mod:`~asmm.character.arm`, re-exported): the body height [m] at which the
# shapes below are written; they scale with the height.


@dataclass(frozen=True)
class Ellipsoid:
    """An axis-aligned ellipsoid of the fixed body.

    Attributes
    ----------
    name : str
    centre : ndarray of shape (3,) [m]
    radii : ndarray of shape (3,) [m]
        Semi-axes along x, y, z.
    material : str
        What it is drawn as ("skin", "shirt", ...).
    """

    name: str
    centre: np.ndarray
    radii: np.ndarray
    material: str


#: (name, centre, radii, material) at REFERENCE_HEIGHT, the head's height taken from the landmarks (``hc``).
_PARTS = (
    ("head", (0.0, 0.010, -0.004), (0.076, 0.094, 0.112), "skin"),
    ("hair", (0.0, -0.016, 0.026), (0.081, 0.094, 0.092), "hair"),
    ("nose", (0.0, 0.098, -0.016), (0.012, 0.018, 0.022), "skin"),
    ("right eye", (0.030, 0.083, 0.012), (0.011, 0.012, 0.008), "eyes"),
    ("left eye", (-0.030, 0.083, 0.012), (0.011, 0.012, 0.008), "eyes"),
    ("right ear", (0.074, 0.004, -0.008), (0.012, 0.022, 0.030), "skin"),
    ("left ear", (-0.074, 0.004, -0.008), (0.012, 0.022, 0.030), "skin"),
    ("neck", None, (0.050, 0.050, 0.080), "skin"),
    ("shoulder girdle", (0.0, -0.008, 1.395), (0.212, 0.088, 0.068), "shirt"),
    ("chest", (0.0, 0.000, 1.240), (0.168, 0.112, 0.215), "shirt"),
    ("abdomen", (0.0, -0.002, 1.055), (0.146, 0.100, 0.160), "shirt"),
    ("pelvis", (0.0, -0.008, 0.925), (0.165, 0.108, 0.112), "trousers"),
    ("right thigh", (0.092, 0.004, 0.600), (0.080, 0.086, 0.310), "trousers"),
    ("left thigh", (-0.092, 0.004, 0.600), (0.080, 0.086, 0.310), "trousers"),
    ("right shin", (0.095, 0.000, 0.275), (0.058, 0.064, 0.255), "trousers"),
    ("left shin", (-0.095, 0.000, 0.275), (0.058, 0.064, 0.255), "trousers"),
    ("right foot", (0.097, 0.045, 0.035), (0.048, 0.125, 0.038), "shoes"),
    ("left foot", (-0.097, 0.045, 0.035), (0.048, 0.125, 0.038), "shoes"),
)
_ON_THE_HEAD = {"head", "hair", "nose", "right eye", "left eye", "right ear", "left ear"}

#: The parts the arms must keep out of: the torso, the neck and the head.
OBSTACLE_PARTS = ("head", "neck", "shoulder girdle", "chest", "abdomen", "pelvis")


def body_ellipsoids(height: float = REFERENCE_HEIGHT, parts=None) -> list:
    """The fixed body of a character of ``height`` [m], as :class:`Ellipsoid` s.

    Parameters
    ----------
    height : float
        Body height [m].
    parts : iterable of str, optional
        Names to keep (all by default), e.g. :data:`OBSTACLE_PARTS`.

    Examples
    --------
    >>> [e.name for e in body_ellipsoids(parts=("head", "chest"))]
    ['head', 'chest']
    """
    s = height / REFERENCE_HEIGHT
    chin, top = LANDMARK_FRACTIONS["chin"] * height, LANDMARK_FRACTIONS["head_top"] * height
    head_centre = 0.5 * (chin + top) / s
    keep = None if parts is None else set(parts)
    out = []
    for name, centre, radii, material in _PARTS:
        if keep is not None and name not in keep:
            continue
        if name == "neck":
            centre = (0.0, -0.005, chin / s - 0.03)
        elif name in _ON_THE_HEAD:
            centre = (centre[0], centre[1], head_centre + centre[2])
        out.append(Ellipsoid(name, np.array(centre) * s, np.array(radii) * s, material))
    return out


@dataclass(frozen=True)
class LimbCapsule:
    """A limb drawn as a capsule between two bones, with a radius at each end [m] (at REFERENCE_HEIGHT).

    ``attached`` names the body parts the limb grows out of, which it may overlap.
    """

    name: str
    start: str
    end: str
    start_radius: float
    end_radius: float
    attached: tuple = ()

    def radii(self, height: float) -> tuple:
        """(start, end) radius [m] for a body of ``height`` [m]."""
        s = height / REFERENCE_HEIGHT
        return self.start_radius * s, self.end_radius * s

    def obstacles(self, body) -> list:
        """The volumes of ``body`` this limb must keep out of: all but those it grows out of."""
        return [e for e in body if e.name not in self.attached]


def limb_capsules(side: str) -> tuple:
    """The upper arm, forearm and hand of ``side`` as :class:`LimbCapsule` s (bone names of :class:`Character`)."""
    return (
        LimbCapsule(f"{side} upper arm", f"{side}_shoulder", f"{side}_elbow", 0.047, 0.037, ("shoulder girdle",)),
        LimbCapsule(f"{side} forearm", f"{side}_elbow", f"{side}_wrist", 0.036, 0.027),
        LimbCapsule(f"{side} hand", f"{side}_wrist", f"{side}_middle1", 0.030, 0.030),
    )


#: The limb capsules of both arms.
LIMB_CAPSULES = tuple(c for side in SIDES for c in limb_capsules(side))

#: How much smaller than the drawn body the core is that :func:`limb_intrusions` checks [m]:
#: a limb grazing the drawn surface is not "inside".
CORE_MARGIN = 0.015


class EllipsoidStack(NamedTuple):
    """Ellipsoids as arrays, for :func:`ellipsoid_gap` called again and again on the same ones.

    Attributes
    ----------
    centres, radii : ndarray of shape (m, 3) [m]
    inner : ndarray of shape (m,) [m]
        The smallest semi-axis of each (the gap at its centre is ``-inner``).
    """

    centres: np.ndarray
    radii: np.ndarray
    inner: np.ndarray


def stack_ellipsoids(ellipsoids) -> EllipsoidStack:
    """The :class:`EllipsoidStack` of a sequence of :class:`Ellipsoid` (returned as is when it is one)."""
    if isinstance(ellipsoids, EllipsoidStack):
        return ellipsoids
    centres = np.array([e.centre for e in ellipsoids], dtype=np.float64).reshape(-1, 3)
    radii = np.array([e.radii for e in ellipsoids], dtype=np.float64).reshape(-1, 3)
    return EllipsoidStack(centres, radii, radii.min(axis=1, initial=np.inf))


#: The outward direction given at an ellipsoid's centre, where there is none.
_UP = np.array([0.0, 0.0, 1.0])


def ellipsoid_gap(points, ellipsoids) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance of points to ellipsoids (first order), and the outward direction.

    With ``y = (p - c) / r`` for an ellipsoid of semi-axes ``r`` about ``c``,
    the gap is ``(|y| - 1) / |grad |y||``, the first-order distance to the
    surface ``|y| = 1``: exact for a sphere and on the surface, negative inside.

    Parameters
    ----------
    points : array_like of shape (..., 3) [m]
    ellipsoids : sequence of Ellipsoid or EllipsoidStack

    Returns
    -------
    gap : ndarray of shape (..., m) [m]
    normal : ndarray of shape (..., m, 3)
        Unit gradient of ``|y|``: the direction that leaves each ellipsoid fastest.
    """
    p = np.asarray(points, dtype=np.float64)
    centres, radii, inner = stack_ellipsoids(ellipsoids)  # (m, 3), (m, 3), (m,)
    y = (p[..., None, :] - centres) / radii  # (..., m, 3)
    norm = np.sqrt(np.einsum("...i,...i->...", y, y))
    grad = y / radii / np.maximum(norm, 1e-12)[..., None]  # grad |y|, 1/m
    length = np.sqrt(np.einsum("...i,...i->...", grad, grad))
    safe = np.maximum(length, 1e-12)
    gap = np.where(length > 1e-12, (norm - 1.0) / safe, -inner)
    normal = np.where(length[..., None] > 1e-12, grad / safe[..., None], _UP)
    return gap, normal


def segment_gap(start, end, start_radius, end_radius, ellipsoids, samples: int = 9) -> np.ndarray:
    """Smallest clearance between capsules and ellipsoids: the gap of the axis minus the radius there.

    The axis is sampled at ``samples`` evenly spaced points, the radius
    interpolated between the ends.

    Parameters
    ----------
    start, end : array_like of shape (..., 3) [m]
    start_radius, end_radius : float [m]
    ellipsoids : sequence of Ellipsoid or EllipsoidStack

    Returns
    -------
    ndarray of shape (...,) [m]
        Negative where the capsule enters an ellipsoid.
    """
    t = np.linspace(0.0, 1.0, samples)
    a, b = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    points = a[..., None, :] + t[:, None] * (b - a)[..., None, :]  # (..., samples, 3)
    gap, _ = ellipsoid_gap(points, ellipsoids)  # (..., samples, m)
    radius = start_radius + t * (end_radius - start_radius)
    return (gap.min(axis=-1) - radius).min(axis=-1)


def capsule_contact(a, b) -> tuple[float, np.ndarray]:
    """Signed distance between two capsules, and the direction that opens it.

    Parameters
    ----------
    a, b : tuple of (start (3,), end (3,), start radius, end radius)
        Each capsule's axis [m] and its radius at either end [m] (interpolated between them).

    Returns
    -------
    gap : float
        Distance between the surfaces at the axes' nearest points [m]; negative where they overlap.
    normal : ndarray of shape (3,)
        Unit vector from ``b``'s nearest axis point to ``a``'s: moving ``a`` along it opens the gap.

    Examples
    --------
    >>> gap, normal = capsule_contact(([0, 0, 0], [0, 1, 0], 0.1, 0.1), ([0.5, 0, 0], [0.5, 1, 0], 0.1, 0.1))
    >>> round(gap, 3), normal.tolist()
    (0.3, [-1.0, 0.0, 0.0])
    """
    (p0, p1, ra0, ra1), (q0, q1, rb0, rb1) = a, b
    p0, p1, q0, q1 = (np.asarray(x, dtype=np.float64) for x in (p0, p1, q0, q1))
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    aa, ee, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    # the nearest points of two segments (Ericson, Real-Time Collision Detection, 2005, section 5.1.9)
    if aa <= 1e-12 and ee <= 1e-12:
        s = t = 0.0
    elif aa <= 1e-12:
        s, t = 0.0, min(max(f / ee, 0.0), 1.0)
    else:
        c = float(d1 @ r)
        if ee <= 1e-12:
            s, t = min(max(-c / aa, 0.0), 1.0), 0.0
        else:
            bb = float(d1 @ d2)
            denominator = aa * ee - bb * bb
            s = min(max((bb * f - c * ee) / denominator, 0.0), 1.0) if denominator > 1e-12 else 0.0
            t = (bb * s + f) / ee
            if t < 0.0:
                s, t = min(max(-c / aa, 0.0), 1.0), 0.0
            elif t > 1.0:
                s, t = min(max((bb - c) / aa, 0.0), 1.0), 1.0
    between = (p0 + s * d1) - (q0 + t * d2)
    distance = float(np.sqrt(between @ between))
    if distance > 1e-9:
        normal = between / distance
    else:  # the axes meet: any direction across a's axis
        normal = np.cross(d1, [0.0, 0.0, 1.0]) if aa > 1e-12 else np.array([1.0, 0.0, 0.0])
        normal = normal / np.linalg.norm(normal) if np.linalg.norm(normal) > 1e-9 else np.array([1.0, 0.0, 0.0])
    radius = (ra0 + s * (ra1 - ra0)) + (rb0 + t * (rb1 - rb0))
    return distance - radius, normal


def limb_intrusions(character: Character, bone_frames: dict, margin: float = CORE_MARGIN) -> dict:
    """How deep each arm limb goes into the body's core, frame by frame.

    The core is :data:`OBSTACLE_PARTS` with every semi-axis ``margin``
    smaller than drawn; a limb is inside at a frame when its axis comes
    within its own radius of the core.

    Parameters
    ----------
    character : Character
    bone_frames : dict of bone name to ndarray of shape (T, 4, 4)
        As :meth:`Character.bone_frames` gives (e.g. ``motion.bone_frames()``).
    margin : float
        How much smaller the core is than the drawn body [m].

    Returns
    -------
    dict of limb name to ndarray of shape (T,)
        Depth [m], positive where the limb is inside; the hands are left out
        (a hand may touch the body at a contact place).
    """
    core = [Ellipsoid(e.name, e.centre, np.maximum(e.radii - margin, 1e-3), e.material)
            for e in body_ellipsoids(character.height, OBSTACLE_PARTS)]
    out = {}
    for limb in LIMB_CAPSULES:
        if limb.name.endswith("hand"):
            continue
        a = bone_frames[limb.start][..., :3, 3]
        b = bone_frames[limb.end][..., :3, 3]
        out[limb.name] = -segment_gap(a, b, *limb.radii(character.height), limb.obstacles(core))
    return out
