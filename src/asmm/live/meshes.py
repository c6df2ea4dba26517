"""Triangle meshes of the character for the live viewer: the figure of the video, in 3D.

The shapes are those the video draws and the controllers keep apart
(:mod:`asmm.character.volumes`): the fixed body as ellipsoids, the upper arms,
forearms and hands as the limb capsules, the finger segments as the tapered
capsules of :func:`asmm.render.limbs.limb_segments`, in the colours of
:data:`asmm.render.shading.COLOURS`.

* :func:`body_meshes` gives the fixed body once, one mesh per ellipsoid.
* :class:`LimbMeshes` builds, for a pose (bone frames), the vertices of all
  the moving capsules of one colour at once, with fixed faces: the viewer
  sends new vertices each frame, never new topology.  The hand capsule is
  flattened across the palm, and its palm face has the palm's colour, so its
  orientation reads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..character.arm import SIDES
from ..character.body import Character
from ..character.hand import PALM_NORMALS
from ..character.volumes import REFERENCE_HEIGHT, body_ellipsoids, limb_capsules
from ..render.limbs import limb_segments
from ..render.shading import COLOURS

__all__ = ["Mesh", "body_meshes", "LimbMeshes", "unit_sphere", "colour_u8", "PALM_THICKNESS"]

#: Thickness of the hand across the palm, as a share of its breadth (the capsule's diameter).
PALM_THICKNESS = 0.45
#: The palm's patch: its radius, its shift towards the palm and its thickness, as shares of the hand's radius
#: (its face lies 0.46 of the radius out, just beyond the hand's 0.45).
_PALM_PATCH = (0.8, 0.3, 0.2)


@dataclass(frozen=True)
class Mesh:
    """Vertices (V, 3) [m], faces (F, 3) and an RGB colour (0..255) of one mesh."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    colour: tuple


def colour_u8(name: str) -> tuple:
    """A colour of :data:`~asmm.render.shading.COLOURS` as 0..255 integers."""
    return tuple(int(round(255 * c)) for c in COLOURS[name])


def unit_sphere(n_lat: int = 10, n_lon: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """A UV sphere of radius 1: vertices (V, 3) and faces (F, 3), counter-clockwise seen from outside."""
    lat = np.linspace(-np.pi / 2, np.pi / 2, n_lat + 1)
    lon = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    vertices = np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], axis=-1).reshape(-1, 3)
    return vertices, _ring_faces(n_lat + 1, n_lon)


def _ring_faces(n_rings: int, n_lon: int) -> np.ndarray:
    """Faces joining consecutive rings of ``n_lon`` vertices each (ring-major order)."""
    i, j = np.meshgrid(np.arange(n_rings - 1), np.arange(n_lon), indexing="ij")
    a = i * n_lon + j
    b = i * n_lon + (j + 1) % n_lon
    c = a + n_lon
    d = b + n_lon
    return np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])


def body_meshes(height: float = REFERENCE_HEIGHT) -> list:
    """The fixed body of a character of ``height`` [m]: one :class:`Mesh` per ellipsoid of
    :func:`~asmm.character.volumes.body_ellipsoids`, coloured by its material.

    Examples
    --------
    >>> meshes = body_meshes()
    >>> meshes[0].name, meshes[0].colour
    ('head', (237, 186, 148))
    """
    vertices, faces = unit_sphere(14, 24)
    return [Mesh(e.name, vertices * e.radii + e.centre, faces, colour_u8(e.material)) for e in body_ellipsoids(height)]


