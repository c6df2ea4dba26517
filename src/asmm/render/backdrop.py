"""The backdrop of the character video: sky, floor, the fixed body and the soft shadows on the floor.

The static layers (:func:`static_layers`) are computed once per camera and
body height and cached: a backdrop (a vertical gradient), a floor (a checker
in perspective fading into the distance), and the fixed part of the body
(legs, hips, torso, neck and head made of the ellipsoids of
:func:`~asmm.character.volumes.body_ellipsoids`, standing on the floor),
ray-traced per pixel with Lambert, hemisphere and specular lighting, 2x2
supersampled, with a per-pixel depth map.

The soft shadows of the limbs are added per frame (:func:`paint_background`):
the arm, forearm and hand capsules (:func:`arm_shadow_capsules`) are
projected onto ``z = 0`` along the light, with a penumbra that widens with
the height above the floor.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..character.arm import SIDES
from ..character.volumes import body_ellipsoids
from .camera import REFERENCE_HEIGHT, Camera
from .shading import COLOURS, LIGHT_DIRECTION, shade

__all__ = ["StaticLayers", "static_layers", "arm_shadow_capsules", "paint_background"]

#: Shadow darkness on the floor (0..1).
_SHADOW_STRENGTH = 0.42


def _shadow_capsules_static(height: float) -> np.ndarray:
    """Capsules (x0, y0, z0, x1, y1, z1, r) standing for the fixed body in the floor shadow."""
    s = height / REFERENCE_HEIGHT
    caps = [
        (0.0, 0.0, 0.95, 0.0, 0.0, 1.38, 0.15),
        (-0.13, 0.0, 1.40, 0.13, 0.0, 1.40, 0.07),
        (0.0, 0.01, 1.60, 0.0, 0.01, 1.68, 0.085),
        (0.09, 0.0, 0.30, 0.09, 0.0, 0.90, 0.08),
        (-0.09, 0.0, 0.30, -0.09, 0.0, 0.90, 0.08),
        (0.09, 0.0, 0.05, 0.09, 0.0, 0.30, 0.06),
        (-0.09, 0.0, 0.05, -0.09, 0.0, 0.30, 0.06),
    ]
    return np.array(caps) * s


def _ray_ellipsoids(origin, dirs, ellipsoids):
    """Nearest hit of rays (…, 3) with a union of axis-aligned ellipsoids: distance (inf if none), index, normal."""
    shape = dirs.shape[:-1]
    best = np.full(shape, np.inf)
    index = np.full(shape, -1, dtype=np.int64)
    normal = np.zeros(shape + (3,))
    for k, (centre, radii, _) in enumerate(ellipsoids):
        o = (origin - centre) / radii
        d = dirs / radii
        a = np.einsum("...i,...i->...", d, d)
        b = np.einsum("...i,i->...", d, o)
        c = float(o @ o) - 1.0
        disc = b * b - a * c
        hit = disc > 0.0
        t = np.where(hit, (-b - np.sqrt(np.where(hit, disc, 0.0))) / a, np.inf)
        t = np.where(t > 0.0, t, np.inf)
        closer = t < best
        if not closer.any():
            continue
        best = np.where(closer, t, best)
        index = np.where(closer, k, index)
        p = origin + t[closer][:, None] * dirs[closer]
        n = (p - centre) / radii ** 2
        normal[closer] = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return best, index, normal


def _soft_shadow(points_xy, capsules, light=LIGHT_DIRECTION):
    """Shadow coverage 0..1 at floor points (n, 2) of 3-D capsules (m, 7) lit from ``light``.

    Each capsule is projected onto the floor along the light; the coverage
    falls from 1 to 0 across a penumbra that widens, and fades, with the
    height above the floor.  Overlapping shadows take the darkest coverage
    (they do not add up).
    """
    if len(capsules) == 0 or len(points_xy) == 0:
        return np.zeros(len(points_xy), dtype=np.float32)
    caps = np.asarray(capsules, dtype=np.float32)
    a, b, r = caps[:, 0:3], caps[:, 3:6], caps[:, 6]
    shift = (light[:2] / light[2]).astype(np.float32)
    a2 = a[:, :2] - a[:, 2:3] * shift
    b2 = b[:, :2] - b[:, 2:3] * shift
    r_eff = r / np.float32(np.sqrt(light[2]))
    seg = b2 - a2
    inv = 1.0 / np.maximum((seg * seg).sum(axis=1), 1e-12)
    px = np.asarray(points_xy, dtype=np.float32)
    rx = px[:, 0:1] - a2[None, :, 0]
    ry = px[:, 1:2] - a2[None, :, 1]
    t = np.clip((rx * seg[:, 0] + ry * seg[:, 1]) * inv, 0.0, 1.0)
    dx = rx - t * seg[:, 0]
    dy = ry - t * seg[:, 1]
    dist = np.sqrt(dx * dx + dy * dy)
    z = a[:, 2] + t * (b[:, 2] - a[:, 2])
    penumbra = 0.03 + 0.10 * z
    cover = np.clip((r_eff + 0.5 * penumbra - dist) / penumbra, 0.0, 1.0)
    cover = cover * cover * (3.0 - 2.0 * cover) / (1.0 + 0.35 * z)
    return cover.max(axis=1)


def _downsample(image, s):
    """Average ``s`` x ``s`` blocks of an (H*s, W*s, ...) array."""
    if s == 1:
        return image
    h, w = image.shape[0] // s, image.shape[1] // s
    return image.reshape(h, s, w, s, *image.shape[2:]).mean(axis=(1, 3))


@dataclass(frozen=True, eq=False)
class StaticLayers:
    """The layers of a frame that do not move, for one camera and body height (see :func:`static_layers`).

    Attributes
    ----------
    bg_lit : ndarray of shape (H, W, 3), float32
        Floor and backdrop without shadow, 0..255.
    bg : ndarray of shape (H, W, 4), uint8
        The same with the shadow of the fixed body, opaque.
    static_shadow : ndarray of shape (H, W), float32
        Shadow coverage (0..1) of the fixed body.
    floor_xy : ndarray of shape (H, W, 2), float32
        Floor point [m] seen at each pixel (NaN above the horizon).
    shadow_tint : ndarray of shape (3,), float32
        Multiplier of a full shadow.
    body_box : tuple of 4 int
        Pixel box (y0, y1, x0, x1) of the fixed body.
    body_rgb : ndarray of shape (y1 - y0, x1 - x0, 3), float32
        Colour of the fixed body in its box, premultiplied by alpha, 0..255.
    body_alpha : ndarray of shape (y1 - y0, x1 - x0, 1), float32
        Coverage (0..1) of the fixed body in its box.
    body_depth : ndarray of shape (H, W), float32
        Depth of the fixed body [m], inf where it does not cover the pixel.
    """

    bg_lit: np.ndarray
    bg: np.ndarray
    static_shadow: np.ndarray
    floor_xy: np.ndarray
    shadow_tint: np.ndarray
    body_box: tuple
    body_rgb: np.ndarray
    body_alpha: np.ndarray
    body_depth: np.ndarray


def _floor_points(camera: Camera, supersample: int):
    """Floor point (x, y) [m] seen through each pixel (sub)sample, float32 (NaN above the horizon), and the mask."""
    w, h = camera.size
    s = supersample
    xs = ((np.arange(w * s) + 0.5) / s - 0.5 * w).astype(np.float32)
    ys = ((np.arange(h * s) + 0.5) / s - 0.5 * h).astype(np.float32)
    right, up, forward = camera.basis.astype(np.float32)
    eye = camera.position
    dz = forward[2] * camera.focal + xs[None, :] * right[2] - ys[:, None] * up[2]
    down = dz < -1e-6
    t = np.where(down, -eye[2] / np.where(down, dz, -1.0), np.nan).astype(np.float32)
    out = np.empty((h * s, w * s, 2), dtype=np.float32)
    for i in range(2):
        d = forward[i] * camera.focal + xs[None, :] * right[i] - ys[:, None] * up[i]
        out[..., i] = eye[i] + t * d
    return out, down


def _shadow_box(camera: Camera, caps: np.ndarray, light=LIGHT_DIRECTION):
    """Pixel box (y0, y1, x0, x1) holding the floor shadow of capsules (m, 7), or None if it is not in view."""
    w, h = camera.size
    ends = np.concatenate([caps[:, 0:3], caps[:, 3:6]])
    ground = ends[:, :2] - ends[:, 2:3] * (light[:2] / light[2])
    margin = float(caps[:, 6].max()) / np.sqrt(light[2]) + 0.03 + 0.10 * float(ends[:, 2].max())
    lo, hi = ground.min(axis=0) - margin, ground.max(axis=0) + margin
    corners = np.array([[lo[0], lo[1], 0.0], [lo[0], hi[1], 0.0], [hi[0], lo[1], 0.0], [hi[0], hi[1], 0.0]])
    rel = (corners - camera.position) @ camera.basis[2]
    if np.all(rel <= 1e-3):
        return None
    if np.any(rel <= 1e-3):
        return 0, h, 0, w
    xy, _ = camera.project(corners)
    x0 = int(np.clip(np.floor(xy[:, 0].min()), 0, w))
    x1 = int(np.clip(np.ceil(xy[:, 0].max()) + 1, 0, w))
    y0 = int(np.clip(np.floor(xy[:, 1].min()), 0, h))
    y1 = int(np.clip(np.ceil(xy[:, 1].max()) + 1, 0, h))
    if x1 <= x0 or y1 <= y0:
        return None
    return y0, y1, x0, x1


def _apply_shadow(bg_lit, coverage, tint):
    """``bg_lit`` darkened towards ``tint`` by ``coverage``, as uint8."""
    factor = 1.0 - coverage[..., None] * (1.0 - tint)
    return np.clip(bg_lit * factor + 0.5, 0, 255).astype(np.uint8)


@functools.lru_cache(maxsize=4)
def static_layers(camera: Camera, height: float) -> StaticLayers:
    """The backdrop, the floor with the shadow of the fixed body, and the ray-traced fixed body.

    Parameters
    ----------
    camera : Camera
    height : float
        Body height [m].

    Returns
    -------
    StaticLayers
        Cached: the four last (camera, height) pairs share their layers; do not modify them.
    """
    w, h = camera.size
    ss = 2
    eye = camera.position
    # backdrop: a vertical gradient by the elevation of the ray through each pixel
    dirs = camera.rays(1)
    top, horizon = np.array(COLOURS["sky_top"]), np.array(COLOURS["sky_horizon"])
    up = np.clip(dirs[..., 2], 0.0, 1.0)[..., None]
    image = horizon + (top - horizon) * np.sqrt(np.clip(up / 0.45, 0.0, 1.0))
    # floor: a checker, 2 x 2 supersampled, fading into the horizon colour with distance
    floor_xy, down = _floor_points(camera, 1)
    sub_xy, sub_down = _floor_points(camera, ss)
    tile = 0.5 * height / REFERENCE_HEIGHT
    checker = (np.floor(sub_xy[..., 0] / tile) + np.floor(sub_xy[..., 1] / tile)) % 2.0
    checker = _downsample(np.where(sub_down, checker, 0.5).astype(np.float32), ss)[..., None]
    light, dark = np.array(COLOURS["floor_light"]), np.array(COLOURS["floor_dark"])
    floor = light + (dark - light) * checker
    dist = np.hypot(floor_xy[..., 0] - eye[0], floor_xy[..., 1] - eye[1])
    fog = (1.0 - np.exp(-((np.nan_to_num(dist) / (9.0 * height / REFERENCE_HEIGHT)) ** 1.5)))[..., None]
    floor = floor + (horizon - floor) * fog
    image = np.where(down[..., None], floor, image)
    # vignette
    yy, xx = np.mgrid[0:h, 0:w]
    rr = ((xx + 0.5 - 0.5 * w) / (0.5 * w)) ** 2 + ((yy + 0.5 - 0.5 * h) / (0.5 * h)) ** 2
    image = image * (1.0 - 0.10 * np.clip(rr / 2.0, 0.0, 1.0))[..., None]
    bg_lit = (255.0 * image).astype(np.float32)

    # shadow of the fixed body
    static_shadow = np.zeros((h, w), dtype=np.float32)
    caps = _shadow_capsules_static(height)
    box = _shadow_box(camera, caps)
    if box is not None:
        y0, y1, x0, x1 = box
        sub = floor_xy[y0:y1, x0:x1]
        valid = np.isfinite(sub[..., 0])
        region = static_shadow[y0:y1, x0:x1]
        region[valid] = _soft_shadow(sub[valid], caps)
    tint = (1.0 - _SHADOW_STRENGTH * (1.0 - np.array(COLOURS["shadow"]) * 0.6)).astype(np.float32)
    bg = np.full((h, w, 4), 255, dtype=np.uint8)
    bg[..., :3] = _apply_shadow(bg_lit, static_shadow, tint)

    # the fixed body
    ellipsoids = [(e.centre, e.radii, e.material) for e in body_ellipsoids(height)]  # material = colour name
    corners = []
    for centre_k, radii, _ in ellipsoids:
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    corners.append(centre_k + radii * np.array([sx, sy, sz]))
    xy, _ = camera.project(np.array(corners))
    x0 = int(np.clip(np.floor(xy[:, 0].min()) - 2, 0, w))
    x1 = int(np.clip(np.ceil(xy[:, 0].max()) + 2, 0, w))
    y0 = int(np.clip(np.floor(xy[:, 1].min()) - 2, 0, h))
    y1 = int(np.clip(np.ceil(xy[:, 1].max()) + 2, 0, h))
    body_depth = np.full((h, w), np.inf, dtype=np.float32)
    if x1 <= x0 or y1 <= y0:
        x0 = y0 = 0
        x1 = y1 = 1
    rays = camera.rays(ss, (y0, y1, x0, x1))
    dist_hit, index, normal = _ray_ellipsoids(eye, rays, ellipsoids)
    hit = index >= 0
    colours = np.array([COLOURS[c] for _, _, c in ellipsoids])
    base = colours[np.clip(index, 0, None)]
    rgb = shade(base, normal, -rays)
    # outline: darken the samples next to an uncovered sample, or in front of a depth jump
    # (a small jump between parts of one colour is a crease, a large one a silhouette)
    depth_s = np.where(hit, dist_hit * np.einsum("...i,i->...", rays, camera.basis[2]), np.inf)
    names = [c for _, _, c in ellipsoids]
    group = np.array([names.index(c) for c in names])[np.clip(index, 0, None)]
    edge = np.zeros_like(hit)
    small, large = 0.04 * height / REFERENCE_HEIGHT, 0.12 * height / REFERENCE_HEIGHT
    for axis in (0, 1):
        for step in (1, -1):
            other = np.roll(depth_s, step, axis=axis)
            other_group = np.roll(group, step, axis=axis)
            with np.errstate(invalid="ignore"):
                jump = other - depth_s
                edge |= hit & (~np.isfinite(other) | (jump > large) | ((jump > small) & (other_group != group)))
    grown = edge.copy()
    for axis in (0, 1):
        for step in (1, -1):
            grown |= np.roll(edge, step, axis=axis) & hit
    rgb = np.where(grown[..., None], rgb * 0.45, rgb)
    alpha = _downsample(hit.astype(np.float64), ss)[..., None]
    premul = _downsample(np.where(hit[..., None], rgb, 0.0), ss)
    near = np.where(hit, depth_s, np.inf).reshape(y1 - y0, ss, x1 - x0, ss).min(axis=(1, 3))
    body_depth[y0:y1, x0:x1] = near
    return StaticLayers(
        bg_lit=bg_lit,
        bg=bg,
        static_shadow=static_shadow,
        floor_xy=floor_xy,
        shadow_tint=tint,
        body_box=(y0, y1, x0, x1),
        body_rgb=(255.0 * premul).astype(np.float32),
        body_alpha=alpha.astype(np.float32),
        body_depth=body_depth,
    )


def arm_shadow_capsules(pos, scale: float) -> np.ndarray:
    """Capsules standing for the arms and hands in the floor shadow.

    Parameters
    ----------
    pos : dict of str to ndarray of shape (3,)
        World positions [m] of the bones, and of the limb tips under ``"<bone>:end"``.
    scale : float
        Body height over :data:`~asmm.render.camera.REFERENCE_HEIGHT`.

    Returns
    -------
    ndarray of shape (8, 7)
        Rows (x0, y0, z0, x1, y1, z1, radius) [m]: arm, forearm and two halves of the hand of each side.
    """
    s = scale
    caps = []
    for side in SIDES:
        sh, el, wr = pos[f"{side}_shoulder"], pos[f"{side}_elbow"], pos[f"{side}_wrist"]
        tip = pos[f"{side}_middle3:end"]
        caps.append((*sh, *el, 0.045 * s))
        caps.append((*el, *wr, 0.033 * s))
        caps.append((*wr, *(0.5 * (wr + tip)), 0.040 * s))
        caps.append((*(0.5 * (wr + tip)), *tip, 0.030 * s))
    return np.array(caps)


def paint_background(static: StaticLayers, camera: Camera, caps, buf) -> None:
    """Write the backdrop, the floor and the shadows of the fixed body and of ``caps`` into ``buf``.

    Parameters
    ----------
    static : StaticLayers
        The layers of ``camera`` (see :func:`static_layers`).
    camera : Camera
    caps : ndarray of shape (m, 7)
        Moving capsules (x0, y0, z0, x1, y1, z1, radius) [m] casting a shadow (see :func:`arm_shadow_capsules`).
    buf : ndarray of shape (H, W, 4), uint8
        The picture, overwritten.
    """
    buf[...] = static.bg
    box = _shadow_box(camera, caps) if len(caps) else None
    if box is None:
        return
    y0, y1, x0, x1 = box
    step = 3 if buf.shape[0] >= 240 else 1
    sub = static.floor_xy[y0:y1:step, x0:x1:step]
    valid = np.isfinite(sub[..., 0])
    if not valid.any():
        return
    cover = np.zeros(sub.shape[:2], dtype=np.float32)
    cover[valid] = _soft_shadow(sub[valid], caps)
    if step > 1:  # the shadow is soft: a coarse grid, linearly interpolated, is enough
        cover = ndimage.zoom(cover, step, order=1, grid_mode=False)
        cover = np.pad(cover, ((0, max(0, y1 - y0 - cover.shape[0])), (0, max(0, x1 - x0 - cover.shape[1]))),
                       mode="edge")[: y1 - y0, : x1 - x0]
    total = np.maximum(cover, static.static_shadow[y0:y1, x0:x1])
    buf[y0:y1, x0:x1, :3] = _apply_shadow(static.bg_lit[y0:y1, x0:x1], total, static.shadow_tint)
