"""The scene of the character video: camera, light, backdrop, body and limbs, drawn on the CPU.

The picture is built in three layers, all in numpy and the Agg rasteriser of
matplotlib (no OpenGL, no display):

1. **Static layers**, computed once per camera and body height: a backdrop
   (vertical gradient), a floor (a checker in perspective fading into the
   distance), and the fixed part of the body (legs, hips, torso, neck and head
   made of ellipsoids, standing on the floor), ray-traced per pixel with Lambert, hemisphere and
   specular lighting, 2x2 supersampled, with a per-pixel depth map.
2. **Soft shadows** of the limbs on the floor, computed per frame from the
   arm, forearm and hand capsules projected onto ``z = 0`` along the light,
   with a penumbra that widens with the height above the floor.
3. **Limbs**, drawn per frame as filled polygons by Agg: every segment is a
   tapered capsule (two discs and their common tangents, radius following the
   perspective), shaded in five nested bands from the Lambert term of the
   cylinder normals, from a darker outline to a highlight shifted towards the
   light; shoulders and elbows are shaded discs, the palm is the convex
   outline of a slab through the wrist and the knuckles.  Items are sorted back to front (painter's
   algorithm); an item that lies behind the static body at one of its sample
   points is drawn before the body layer, the others after it.

Target markers (translucent spheres) and the fading trail of the wrists are
items of layer 3, sorted with the limbs.

World frame: ``x`` to the character's right, ``y`` forward (the character
faces ``+y``), ``z`` up, metres, floor at ``z = 0``.  Pixel coordinates:
``x`` to the right, ``y`` down, origin at the top-left corner of the image.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import IdentityTransform
from scipy import ndimage

from ..errors import InvalidInputError
from ..kinematics.body import LANDMARK_FRACTIONS, Character
from ..kinematics.hand import FINGER_NAMES, HAND_BREADTH_FRACTION, PALM_NORMALS

__all__ = ["Camera", "default_camera", "LIGHT_DIRECTION", "COLOURS", "FrameRenderer"]

#: Body height the proportions below are given for [m].
_REFERENCE_HEIGHT = 1.75

#: Unit vector pointing towards the key light: from the character's right, in front and above.
LIGHT_DIRECTION = np.array([0.75, 0.55, 1.0]) / np.linalg.norm([0.75, 0.55, 1.0])

#: Colours of the scene, RGB in 0..1.
COLOURS = {
    "shirt": (0.36, 0.45, 0.62),
    "trousers": (0.25, 0.27, 0.33),
    "skin": (0.93, 0.73, 0.58),
    "hair": (0.30, 0.21, 0.16),
    "eyes": (0.16, 0.13, 0.12),
    "shoes": (0.22, 0.17, 0.14),
    "sky_top": (0.80, 0.85, 0.91),
    "sky_horizon": (0.93, 0.93, 0.92),
    "floor_light": (0.86, 0.85, 0.82),
    "floor_dark": (0.78, 0.77, 0.74),
    "shadow": (0.20, 0.22, 0.30),
    "right": (0.95, 0.45, 0.12),
    "left": (0.10, 0.62, 0.62),
    "text": (0.13, 0.15, 0.20),
}

# Shading: colour * (ambient + diffuse * max(0, n.L)) + specular.
_AMBIENT = 0.34
_HEMISPHERE = 0.14
_DIFFUSE = 0.62
_SPECULAR = 0.10
#: Band radii of a shaded capsule or disc, fractions of its radius (outermost first).
_BANDS = np.array([1.0, 0.8, 0.6, 0.4, 0.2])
#: Vertices on each end arc of a capsule polygon (every item has 2 * _ARC vertices).
_ARC = 11
_NV = 2 * _ARC
#: Shadow darkness on the floor (0..1).
_SHADOW_STRENGTH = 0.42
#: Duration of the wrist trail [s].
TRAIL_SECONDS = 1.0


# ---------------------------------------------------------------------- camera
@dataclass(frozen=True)
class Camera:
    """A pinhole camera with a vertical field of view.

    Parameters
    ----------
    eye : tuple of 3 float
        Camera position [m].
    target : tuple of 3 float
        The point looked at [m] (projected at the image centre).
    fov : float
        Vertical field of view [deg].
    size : tuple of 2 int
        Image (width, height) [px].

    Examples
    --------
    >>> cam = Camera((0.0, 3.0, 1.0), (0.0, 0.0, 1.0), 40.0, (640, 480))
    >>> xy, depth = cam.project([[0.0, 0.0, 1.0]])
    >>> xy.round(3).tolist(), depth.round(3).tolist()
    ([[320.0, 240.0]], [3.0])
    """

    eye: tuple
    target: tuple
    fov: float
    size: tuple

    def __post_init__(self):
        eye = np.asarray(self.eye, dtype=float)
        forward = np.asarray(self.target, dtype=float) - eye
        if eye.shape != (3,) or forward.shape != (3,) or np.linalg.norm(forward) < 1e-9:
            raise InvalidInputError(
                f"camera eye and target must be two distinct 3-D points, got {self.eye}, {self.target}")
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        if np.linalg.norm(right) < 1e-9:
            raise InvalidInputError("camera must not look straight up or down")
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        w, h = self.size
        object.__setattr__(self, "_eye", eye)
        object.__setattr__(self, "_basis", np.stack([right, up, forward]))
        object.__setattr__(self, "focal", 0.5 * h / np.tan(np.radians(self.fov) / 2.0))

    @property
    def position(self) -> np.ndarray:
        """Camera position [m], shape (3,)."""
        return self._eye

    @property
    def basis(self) -> np.ndarray:
        """Rows: the right, up and forward unit vectors of the camera, shape (3, 3)."""
        return self._basis

    def project(self, points):
        """Pixel coordinates and depth of world points.

        Parameters
        ----------
        points : array_like of shape (..., 3)
            World positions [m].

        Returns
        -------
        xy : ndarray of shape (..., 2)
            Pixel coordinates, ``x`` right and ``y`` down [px].
        depth : ndarray of shape (...)
            Distance along the viewing direction [m] (clamped to >= 1 mm).
        """
        p = (np.asarray(points, dtype=float) - self._eye) @ self._basis.T
        depth = np.maximum(p[..., 2], 1e-3)
        w, h = self.size
        xy = np.empty(p.shape[:-1] + (2,))
        xy[..., 0] = 0.5 * w + self.focal * p[..., 0] / depth
        xy[..., 1] = 0.5 * h - self.focal * p[..., 1] / depth
        return xy, depth

    def rays(self, supersample: int = 1, box=None) -> np.ndarray:
        """Unit directions of the rays through pixel (sub)samples, shape (rows, cols, 3).

        ``box`` = (y0, y1, x0, x1) restricts to those pixel rows and columns;
        each pixel holds ``supersample`` x ``supersample`` samples.
        """
        w, h = self.size
        y0, y1, x0, x1 = box if box is not None else (0, h, 0, w)
        s = supersample
        xs = x0 + (np.arange((x1 - x0) * s) + 0.5) / s
        ys = y0 + (np.arange((y1 - y0) * s) + 0.5) / s
        right, up, forward = self._basis
        d = (forward * self.focal
             + (xs - 0.5 * w)[None, :, None] * right
             - (ys - 0.5 * h)[:, None, None] * up)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)


def default_camera(character: Character, size=(640, 480), points=None) -> Camera:
    """The fixed camera of the videos: in front of the character, 30 deg to its right, above the shoulders.

    It looks at the middle of the signing space (just above the chest, 15 cm
    in front of the body) from 2.2 m away, a little above shoulder height,
    with a vertical field of view of 38 deg for a 4:3 image (wider for a
    narrower image, so that the horizontal field stays the same): it holds
    the hands from the rest pose up to the top of the head.  Everything
    scales with the body height.

    Parameters
    ----------
    character : Character
    size : tuple of 2 int
        Image (width, height) [px].
    points : array_like of shape (n, 3), optional
        World points [m] that must be in view (e.g. every joint over a whole
        motion): the field of view is widened, up to 70 deg, until they are.

    Returns
    -------
    Camera

    Examples
    --------
    >>> cam = default_camera(Character())
    >>> cam.fov, cam.size
    (38.0, (640, 480))
    >>> default_camera(Character(), points=[[0.2, 0.1, 2.2]]).fov > 38.0
    True
    """
    s = character.height / _REFERENCE_HEIGHT
    target = np.array([0.0, 0.15 * s, 1.30 * s])
    azimuth, elevation, distance = np.radians(30.0), np.radians(8.0), 2.2 * s
    eye = target + distance * np.array([np.sin(azimuth) * np.cos(elevation),
                                        np.cos(azimuth) * np.cos(elevation), np.sin(elevation)])
    w, h = int(size[0]), int(size[1])
    aspect = w / h
    half_tan = np.tan(np.radians(38.0) / 2.0) * max(1.0, (4.0 / 3.0) / aspect)
    if points is not None:
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        basis = Camera(tuple(eye), tuple(target), 38.0, (w, h)).basis
        rel = (pts - eye) @ basis.T
        ahead = rel[:, 2] > 0.05 * s
        if ahead.any():
            need = np.max(np.maximum(np.abs(rel[ahead, 1]), np.abs(rel[ahead, 0]) / aspect) / rel[ahead, 2])
            half_tan = max(half_tan, need / 0.94)  # keep a 3 % margin
    fov = min(70.0, float(np.degrees(2.0 * np.arctan(half_tan))))
    fov = float(np.ceil(fov * 2.0 - 1e-9) / 2.0)  # half-degree steps: nearby framings share cached layers
    return Camera(tuple(float(v) for v in eye), tuple(float(v) for v in target), fov, (w, h))


# ---------------------------------------------------------------------- shading
def _shade(base, normal, view, light=LIGHT_DIRECTION, lambert_scale=1.0, specular=True, shininess=24):
    """Colour of a surface point, shape (..., 3), from its normal and the direction to the eye (both broadcast)."""
    n_l = np.einsum("...i,i->...", normal, light)
    hemi = 0.5 + 0.5 * normal[..., 2]
    intensity = _AMBIENT + _HEMISPHERE * hemi + _DIFFUSE * lambert_scale * np.maximum(n_l, 0.0)
    colour = np.asarray(base) * intensity[..., None]
    if specular:
        half = light + view
        half = half / np.linalg.norm(half, axis=-1, keepdims=True)
        n_h = np.maximum(np.einsum("...i,...i->...", normal, half), 0.0)
        colour = colour + _SPECULAR * (n_h ** shininess)[..., None]
    return np.clip(colour, 0.0, 1.0)


def _band_colours(base, n_c, across, sigma, view):
    """Colours of the shading bands of capsules or discs, shape (n_bands, n, 3).

    A band of radius fraction ``f`` is centred ``(1 - f) * sigma`` radii
    towards the light, so the bands nest towards the brightest normal.  On the
    silhouette, the point at offset ``u`` (in radii, along ``across``) has the
    normal ``sqrt(1 - u^2) n_c + u across``; each band takes the mean
    brightness of the ring it leaves visible around the next band, the last
    band that of its centre (plus a specular touch).

    Parameters
    ----------
    base : ndarray (n, 3)
    n_c : ndarray (n, 3)
        Normal at the centre of the silhouette (towards the eye).
    across : ndarray (n, 3)
        Unit vector perpendicular to ``n_c``, in the picture plane, towards the light side.
    sigma : ndarray (n,)
        Offset of the brightest visible normal, in radii (0 .. 1).
    view : ndarray (n, 3)
        Unit vector towards the eye.
    """
    f = _BANDS
    c = (1.0 - f)[:, None] * sigma[None]

    def brightness(u, specular=False):
        u = np.clip(u, -0.999, 0.999)
        n = np.sqrt(1.0 - u * u)[..., None] * n_c[None] + u[..., None] * across[None]
        return _shade(base[None], n, view[None], specular=specular, shininess=16)

    left = c - f[:, None]
    right = c + f[:, None]
    u_left = 0.5 * (left[:-1] + left[1:])
    u_right = 0.5 * (right[:-1] + right[1:])
    wl = (1.0 + sigma)[None, :, None]
    wr = (1.0 - sigma)[None, :, None]
    rings = (wl * brightness(u_left) + wr * brightness(u_right)) / (wl + wr)
    centre = brightness(c[-1:], specular=True)
    return np.concatenate([rings, centre])


# ---------------------------------------------------------------------- the static body
def _body_ellipsoids(height: float):
    """The fixed part of the body: (centre (3,), radii (3,), colour name) for each ellipsoid."""
    s = height / _REFERENCE_HEIGHT
    f = LANDMARK_FRACTIONS
    chin, top = f["chin"] * height, f["head_top"] * height
    head_c = 0.5 * (chin + top)
    hc = head_c / s
    parts = [
        ((0.0, 0.010, hc - 0.004), (0.076, 0.094, 0.112), "skin"),       # head
        ((0.0, -0.016, hc + 0.026), (0.081, 0.094, 0.092), "hair"),      # hair
        ((0.0, 0.098, hc - 0.016), (0.012, 0.018, 0.022), "skin"),       # nose
        ((0.030, 0.083, hc + 0.012), (0.011, 0.012, 0.008), "eyes"),     # eyes
        ((-0.030, 0.083, hc + 0.012), (0.011, 0.012, 0.008), "eyes"),
        ((0.074, 0.004, hc - 0.008), (0.012, 0.022, 0.030), "skin"),     # ears
        ((-0.074, 0.004, hc - 0.008), (0.012, 0.022, 0.030), "skin"),
        ((0.0, -0.005, chin / s - 0.03), (0.050, 0.050, 0.080), "skin"),  # neck
        ((0.0, -0.008, 1.395), (0.212, 0.088, 0.068), "shirt"),          # shoulder girdle
        ((0.0, 0.000, 1.240), (0.168, 0.112, 0.215), "shirt"),           # chest
        ((0.0, -0.002, 1.055), (0.146, 0.100, 0.160), "shirt"),          # abdomen
        ((0.0, -0.008, 0.925), (0.165, 0.108, 0.112), "trousers"),       # pelvis
        ((0.092, 0.004, 0.600), (0.080, 0.086, 0.310), "trousers"),      # thighs
        ((-0.092, 0.004, 0.600), (0.080, 0.086, 0.310), "trousers"),
        ((0.095, 0.000, 0.275), (0.058, 0.064, 0.255), "trousers"),      # shins
        ((-0.095, 0.000, 0.275), (0.058, 0.064, 0.255), "trousers"),
        ((0.097, 0.045, 0.035), (0.048, 0.125, 0.038), "shoes"),         # feet
        ((-0.097, 0.045, 0.035), (0.048, 0.125, 0.038), "shoes"),
    ]
    return [(np.array(c) * s, np.array(r) * s, colour) for c, r, colour in parts]


def _shadow_capsules_static(height: float) -> np.ndarray:
    """Capsules (x0, y0, z0, x1, y1, z1, r) standing for the fixed body in the floor shadow."""
    s = height / _REFERENCE_HEIGHT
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
class _Static:
    bg_lit: np.ndarray        # (H, W, 3) float32, floor and backdrop without shadow
    bg: np.ndarray            # (H, W, 4) uint8, with the shadow of the fixed body, opaque
    static_shadow: np.ndarray  # (H, W) float32 shadow coverage of the fixed body
    floor_xy: np.ndarray      # (H, W, 2) float32 floor point seen at each pixel (NaN above the horizon)
    shadow_tint: np.ndarray   # (3,) float32 multiplier of full shadow
    body_box: tuple           # (y0, y1, x0, x1)
    body_rgb: np.ndarray      # (h, w, 3) float32, premultiplied by alpha, 0..255
    body_alpha: np.ndarray    # (h, w, 1) float32
    body_depth: np.ndarray    # (H, W) float32 depth of the fixed body [m], inf where uncovered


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


@functools.lru_cache(maxsize=4)
def _static_layers(camera: Camera, height: float) -> _Static:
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
    tile = 0.5 * height / _REFERENCE_HEIGHT
    checker = (np.floor(sub_xy[..., 0] / tile) + np.floor(sub_xy[..., 1] / tile)) % 2.0
    checker = _downsample(np.where(sub_down, checker, 0.5).astype(np.float32), ss)[..., None]
    light, dark = np.array(COLOURS["floor_light"]), np.array(COLOURS["floor_dark"])
    floor = light + (dark - light) * checker
    dist = np.hypot(floor_xy[..., 0] - eye[0], floor_xy[..., 1] - eye[1])
    fog = (1.0 - np.exp(-((np.nan_to_num(dist) / (9.0 * height / _REFERENCE_HEIGHT)) ** 1.5)))[..., None]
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
    ellipsoids = _body_ellipsoids(height)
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
    rgb = _shade(base, normal, -rays)
    # outline: darken the samples next to an uncovered sample, or in front of a depth jump
    # (a small jump between parts of one colour is a crease, a large one a silhouette)
    depth_s = np.where(hit, dist_hit * np.einsum("...i,i->...", rays, camera.basis[2]), np.inf)
    names = [c for _, _, c in ellipsoids]
    group = np.array([names.index(c) for c in names])[np.clip(index, 0, None)]
    edge = np.zeros_like(hit)
    small, large = 0.04 * height / _REFERENCE_HEIGHT, 0.12 * height / _REFERENCE_HEIGHT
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
    return _Static(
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


def _apply_shadow(bg_lit, coverage, tint):
    """``bg_lit`` darkened towards ``tint`` by ``coverage``, as uint8."""
    factor = 1.0 - coverage[..., None] * (1.0 - tint)
    return np.clip(bg_lit * factor + 0.5, 0, 255).astype(np.uint8)


# ---------------------------------------------------------------------- limb geometry
@dataclass(frozen=True)
class _Segment:
    start: str       # bone name
    end: str | None  # bone name, or None for the end site of ``start``
    r0: float        # radius at the start [m] (for the reference height)
    r1: float        # radius at the end [m]
    colour: str


_FINGER_SCALE = {"thumb": 1.0, "index": 1.0, "middle": 1.03, "ring": 0.96, "little": 0.86}


def _segments(character: Character) -> list:
    names = {b.name for b in character.bones}
    out = []
    for side in ("right", "left"):
        out.append(_Segment(f"{side}_shoulder", f"{side}_elbow", 0.047, 0.037, "shirt"))
        out.append(_Segment(f"{side}_elbow", f"{side}_wrist", 0.036, 0.027, "shirt"))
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


#: Joint discs: bone, radius [m], colour.
_JOINTS = [(f"{side}_{bone}", r, "shirt")
           for side in ("right", "left") for bone, r in (("shoulder", 0.052), ("elbow", 0.039))]


def _capsule_polygons(p0, p1, r0, r1, n_arc=_ARC):
    """Outlines of 2-D tapered capsules: arrays (n, 2), (n, 2), (n,), (n,) -> (n, 2 * n_arc, 2)."""
    d = p1 - p0
    length = np.linalg.norm(d, axis=-1)
    nested = length <= np.abs(r0 - r1) + 1e-6
    safe = np.where(length > 1e-9, length, 1.0)
    heading = np.where(length > 1e-9, np.arctan2(d[:, 1], d[:, 0]), 0.0)
    phi_t = np.arccos(np.clip((r0 - r1) / safe, -1.0, 1.0))
    s = np.linspace(0.0, 1.0, n_arc)
    arc1 = -phi_t[:, None] + 2.0 * phi_t[:, None] * s[None]                     # around the end
    arc0 = phi_t[:, None] + (2.0 * np.pi - 2.0 * phi_t[:, None]) * s[None]      # around the start
    ang = np.concatenate([arc1, arc0], axis=1) + heading[:, None]
    rad = np.concatenate([np.repeat(r1[:, None], n_arc, 1), np.repeat(r0[:, None], n_arc, 1)], axis=1)
    cen = np.concatenate([np.repeat(p1[:, None], n_arc, 1), np.repeat(p0[:, None], n_arc, 1)], axis=1)
    if nested.any():  # one disc holds the other: the bigger disc
        big = np.where(r0 >= r1, 0, 1)
        full = np.linspace(0.0, 2.0 * np.pi, 2 * n_arc, endpoint=False)
        ang[nested] = full[None]
        rad[nested] = np.maximum(r0, r1)[nested][:, None]
        cen[nested] = np.where(big[nested][:, None, None] == 0, p0[nested][:, None], p1[nested][:, None])
    return cen + rad[..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)


def _convex_hull(points):
    """Convex hull of 2-D points (n, 2), counter-clockwise (monotone chain)."""
    pts = sorted(map(tuple, np.asarray(points)))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _pad(poly, n=_NV):
    """A polygon (k, 2) with exactly ``n`` vertices (repeating the last, or resampling if longer)."""
    k = len(poly)
    if k == n:
        return poly
    if k > n:
        return poly[np.linspace(0, k - 1, n).round().astype(int)]
    return np.concatenate([poly, np.repeat(poly[-1:], n - k, axis=0)])


class _Items:
    """Drawing items collected for one frame: polygons with colours and sample points for depth tests."""

    def __init__(self):
        self.polys, self.face, self.edge, self.width, self.depth, self.order, self.samples = [], [], [], [], [], [], []

    def add(self, polys, face, edge, width, depth, order, samples):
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
        """Everything collected, concatenated (a pose always gives limbs to draw)."""
        return (np.concatenate(self.polys), np.concatenate(self.face), np.concatenate(self.edge),
                np.concatenate(self.width), np.concatenate(self.depth), np.concatenate(self.order),
                np.concatenate(self.samples))


# ---------------------------------------------------------------------- the renderer
class FrameRenderer:
    """Draws frames of one character seen by one camera, reusing one Agg canvas.

    Parameters
    ----------
    character : Character
    size : tuple of 2 int
        Image (width, height) [px].
    camera : Camera, optional
        Defaults to :func:`default_camera`.

    Notes
    -----
    Call :meth:`draw` with the bone frames of one pose; it returns an array
    of shape (H, W, 3), uint8.  The static layers are computed once and
    shared (cached) by renderers of the same camera and body height.
    """

    def __init__(self, character: Character, size=(640, 480), camera: Camera | None = None):
        self.character = character
        self.size = (int(size[0]), int(size[1]))
        self.camera = camera if camera is not None else default_camera(character, self.size)
        self.static = _static_layers(self.camera, float(character.height))
        self.scale = character.height / _REFERENCE_HEIGHT
        self._segments = _segments(character)
        w, h = self.size
        self._px = h / 480.0  # pixel sizes are given for a 480-pixel-high image
        self.figure = Figure(figsize=(w / 72.0, h / 72.0), dpi=72)
        self._renderer = RendererAgg(w, h, 72)
        ident = IdentityTransform()
        self._back = PolyCollection(np.zeros((0, _NV, 2)), transform=ident, antialiased=True)
        self._front = PolyCollection(np.zeros((0, _NV, 2)), transform=ident, antialiased=True)
        for coll in (self._back, self._front):
            coll.set_joinstyle("round")
            self.figure.add_artist(coll)
        # Text is rendered once into stamps (premultiplied colour and alpha of the pixels it covers)
        # and pasted in numpy: the caption per string, the clock per character cell, the legend once.
        self._scratch = RendererAgg(w, h, 72)
        text = COLOURS["text"]
        fs = min(h, 0.75 * w)  # font sizes follow the height of a 4:3 image, or the width of a narrower one
        self._font = fs
        self._caption = self.figure.text(
            0.5 * w, 0.045 * fs, "", transform=ident, ha="center", va="bottom", fontsize=0.042 * fs, color=text,
            bbox=dict(boxstyle="round,pad=0.35", facecolor=(1, 1, 1, 0.78), edgecolor=(0.3, 0.33, 0.4, 0.5)))
        self._clock = self.figure.text(0.0, h - 0.045 * fs, "", transform=ident, ha="left", va="top",
                                       fontsize=0.036 * fs, color=text, family="monospace")
        self._clock.set_text("0")
        advance = self._clock.get_window_extent(self._scratch).width
        self._clock_cell = advance
        self._clock_right = w - 0.025 * fs
        self._legend_stamps = {}
        #: Sides ("right", "left") listed in the legend of the target colours; empty for none.
        self.legend = ("right", "left")
        self._caption_stamps = {}
        self._clock_stamps = {}
        # the fixed body, split into opaque pixels (copied) and edge pixels (blended)
        st = self.static
        alpha = st.body_alpha[..., 0]
        self._body_opaque = (alpha > 0.999)[..., None]
        self._body_u8 = np.clip(st.body_rgb + 0.5, 0, 255).astype(np.uint8)
        self._body_edge = np.nonzero((alpha > 0.001) & (alpha <= 0.999))
        self._body_edge_rgb = st.body_rgb[self._body_edge]
        self._body_edge_keep = 1.0 - st.body_alpha[self._body_edge]

    def _stamp(self, texts):
        """Render text artists on a transparent canvas: (y0, x0, premultiplied rgb (h, w, 3), 1 - alpha (h, w, 1))."""
        self._scratch.clear()
        for t in texts:
            t.draw(self._scratch)
        rgba = np.asarray(self._scratch.buffer_rgba())
        alpha = rgba[..., 3]
        rows, cols = np.flatnonzero(alpha.any(axis=1)), np.flatnonzero(alpha.any(axis=0))
        if rows.size == 0:
            return None
        y0, y1, x0, x1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
        a = rgba[y0:y1, x0:x1, 3:4].astype(np.float32) / 255.0
        rgb = rgba[y0:y1, x0:x1, :3].astype(np.float32) * a
        return int(y0), int(x0), rgb, 1.0 - a

    @staticmethod
    def _paste(buf, stamp):
        if stamp is None:
            return
        y0, x0, rgb, keep = stamp
        region = buf[y0:y0 + rgb.shape[0], x0:x0 + rgb.shape[1], :3]
        region[...] = (rgb + region * keep + 0.5).astype(np.uint8)

    def _legend_stamp(self, sides):
        if sides not in self._legend_stamps:
            h, fs = self.size[1], self._font
            texts, y = [], h - 0.045 * fs
            for side in sides:
                texts.append(Text(0.025 * fs, y, "\u25cf", ha="left", va="top", fontsize=0.034 * fs,
                                  color=COLOURS[side]))
                texts.append(Text(0.057 * fs, y, f"{side} hand target", ha="left", va="top",
                                  fontsize=0.030 * fs, color=COLOURS["text"]))
                y -= 0.045 * fs
            for t in texts:
                t.set_figure(self.figure)
                t.set_transform(IdentityTransform())
            self._legend_stamps[sides] = self._stamp(texts)
        return self._legend_stamps[sides]

    def _caption_stamp(self, caption):
        if caption not in self._caption_stamps:
            if len(self._caption_stamps) > 64:
                self._caption_stamps.clear()
            self._caption.set_text(caption)
            self._caption_stamps[caption] = self._stamp([self._caption])
        return self._caption_stamps[caption]

    def _clock_stamp_list(self, time):
        text = f"t = {time:.2f} s"
        out = []
        x_start = self._clock_right - len(text) * self._clock_cell
        for i, ch in enumerate(text):
            if ch == " ":
                continue
            key = (len(text), i, ch)
            if key not in self._clock_stamps:
                self._clock.set_text(ch)
                self._clock.set_x(x_start + i * self._clock_cell)
                self._clock_stamps[key] = self._stamp([self._clock])
            out.append(self._clock_stamps[key])
        return out

    # -------------------------------------------------------------- geometry of one pose
    def _positions(self, frames):
        pos = {name: f[:3, 3] for name, f in frames.items()}
        pos.update({name + ":end": tip for name, tip in self.character.limb_tips(frames).items()})
        return pos

    def _limb_items(self, items, frames, pos):
        s = self.scale
        segs = self._segments
        a3 = np.array([pos[g.start] for g in segs])
        b3 = np.array([pos[g.end] if g.end is not None else pos[g.start + ":end"] for g in segs])
        r0 = np.array([g.r0 for g in segs]) * s
        r1 = np.array([g.r1 for g in segs]) * s
        base = np.array([COLOURS[g.colour] for g in segs])
        self._add_capsules(items, a3, b3, r0, r1, base)
        # joints
        j3 = np.array([pos[name] for name, _, _ in _JOINTS])
        jr = np.array([r for _, r, _ in _JOINTS]) * s
        jbase = np.array([COLOURS[c] for _, _, c in _JOINTS])
        self._add_spheres(items, j3, jr, jbase)
        # palms
        for side in ("right", "left"):
            self._add_palm(items, frames, pos, side)

    def _add_capsules(self, items, a3, b3, r0, r1, base, alpha=1.0):
        cam, px = self.camera, self._px
        mid = 0.5 * (a3 + b3)
        axis = b3 - a3
        axis = axis / np.maximum(np.linalg.norm(axis, axis=1, keepdims=True), 1e-12)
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
        xy, depth = cam.project(np.stack([a3, b3]))
        pr0 = np.maximum(cam.focal * r0 / depth[0], 0.7 * px)
        pr1 = np.maximum(cam.focal * r1 / depth[1], 0.7 * px)
        sigma = np.sin(theta)
        colours = _band_colours(base, n_c, across, sigma, view)
        shift = sigma[:, None] * across_xy
        mean_depth = 0.5 * (depth[0] + depth[1])
        samples = np.stack([0.85 * a3 + 0.15 * b3, mid, 0.15 * a3 + 0.85 * b3], axis=1)
        n, k_bands = len(a3), len(_BANDS)
        off = ((1.0 - _BANDS)[:, None, None] * shift[None]).reshape(-1, 2)
        p0 = np.tile(xy[0], (k_bands, 1)) + off * np.tile(pr0, k_bands)[:, None]
        p1 = np.tile(xy[1], (k_bands, 1)) + off * np.tile(pr1, k_bands)[:, None]
        polys = _capsule_polygons(p0, p1, np.outer(_BANDS, pr0).ravel(), np.outer(_BANDS, pr1).ravel())
        self._add_bands(items, polys, colours, base, alpha, mean_depth, samples, n)

    def _add_bands(self, items, polys, colours, base, alpha, depth, samples, n):
        """Add the shading bands (outermost first, ``n`` items each) of capsules or discs."""
        k_bands = len(_BANDS)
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
        colours = _band_colours(base, view, across, sigma, view)
        shift = sigma[:, None] * across_xy
        samples = np.repeat(c3[:, None], 3, axis=1)
        n, k_bands = len(c3), len(_BANDS)
        offset = (1.0 - _BANDS)[:, None, None] * (shift * pr[:, None])[None]
        centre = np.tile(xy, (k_bands, 1)) + offset.reshape(-1, 2)
        radius = np.outer(_BANDS, pr).ravel()
        polys = _capsule_polygons(centre, centre, radius, radius)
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
        xy, depth = cam.project(slab)
        hull = _pad(_convex_hull(xy))
        centre3 = outline3.mean(axis=0)
        view = cam.position - centre3
        view /= np.linalg.norm(view)
        n = normal if normal @ view > 0 else -normal
        facing = abs(float(normal @ view))
        # edge-on palms show the side of the slab: blend the face normal with the view direction
        n_vis = facing * n + (1.0 - facing) * view
        n_vis /= np.linalg.norm(n_vis)
        col = _shade(np.array(COLOURS["skin"]), n_vis, view)
        face = np.append(col, 1.0)
        edge = np.append(np.array(COLOURS["skin"]) * 0.38, 1.0)
        depth_c = float(cam.project(centre3)[1])
        samples = np.stack([0.5 * (w + centre3), centre3, 0.5 * (centre3 + k_middle)])[None]
        items.add(hull[None], face, edge, 1.1 * px, depth_c, 0, samples)
        # a lighter inner patch on the visible face gives the palm some volume
        inner = 0.6 * outline3 + 0.4 * centre3 + half * n
        xy_in, _ = cam.project(inner)
        if facing > 0.35:
            lit = _shade(np.array(COLOURS["skin"]), n, view, lambert_scale=1.15)
            patch = 0.6 * np.asarray(lit) + 0.4 * col
            items.add(_pad(_convex_hull(xy_in))[None], np.append(patch, 1.0), np.append(patch, 1.0), 0.0,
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
            poly = _capsule_polygons(xy, xy, np.array([r]), np.array([r]))
            items.add(poly, fill, ring, (2.2 if reached else 1.5) * px, depth, 0, samples)
            glint = xy + np.array([[0.35 * r, -0.35 * r]])
            poly = _capsule_polygons(glint, glint, np.array([0.22 * r]), np.array([0.22 * r]))
            items.add(poly, (1.0, 1.0, 1.0, 0.55), (1.0, 1.0, 1.0, 0.0), 0.0, depth, 1, samples)
            core = _capsule_polygons(xy, xy, np.array([0.16 * r]), np.array([0.16 * r]))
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
            polys = np.concatenate([quads, np.repeat(quads[:, -1:], _NV - 4, axis=1)], axis=1)
            face = np.concatenate([np.broadcast_to(COLOURS[side], (len(a3), 3)), 0.8 * age[:, None] ** 1.5], axis=1)
            samples = np.stack([a3, 0.5 * (a3 + b3), b3], axis=1)
            items.add(polys, face, face, 0.0, 0.5 * (depth[0] + depth[1]), 0, samples)

    # -------------------------------------------------------------- floor shadows
    def _dynamic_shadow(self, pos):
        s = self.scale
        caps = []
        for side in ("right", "left"):
            sh, el, wr = pos[f"{side}_shoulder"], pos[f"{side}_elbow"], pos[f"{side}_wrist"]
            tip = pos[f"{side}_middle3:end"]
            caps.append((*sh, *el, 0.045 * s))
            caps.append((*el, *wr, 0.033 * s))
            caps.append((*wr, *(0.5 * (wr + tip)), 0.040 * s))
            caps.append((*(0.5 * (wr + tip)), *tip, 0.030 * s))
        return np.array(caps)

    def _background(self, caps, buf):
        """Write the backdrop, the floor and the shadows of the fixed body and of ``caps`` into ``buf`` (H, W, 4)."""
        st = self.static
        buf[...] = st.bg
        box = _shadow_box(self.camera, caps) if len(caps) else None
        if box is None:
            return
        y0, y1, x0, x1 = box
        step = 3 if self.size[1] >= 240 else 1
        sub = st.floor_xy[y0:y1:step, x0:x1:step]
        valid = np.isfinite(sub[..., 0])
        if not valid.any():
            return
        cover = np.zeros(sub.shape[:2], dtype=np.float32)
        cover[valid] = _soft_shadow(sub[valid], caps)
        if step > 1:  # the shadow is soft: a coarse grid, linearly interpolated, is enough
            cover = ndimage.zoom(cover, step, order=1, grid_mode=False)
            cover = np.pad(cover, ((0, max(0, y1 - y0 - cover.shape[0])), (0, max(0, x1 - x0 - cover.shape[1]))),
                           mode="edge")[: y1 - y0, : x1 - x0]
        total = np.maximum(cover, st.static_shadow[y0:y1, x0:x1])
        buf[y0:y1, x0:x1, :3] = _apply_shadow(st.bg_lit[y0:y1, x0:x1], total, st.shadow_tint)

    # -------------------------------------------------------------- drawing
    def draw(self, frames, *, time=None, caption="", targets=(), trails=()) -> np.ndarray:
        """Draw one pose.

        Parameters
        ----------
        frames : dict of bone name to ndarray of shape (4, 4)
            World frames of every bone (see :meth:`Character.bone_frames`).
        time : float, optional
            Shown in the top-right corner [s].
        caption : str
            Shown at the bottom.
        targets : sequence of (position (3,), side, reached)
            Target markers; ``side`` is "right" or "left".
        trails : sequence of (points (n, 3), side)
            Recent wrist positions, oldest first [m].

        Returns
        -------
        ndarray of shape (H, W, 3), uint8
        """
        w, h = self.size
        pos = self._positions(frames)
        items = _Items()
        self._limb_items(items, frames, pos)
        self._target_items(items, targets)
        self._trail_items(items, trails)
        polys, face, edge, width, depth, order, samples = items.arrays()
        # in front of or behind the fixed body?
        sxy, sdepth = self.camera.project(samples)
        ix = np.clip(sxy[..., 0].astype(int), 0, w - 1)
        iy = np.clip(sxy[..., 1].astype(int), 0, h - 1)
        inside = (sxy[..., 0] >= 0) & (sxy[..., 0] < w) & (sxy[..., 1] >= 0) & (sxy[..., 1] < h)
        body = self.static.body_depth[iy, ix]
        behind = np.any(inside & (sdepth > body + 0.01 * self.scale), axis=1)
        polys[..., 1] = h - polys[..., 1]  # display coordinates: y up (polys is a new array)

        st = self.static
        buf = np.asarray(self._renderer.buffer_rgba())
        self._background(self._dynamic_shadow(pos), buf)
        renderer = self._renderer
        for coll, mask in ((self._back, behind), (None, None), (self._front, ~behind)):
            if coll is None:
                y0, y1, x0, x1 = st.body_box
                region = buf[y0:y1, x0:x1, :3]
                np.copyto(region, self._body_u8, where=self._body_opaque)
                e = self._body_edge
                region[e] = (self._body_edge_rgb + region[e] * self._body_edge_keep + 0.5).astype(np.uint8)
                continue
            idx = np.flatnonzero(mask)
            if idx.size == 0:
                continue
            sort = idx[np.lexsort((order[idx], -depth[idx]))]
            coll.set_verts(polys[sort])
            coll.set_facecolor(face[sort])
            coll.set_edgecolor(edge[sort])
            coll.set_linewidth(width[sort])
            coll.draw(renderer)
        if caption:
            self._paste(buf, self._caption_stamp(caption))
        if time is not None:
            for stamp in self._clock_stamp_list(time):
                self._paste(buf, stamp)
        if self.legend:
            self._paste(buf, self._legend_stamp(tuple(self.legend)))
        return buf[..., :3].copy()