class LimbMeshes:
    """The moving capsules of the character, one mesh per colour, posed from bone frames.

    Parameters
    ----------
    character : Character
    n_lat : int
        Rings of each half of a capsule (even).
    n_lon : int
        Vertices around a ring.

    Attributes
    ----------
    colours : tuple of str
        The colour names, one mesh each (``"shirt"``, ``"skin"``).
    faces : dict of colour name to ndarray (F, 3)
    """

    def __init__(self, character: Character, n_lat: int = 4, n_lon: int = 12):
        self.character = character
        s = character.height / REFERENCE_HEIGHT
        caps = []  # (start bone, end bone or None, r0, r1, colour, palm side or None)
        for side in SIDES:
            upper_arm, forearm, hand = limb_capsules(side)
            for limb in (upper_arm, forearm):
                caps.append((limb.start, limb.end, limb.start_radius, limb.end_radius, "shirt", None))
            caps.append((hand.start, hand.end, hand.start_radius, hand.end_radius, "skin", side))
        if "palm" in COLOURS:  # the palm's own colour, as the video draws it: an oval on the palm face of the hand
            caps += [(c[0], c[1], c[2], c[3], "palm", c[5]) for c in caps if c[5] is not None]
        arm_bones = {c[0] for c in caps}
        caps += [(a, b, r0, r1, colour, None) for a, b, r0, r1, colour in limb_segments(character)
                 if a not in arm_bones]
        self.colours = tuple(dict.fromkeys(c[4] for c in caps))
        self._caps = {colour: [c for c in caps if c[4] == colour] for colour in self.colours}
        # the template: a sphere cut at the equator, the lower half on the start, the upper half on the end
        lat = np.concatenate([np.linspace(-np.pi / 2, 0.0, n_lat // 2 + 1), np.linspace(0.0, np.pi / 2, n_lat // 2 + 1)])
        lon = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
        la, lo = np.meshgrid(lat, lon, indexing="ij")
        self._h = np.sin(la).ravel()
        self._c = (np.cos(la) * np.cos(lo)).ravel()
        self._s = (np.cos(la) * np.sin(lo)).ravel()
        self._end = np.repeat(np.arange(len(lat)) > n_lat // 2, n_lon)
        ring_faces = _ring_faces(len(lat), n_lon)
        n_v = len(self._h)
        self.faces = {}
        self._radii = {}
        for colour, cs in self._caps.items():
            self.faces[colour] = np.concatenate([ring_faces + k * n_v for k in range(len(cs))]).astype(np.uint32)
            self._radii[colour] = (np.array([c[2] for c in cs]) * s, np.array([c[3] for c in cs]) * s)
        self._tips = {b.name: b.end for b in character.bones if b.end is not None}

    def vertices(self, frames: dict) -> dict:
        """The vertices of each colour's mesh for one pose.

        Parameters
        ----------
        frames : dict of bone name to ndarray of shape (4, 4)
            World frames of every bone (one pose of :meth:`Character.bone_frames`).

        Returns
        -------
        dict of colour name to ndarray of shape (V, 3), float32
        """
        out = {}
        for colour, cs in self._caps.items():
            a = np.array([frames[c[0]][:3, 3] for c in cs])
            b = np.array([frames[c[1]][:3, 3] if c[1] is not None
                          else frames[c[0]][:3, :3] @ self._tips[c[0]] + frames[c[0]][:3, 3] for c in cs])
            axis = b - a
            axis /= np.maximum(np.linalg.norm(axis, axis=1, keepdims=True), 1e-12)
            # e1 across the axis: the palm normal for a hand (squashed there), any perpendicular otherwise
            ref = np.array([frames[c[0]][:3, :3] @ (PALM_NORMALS[c[5]] if c[5] else (1.0, 0.0, 0.0)) for c in cs])
            e1 = ref - np.einsum("ni,ni->n", ref, axis)[:, None] * axis
            bad = np.linalg.norm(e1, axis=1) < 1e-6
            e1[bad] = np.cross(axis[bad], [0.0, 0.0, 1.0])
            e1 /= np.maximum(np.linalg.norm(e1, axis=1, keepdims=True), 1e-12)
            e2 = np.cross(axis, e1)
            flat = np.array([PALM_THICKNESS if c[5] else 1.0 for c in cs])
            r0, r1 = self._radii[colour]
            if colour == "palm":  # smaller and flatter, pushed towards the palm so that only its face shows
                flat = flat * _PALM_PATCH[2] / PALM_THICKNESS
                a = a + _PALM_PATCH[1] * r0[:, None] * e1
                b = b + _PALM_PATCH[1] * r1[:, None] * e1
                r0, r1 = _PALM_PATCH[0] * r0, _PALM_PATCH[0] * r1
            radius = np.where(self._end, r1[:, None], r0[:, None])  # (N, V)
            centre = np.where(self._end[None, :, None], b[:, None], a[:, None])
            v = centre + radius[..., None] * (self._h[None, :, None] * axis[:, None]
                                              + (flat[:, None] * self._c[None])[..., None] * e1[:, None]
                                              + self._s[None, :, None] * e2[:, None])
            out[colour] = v.reshape(-1, 3).astype(np.float32)
        return out
