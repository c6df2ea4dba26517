"""Light, colours and shading of the scene.

One key light (:data:`LIGHT_DIRECTION`) with a sky hemisphere term and a
specular highlight shades both the ray-traced body and the limb polygons.
A limb polygon is shaded in the nested bands of :data:`BANDS`: each band
takes the mean brightness of the part of the surface it shows, so a few flat
polygons give a round look.
"""

from __future__ import annotations

import numpy as np

__all__ = ["LIGHT_DIRECTION", "COLOURS", "BANDS", "shade", "band_colours"]

#: Unit vector pointing towards the key light: from the character's right, in front and above.
LIGHT_DIRECTION = np.array([0.75, 0.55, 1.0]) / np.linalg.norm([0.75, 0.55, 1.0])

#: Colours of the scene, RGB in 0..1.
COLOURS = {
    "shirt": (0.36, 0.45, 0.62),
    "trousers": (0.25, 0.27, 0.33),
    "skin": (0.93, 0.73, 0.58),
    "palm": (1.00, 0.80, 0.72),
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

# Shading: colour * (ambient + hemisphere + diffuse * max(0, n.L)) + specular.
_AMBIENT = 0.34
_HEMISPHERE = 0.14
_DIFFUSE = 0.62
_SPECULAR = 0.10

#: Band radii of a shaded capsule or disc, fractions of its radius (outermost first), shape (5,).
BANDS = np.array([1.0, 0.8, 0.6, 0.4, 0.2])


def shade(base, normal, view, light=LIGHT_DIRECTION, lambert_scale=1.0, specular=True, shininess=24):
    """Colour of surface points from their normals and the directions to the eye.

    Parameters
    ----------
    base : array_like of shape (..., 3)
        Surface colour, RGB in 0..1.
    normal : ndarray of shape (..., 3)
        Unit surface normals.
    view : ndarray of shape (..., 3)
        Unit vectors towards the eye (broadcast with ``normal``).
    light : ndarray of shape (3,)
        Unit vector towards the light.
    lambert_scale : float
        Factor of the diffuse term.
    specular : bool
        Add the specular highlight (Blinn-Phong, exponent ``shininess``).

    Returns
    -------
    ndarray of shape (..., 3)
        RGB in 0..1.
    """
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


def band_colours(base, n_c, across, sigma, view):
    """Colours of the shading bands of capsules or discs, shape (len(BANDS), n, 3).

    A band of radius fraction ``f`` is centred ``(1 - f) * sigma`` radii
    towards the light, so the bands nest towards the brightest normal.  On the
    silhouette, the point at offset ``u`` (in radii, along ``across``) has the
    normal ``sqrt(1 - u^2) n_c + u across``; each band takes the mean
    brightness of the ring it leaves visible around the next band, the last
    band that of its centre (plus a specular touch).

    Parameters
    ----------
    base : ndarray (n, 3)
        Surface colours, RGB in 0..1.
    n_c : ndarray (n, 3)
        Normal at the centre of the silhouette (towards the eye).
    across : ndarray (n, 3)
        Unit vector perpendicular to ``n_c``, in the picture plane, towards the light side.
    sigma : ndarray (n,)
        Offset of the brightest visible normal, in radii (0 .. 1).
    view : ndarray (n, 3)
        Unit vector towards the eye.
    """
    f = BANDS
    c = (1.0 - f)[:, None] * sigma[None]

    def brightness(u, specular=False):
        u = np.clip(u, -0.999, 0.999)
        n = np.sqrt(1.0 - u * u)[..., None] * n_c[None] + u[..., None] * across[None]
        return shade(base[None], n, view[None], specular=specular, shininess=16)

    left = c - f[:, None]
    right = c + f[:, None]
    u_left = 0.5 * (left[:-1] + left[1:])
    u_right = 0.5 * (right[:-1] + right[1:])
    wl = (1.0 + sigma)[None, :, None]
    wr = (1.0 - sigma)[None, :, None]
    rings = (wl * brightness(u_left) + wr * brightness(u_right)) / (wl + wr)
    centre = brightness(c[-1:], specular=True)
    return np.concatenate([rings, centre])
