"""The pinhole camera of the character video and the framing of its views.

World frame: ``x`` to the character's right, ``y`` forward (the character
faces ``+y``), ``z`` up, metres, floor at ``z = 0``.  Pixel coordinates:
``x`` to the right, ``y`` down, origin at the top-left corner of the image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..character.body import Character
from ..errors import InvalidInputError
# REFERENCE_HEIGHT, re-exported: the body height [m] the sizes of the scene (framing, body, limbs,
# floor tiles) are given for, as are the body's volumes; they scale with it.
from ..character.arm import REFERENCE_HEIGHT
from ..character.volumes import body_ellipsoids

__all__ = ["REFERENCE_HEIGHT", "DEFAULT_SIZE", "DEFAULT_VIEW", "Camera", "VIEWS", "VIEW_FOV", "FRAME_MARGINS",
           "check_view", "view_camera"]

#: Picture size (width, height) [px] by default: a portrait frame, as the standing figure is taller
#: than wide, holding it head to feet (the hands a seventh taller in pixels than in a 640 x 480
#: frame showing it from the knees up, for the same rendering time; docs/rendering.md).
DEFAULT_SIZE = (540, 720)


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
        h = self.size[1]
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


#: The views of the videos: name -> (azimuth, elevation) of the direction from the figure to the
#: camera [deg]; azimuth from the front (``+y``) towards the character's right (``+x``).
VIEWS = {
    "front": (0.0, 6.0),
    "three-quarter": (35.0, 10.0),
    "side": (90.0, 6.0),
    "top": (0.0, 70.0),
}
#: Vertical field of view of the video camera for an image at least as wide as high [deg].
VIEW_FOV = 28.0
#: Free space left on each side of the framed figure, as fractions of the image's width (left and
#: right) or height (top and bottom).
FRAME_MARGINS = {"side": 0.04, "top": 0.04, "bottom": 0.03}


#: The camera by default, one of :data:`VIEWS`: from the front, centred on the body.
DEFAULT_VIEW = "front"


def check_view(view) -> str:
    """``view`` if it is one of :data:`VIEWS`.

    Raises
    ------
    InvalidInputError
        Otherwise, naming the views.
    """
    if not isinstance(view, str) or view not in VIEWS:
        raise InvalidInputError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
    return view


def _body_points(character: Character, n: int = 48) -> np.ndarray:
    """Points on the surface of the fixed body's ellipsoids and the rest pose's joints and tips [m], shape (m, 3)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5.0 ** 0.5) * k
    sphere = np.stack([np.sqrt(1.0 - z * z) * np.cos(phi), np.sqrt(1.0 - z * z) * np.sin(phi), z], axis=1)
    sphere = np.concatenate([sphere, np.eye(3), -np.eye(3)])  # the poles of every axis: the exact extremes
    points = [e.centre + sphere * e.radii for e in body_ellipsoids(character.height)]
    frames = character.rest_bone_frames()
    points.append(np.array([f[:3, 3] for f in frames.values()]))
    points.append(np.array(list(character.limb_tips(frames).values())))
    return np.concatenate(points)


