"""The moving items of a frame: limbs, joints and palms, target markers and wrist trails, as shaded polygons.

Every segment of an arm or a finger is a tapered capsule (two discs and
their common tangents, radius following the perspective), shaded in the
nested bands of :data:`~asmm.render.shading.BANDS` from the Lambert term of
the cylinder normals, from a darker outline to a highlight shifted towards
the light; shoulders and elbows are shaded discs, the palm is the convex
outline of a slab through the wrist and the knuckles, in the lighter
``"palm"`` colour when its palm side faces the eye and in the skin colour
when the back of the hand does, so that the hand's orientation reads.  Target markers are
translucent spheres, the wrist trails thin quads fading with age.

Each item carries a depth (for the painter's algorithm), a drawing order
within its group of bands, and three world sample points at which
:class:`~asmm.render.scene.FrameRenderer` tests whether it lies behind the
fixed body.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..character.arm import SIDES
from ..character.body import Character
from ..character.hand import FINGER_NAMES, HAND_BREADTH_FRACTION, PALM_NORMALS
from ..character.volumes import limb_capsules
from ..errors import InvalidInputError
from .camera import REFERENCE_HEIGHT, Camera
from .outlines import N_VERTICES, capsule_polygons, convex_hull, pad_polygon
from .shading import BANDS, COLOURS, LIGHT_DIRECTION, band_colours, shade

__all__ = ["ARM_PIECES", "Items", "LimbPainter"]


@dataclass(frozen=True)
class _Segment:
    start: str       # bone name
    end: str | None  # bone name, or None for the end site of ``start``
    r0: float        # radius at the start [m] (for the reference height)
    r1: float        # radius at the end [m]
    colour: str
    pieces: int = 1  # drawn as this many consecutive capsules, each tested against the fixed body on its own


#: Pieces each upper arm and forearm is cut into for the depth test against the fixed body.
ARM_PIECES = 4

_FINGER_SCALE = {"thumb": 1.0, "index": 1.0, "middle": 1.03, "ring": 0.96, "little": 0.86}


def _segments(character: Character) -> list:
    names = {b.name for b in character.bones}
    out = []
    for side in SIDES:
        upper_arm, forearm, _ = limb_capsules(side)  # the hand is drawn as a palm and fingers
        for limb in (upper_arm, forearm):
            out.append(_Segment(limb.start, limb.end, limb.start_radius, limb.end_radius, "shirt", ARM_PIECES))
        for finger in FINGER_NAMES:
            k = _FINGER_SCALE[finger]
            if finger == "thumb":
                radii = ((0.016, 0.0125), (0.0120, 0.0105), (0.0105, 0.0088))
            else:
                radii = ((0.0098 * k, 0.0088 * k), (0.0088 * k, 0.0080 * k), (0.0080 * k, 0.0070 * k))
            bones = [f"{side}_{finger}{i}" for i in (1, 2, 3)]
            for i, (r0, r1) in enumerate(radii):
                end = bones[i + 1] if i < 2 else None
                out.append(_Segment(bones[i], end, r0, r1, "skin"))
    missing = {s.start for s in out} - names
    if missing:
        raise InvalidInputError(f"character has no bones {sorted(missing)}")
    return out


def limb_segments(character: Character) -> list:
    """The tapered capsules the arms and fingers are drawn as, for other views of the same figure.

    Returns
    -------
    list of (start bone, end bone or None for the limb tip, start radius, end radius, colour name)
        Radii [m] at :data:`~asmm.character.volumes.REFERENCE_HEIGHT`; colours are keys of
        :data:`~asmm.render.shading.COLOURS`.
    """
    return [(g.start, g.end, g.r0, g.r1, g.colour) for g in _segments(character)]


#: Joint discs: bone, radius [m], colour.
_JOINTS = [(f"{side}_{bone}", r, "shirt") for side in SIDES for bone, r in (("shoulder", 0.052), ("elbow", 0.039))]


class Items:
    """Drawing items collected for one frame: polygons with colours and sample points for depth tests."""

    def __init__(self):
        self.polys, self.face, self.edge, self.width, self.depth, self.order, self.samples = [], [], [], [], [], [], []

    def add(self, polys, face, edge, width, depth, order, samples):
        """Add ``n`` items (nothing if ``polys`` is empty).

        Parameters
        ----------
        polys : ndarray of shape (n, N_VERTICES, 2)
            Outlines [px], ``y`` down.
        face, edge : array_like broadcasting to (n, 4)
            Fill and outline colours, RGBA in 0..1.
        width : array_like broadcasting to (n,)
            Outline widths [px].
        depth : array_like broadcasting to (n,)
            Distance along the viewing direction [m]; the farthest is drawn first.
        order : array_like broadcasting to (n,)
            Drawing order among items of equal depth (the bands of one capsule).
        samples : ndarray of shape (n, 3, 3)
            Three world points [m] of each item for the test against the fixed body.
        """
        n = len(polys)
        if n == 0:
            return
        self.polys.append(polys)
        self.face.append(np.broadcast_to(face, (n, 4)))
        self.edge.append(np.broadcast_to(edge, (n, 4)))
        self.width.append(np.broadcast_to(width, (n,)))
        self.depth.append(np.broadcast_to(depth, (n,)))
        self.order.append(np.broadcast_to(order, (n,)))
        self.samples.append(samples)

    def arrays(self):
        """Everything collected, concatenated: polys, face, edge, width, depth, order, samples (see :meth:`add`).

        A pose always gives limbs to draw, so there is at least one item.
        """
        return (np.concatenate(self.polys), np.concatenate(self.face), np.concatenate(self.edge),
                np.concatenate(self.width), np.concatenate(self.depth), np.concatenate(self.order),
                np.concatenate(self.samples))


class LimbPainter:
    """Builds the moving items of the frames of one character seen by one camera.

    Parameters
    ----------
    character : Character
    camera : Camera
    px : float
        Size of a pixel of a 480-pixel-high image in this image's pixels (image height / 480):
        the minimum radii and the outline widths are given for that height.
    """

    def __init__(self, character: Character, camera: Camera, px: float):
        self.character = character
        self.camera = camera
        self.scale = character.height / REFERENCE_HEIGHT
        self._px = px
        self._segments = _segments(character)
        self._pieces = np.array([g.pieces for g in self._segments])

    def positions(self, frames) -> dict:
        """World positions [m], shape (3,), of every bone, and of each limb tip under ``"<bone>:end"``.

        ``frames`` maps bone names to world frames, shape (4, 4) (see :meth:`Character.bone_frames`).
        """
        pos = {name: f[:3, 3] for name, f in frames.items()}
        pos.update({name + ":end": tip for name, tip in self.character.limb_tips(frames).items()})
        return pos

    def items(self, frames, pos, targets=(), trails=()) -> Items:
        """The items of one frame: limbs, joints and palms, then target markers, then trails.

        Parameters
        ----------
        frames : dict of bone name to ndarray of shape (4, 4)
            World frames of every bone.
        pos : dict
            :meth:`positions` of ``frames``.
        targets : sequence of (position (3,), side, reached)
            Target markers [m]; ``side`` is "right" or "left".
        trails : sequence of (points (n, 3), side)
            Recent wrist positions, oldest first [m].
        """
        items = Items()
        self._limb_items(items, frames, pos)
        self._target_items(items, targets)
        self._trail_items(items, trails)
        return items

    def _limb_items(self, items, frames, pos):
        s = self.scale
        segs = self._segments
        a3 = np.array([pos[g.start] for g in segs])
        b3 = np.array([pos[g.end] if g.end is not None else pos[g.start + ":end"] for g in segs])
        r0 = np.array([g.r0 for g in segs]) * s
        r1 = np.array([g.r1 for g in segs]) * s
        base = np.array([COLOURS[g.colour] for g in segs])
        self._add_capsules(items, a3, b3, r0, r1, base, pieces=self._pieces)
        # joints
        j3 = np.array([pos[name] for name, _, _ in _JOINTS])
        jr = np.array([r for _, r, _ in _JOINTS]) * s
        jbase = np.array([COLOURS[c] for _, _, c in _JOINTS])
        self._add_spheres(items, j3, jr, jbase)
        # palms
        for side in SIDES:
            self._add_palm(items, frames, pos, side)

    def _add_capsules(self, items, a3, b3, r0, r1, base, alpha=1.0, pieces=None):
        """Add tapered capsules (n) from ``a3`` to ``b3`` [m] of radii ``r0``, ``r1`` [m].

        A capsule of ``pieces[i] > 1`` is cut along its axis into that many
        capsules, shaded and sorted as the whole one (so they join without a
        seam) but each with its own sample points, so that the part of a limb
        in front of the fixed body is drawn in front of it and the part behind
        it hidden.
        """
        cam, px = self.camera, self._px
        mid = 0.5 * (a3 + b3)
        axis_vec = b3 - a3
        axis = axis_vec / np.maximum(np.linalg.norm(axis_vec, axis=1, keepdims=True), 1e-12)
        view = cam.position - mid
        view /= np.linalg.norm(view, axis=1, keepdims=True)
        n_c = view - np.einsum("ni,ni->n", view, axis)[:, None] * axis
        n_norm = np.linalg.norm(n_c, axis=1, keepdims=True)
        n_c = np.where(n_norm > 1e-6, n_c / np.maximum(n_norm, 1e-12), view)
        across = np.cross(axis, n_c)
        across /= np.maximum(np.linalg.norm(across, axis=1, keepdims=True), 1e-12)
        lc, lb = n_c @ LIGHT_DIRECTION, across @ LIGHT_DIRECTION
        across = np.where((lb < 0)[:, None], -across, across)
        theta = np.clip(np.arctan2(np.abs(lb), lc), 0.0, 1.1)
        across_xy = across @ cam.basis[:2].T * np.array([1.0, -1.0])
        across_xy /= np.maximum(np.linalg.norm(across_xy, axis=1, keepdims=True), 1e-9)
        sigma = np.sin(theta)
        colours = band_colours(base, n_c, across, sigma, view)
        shift = sigma[:, None] * across_xy
        first = last = parent = np.arange(len(a3))  # each capsule's first and last piece, and each piece's capsule
        if pieces is not None and np.any(pieces > 1):
            parent = np.repeat(parent, pieces)
            last = np.cumsum(pieces) - 1
            first = last + 1 - pieces
            k = np.arange(len(parent)) - first[parent]
            t0, t1 = (k / pieces[parent])[:, None], ((k + 1) / pieces[parent])[:, None]
            a3, b3 = a3[parent] + t0 * axis_vec[parent], a3[parent] + t1 * axis_vec[parent]
            r0, r1 = r0[parent] + t0[:, 0] * (r1 - r0)[parent], r0[parent] + t1[:, 0] * (r1 - r0)[parent]
            colours, shift, base = colours[:, parent], shift[parent], base[parent]
        xy, depth = cam.project(np.stack([a3, b3]))
        mean_depth = (0.5 * (depth[0][first] + depth[1][last]))[parent]  # the whole capsule's, from its ends
        pr0 = np.maximum(cam.focal * r0 / depth[0], 0.7 * px)
        pr1 = np.maximum(cam.focal * r1 / depth[1], 0.7 * px)
        samples = np.stack([0.85 * a3 + 0.15 * b3, 0.5 * (a3 + b3), 0.15 * a3 + 0.85 * b3], axis=1)
        n, k_bands = len(a3), len(BANDS)
        off = ((1.0 - BANDS)[:, None, None] * shift[None]).reshape(-1, 2)
        p0 = np.tile(xy[0], (k_bands, 1)) + off * np.tile(pr0, k_bands)[:, None]
        p1 = np.tile(xy[1], (k_bands, 1)) + off * np.tile(pr1, k_bands)[:, None]
        polys = capsule_polygons(p0, p1, np.outer(BANDS, pr0).ravel(), np.outer(BANDS, pr1).ravel())
        self._add_bands(items, polys, colours, base, alpha, mean_depth, samples, n)

    def _add_bands(self, items, polys, colours, base, alpha, depth, samples, n):
        """Add the shading bands (outermost first, ``n`` items each) of capsules or discs."""
        k_bands = len(BANDS)
        face = np.empty((k_bands * n, 4))
        face[:, :3] = colours.reshape(-1, 3)
        face[:, 3] = alpha
        edge = face.copy()
        edge[:n, :3] = base * 0.38
        width = np.zeros(k_bands * n)
        width[:n] = 1.1 * self._px
        order = np.repeat(np.arange(k_bands), n)
        items.add(polys, face, edge, width, np.tile(depth, k_bands), order, np.tile(samples, (k_bands, 1, 1)))

    def _add_spheres(self, items, c3, r, base, alpha=1.0):
        cam, px = self.camera, self._px
        xy, depth = cam.project(c3)
        pr = np.maximum(cam.focal * r / depth, 0.7 * px)
        view = cam.position - c3
        view /= np.linalg.norm(view, axis=1, keepdims=True)
        towards = LIGHT_DIRECTION - (view @ LIGHT_DIRECTION)[:, None] * view
        lt = np.linalg.norm(towards, axis=1)
        across = towards / np.maximum(lt, 1e-9)[:, None]
        across_xy = (across @ cam.basis[:2].T) * np.array([1.0, -1.0])
        across_xy /= np.maximum(np.linalg.norm(across_xy, axis=1, keepdims=True), 1e-9)
        theta = np.clip(np.arctan2(lt, view @ LIGHT_DIRECTION), 0.0, 1.1)
        sigma = np.sin(theta)
        colours = band_colours(base, view, across, sigma, view)
        shift = sigma[:, None] * across_xy
        samples = np.repeat(c3[:, None], 3, axis=1)
        n, k_bands = len(c3), len(BANDS)
        offset = (1.0 - BANDS)[:, None, None] * (shift * pr[:, None])[None]
        centre = np.tile(xy, (k_bands, 1)) + offset.reshape(-1, 2)
        radius = np.outer(BANDS, pr).ravel()
        polys = capsule_polygons(centre, centre, radius, radius)
        self._add_bands(items, polys, colours, base, alpha, depth, samples, n)

    def _add_palm(self, items, frames, pos, side):
        cam, s, px = self.camera, self.scale, self._px
        wrist = frames[f"{side}_wrist"]
        rot, w = wrist[:3, :3], wrist[:3, 3]
        thumb_side = rot[:, 1]
        normal = rot @ np.array(PALM_NORMALS[side])
        breadth = HAND_BREADTH_FRACTION * self.character.height
        k_index, k_middle = pos[f"{side}_index1"], pos[f"{side}_middle1"]
        k_ring, k_little = pos[f"{side}_ring1"], pos[f"{side}_little1"]
        towards_fingers = -rot[:, 2]
        outline3 = np.array([
            w + 0.30 * breadth * thumb_side + 0.01 * s * towards_fingers,
            k_index + 0.10 * breadth * thumb_side - 0.004 * s * towards_fingers,
            k_index + 0.010 * s * towards_fingers,
            k_middle + 0.010 * s * towards_fingers,
            k_ring + 0.010 * s * towards_fingers,
            k_little + 0.008 * s * towards_fingers,
            k_little - 0.12 * breadth * thumb_side - 0.006 * s * towards_fingers,
            w - 0.34 * breadth * thumb_side + 0.015 * s * towards_fingers,
        ])
        half = 0.0125 * s
        slab = np.concatenate([outline3 + half * normal, outline3 - half * normal])
        xy, _ = cam.project(slab)
        hull = pad_polygon(convex_hull(xy))
        centre3 = outline3.mean(axis=0)
        view = cam.position - centre3
        view /= np.linalg.norm(view)
        palm_side = float(normal @ view) > 0.0  # the palm faces the eye, else the back of the hand
        n = normal if palm_side else -normal
        skin = np.array(COLOURS["palm" if palm_side else "skin"])
        facing = abs(float(normal @ view))
        # edge-on palms show the side of the slab: blend the face normal with the view direction
        n_vis = facing * n + (1.0 - facing) * view
        n_vis /= np.linalg.norm(n_vis)
        col = shade(skin, n_vis, view)
        face = np.append(col, 1.0)
        edge = np.append(np.array(COLOURS["skin"]) * 0.38, 1.0)
        depth_c = float(cam.project(centre3)[1])
        samples = np.stack([0.5 * (w + centre3), centre3, 0.5 * (centre3 + k_middle)])[None]
        items.add(hull[None], face, edge, 1.1 * px, depth_c, 0, samples)
        # a lighter inner patch on the visible face gives the palm some volume
        if facing > 0.35:
            xy_in, _ = cam.project(0.6 * outline3 + 0.4 * centre3 + half * n)
            lit = shade(skin, n, view, lambert_scale=1.15)
            patch = 0.6 * np.asarray(lit) + 0.4 * col
            items.add(pad_polygon(convex_hull(xy_in))[None], np.append(patch, 1.0), np.append(patch, 1.0), 0.0,
                      depth_c, 1, samples)

    def _target_items(self, items, targets):
        cam, s, px = self.camera, self.scale, self._px
        for position, side, reached in targets:
            c3 = np.asarray(position, dtype=float)[None]
            xy, depth = cam.project(c3)
            r = max(cam.focal * 0.036 * s / depth[0], 2.5 * px)
            base = np.array(COLOURS[side])
            samples = np.repeat(c3[:, None], 3, axis=1)
            fill = np.append(base, 0.42 if reached else 0.22)
            ring = np.append(base * 0.8, 0.95)
            poly = capsule_polygons(xy, xy, np.array([r]), np.array([r]))
            items.add(poly, fill, ring, (2.2 if reached else 1.5) * px, depth, 0, samples)
            glint = xy + np.array([[0.35 * r, -0.35 * r]])
            poly = capsule_polygons(glint, glint, np.array([0.22 * r]), np.array([0.22 * r]))
            items.add(poly, (1.0, 1.0, 1.0, 0.55), (1.0, 1.0, 1.0, 0.0), 0.0, depth, 1, samples)
            core = capsule_polygons(xy, xy, np.array([0.16 * r]), np.array([0.16 * r]))
            items.add(core, np.append(base * 0.8, 0.9), np.append(base, 0.0), 0.0, depth, 2, samples)

    def _trail_items(self, items, trails):
        cam, s, px = self.camera, self.scale, self._px
        for points, side in trails:
            points = np.asarray(points, dtype=float)
            if len(points) < 2:
                continue
            a3, b3 = points[:-1], points[1:]
            age = np.linspace(0.0, 1.0, len(a3) + 1)[1:]
            keep = np.linalg.norm(b3 - a3, axis=1) > 1e-3 * s
            if not keep.any():
                continue
            a3, b3, age = a3[keep], b3[keep], age[keep]
            xy, depth = cam.project(np.stack([a3, b3]))
            r = 0.0055 * s
            ra = np.maximum(cam.focal * r / depth[0], 0.8 * px)[:, None]
            rb = np.maximum(cam.focal * r / depth[1], 0.8 * px)[:, None]
            d = xy[1] - xy[0]
            normal = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
            quads = np.stack([xy[0] + ra * normal, xy[1] + rb * normal, xy[1] - rb * normal, xy[0] - ra * normal],
                             axis=1)
            polys = np.concatenate([quads, np.repeat(quads[:, -1:], N_VERTICES - 4, axis=1)], axis=1)
            face = np.concatenate([np.broadcast_to(COLOURS[side], (len(a3), 3)), 0.8 * age[:, None] ** 1.5], axis=1)
            samples = np.stack([a3, 0.5 * (a3 + b3), b3], axis=1)
            items.add(polys, face, face, 0.0, 0.5 * (depth[0] + depth[1]), 0, samples)