def view_camera(character: Character, view: str = DEFAULT_VIEW, size=DEFAULT_SIZE, points=None,
                bottom_rows: float = 0.0) -> Camera:
    """The camera of a view, framing the whole figure (head to feet) and ``points``.

    The camera looks at the figure from the direction of :data:`VIEWS`
    [``view``] with a vertical field of view of :data:`VIEW_FOV` (the
    horizontal one kept for a narrower image), from as near as it can while
    the fixed body, the rest pose and ``points`` stay inside the image with
    the margins of :data:`FRAME_MARGINS`.  The front and top views are centred
    on the body's mid-sagittal plane (``x = 0``), so that a mirrored pose
    gives a mirrored picture; the others on what they frame.

    Parameters
    ----------
    character : Character
    view : str
        One of :data:`VIEWS`.
    size : tuple of 2 int
        Image (width, height) [px]; :data:`DEFAULT_SIZE` by default, the videos' size.
    points : array_like of shape (n, 3), optional
        World points [m] that must be in view as well (e.g. every joint over a
        whole motion); each is given a 5 cm (at the reference height) border
        for the limbs' thickness.
    bottom_rows : float
        Rows [px] kept free at the bottom besides the margin (for the caption), at most 30 % of the height.

    Returns
    -------
    Camera

    Raises
    ------
    InvalidInputError
        On an unknown ``view``.

    Examples
    --------
    >>> cam = view_camera(Character())
    >>> cam.size == DEFAULT_SIZE, float(cam.position[0])
    (True, 0.0)
    >>> view_camera(Character(), size=(640, 480)).fov, cam.fov  # VIEW_FOV across a portrait frame: taller
    (28.0, 36.777467)
    >>> near = view_camera(Character(), points=[[0.0, 0.2, 1.2]])
    >>> far = view_camera(Character(), points=[[0.0, 0.2, 2.4]])
    >>> bool(np.linalg.norm(far.position - far.target) > np.linalg.norm(near.position - near.target))
    True
    """
    azimuth, elevation = np.radians(VIEWS[check_view(view)])
    s = character.height / REFERENCE_HEIGHT
    w, h = int(size[0]), int(size[1])
    aspect = w / h
    fov = float(np.degrees(2.0 * np.arctan(np.tan(np.radians(VIEW_FOV) / 2.0) * max(1.0, 1.0 / aspect))))
    tan_v = np.tan(np.radians(fov) / 2.0)
    back = np.array([np.sin(azimuth) * np.cos(elevation), np.cos(azimuth) * np.cos(elevation), np.sin(elevation)])
    forward = -back
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    body = _body_points(character)
    pad = np.zeros(len(body))
    if points is not None:
        extra = np.asarray(points, dtype=float).reshape(-1, 3)
        body = np.concatenate([body, extra])
        pad = np.concatenate([pad, np.full(len(extra), 0.05 * s)])
    a, b, c = body @ right, body @ up, body @ forward
    centred = VIEWS[view][0] == 0.0
    # image extents in tangent units: [-x_lim, x_lim] across, [y_lo, y_hi] upwards from the centre
    m = FRAME_MARGINS
    x_lim = tan_v * aspect * (1.0 - 2.0 * m["side"])
    y_lo, y_hi = -tan_v * (1.0 - 2.0 * (m["bottom"] + min(max(bottom_rows, 0.0) / h, 0.3))), tan_v * (1.0 - 2.0 * m["top"])
    a_c = 0.0 if centred else 0.5 * (a.min() + a.max())
    b_c = 0.5 * (b.min() + b.max())
    c_c = 0.5 * (c.min() + c.max())
    def fit(a_c, b_c):
        """The nearest distance holding every point inside the margins, from a target at (a_c, b_c, c_c)."""
        da, db, dc = a - a_c, b - b_c, c - c_c
        return max(np.max((np.abs(da) + pad) / x_lim - dc), np.max((db + pad) / y_hi - dc),
                   np.max((db - pad) / y_lo - dc))

    for _ in range(3):  # move the target until the picture of what it frames is centred between the margins
        distance = fit(a_c, b_c)
        depth = c - c_c + distance
        ys = (b - b_c) / depth
        b_c += (0.5 * (ys.max() + ys.min()) - 0.5 * (y_lo + y_hi)) * distance
        if not centred:
            xs = (a - a_c) / depth
            a_c += 0.5 * (xs.max() + xs.min()) * distance
    distance = fit(a_c, b_c)
    target = a_c * right + b_c * up + c_c * forward
    eye = target - distance * forward
    return Camera(tuple(float(v) for v in eye), tuple(float(v) for v in target), round(fov, 6), (w, h))
