"""The frames of the character video: the layers of the scene put together, drawn on the CPU.

The picture is built in three layers, all in numpy and the Agg rasteriser of
matplotlib (no OpenGL, no display):

1. **Static layers** (:mod:`~asmm.render.backdrop`), computed once per
   camera and body height: the backdrop, the floor and the ray-traced fixed
   part of the body, with a per-pixel depth map.
2. **Soft shadows** of the limbs on the floor, computed per frame
   (:func:`~asmm.render.backdrop.paint_background`).
3. **Limbs** (:mod:`~asmm.render.limbs`), drawn per frame as filled
   polygons by Agg, with the target markers and the fading trail of the
   wrists.  Items are sorted back to front (painter's algorithm); an item
   that lies behind the static body at one of its sample points is drawn
   before the body layer, the others after it.

The caption, the clock and the legend (:mod:`~asmm.render.text`) are pasted
last.  The camera is :mod:`~asmm.render.camera`, the light and colours
:mod:`~asmm.render.shading`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.transforms import IdentityTransform

from ..character.arm import SIDES
from ..character.body import Character
from .backdrop import arm_shadow_capsules, paint_background, static_layers
from .camera import DEFAULT_SIZE, Camera, view_camera
from .limbs import LimbPainter
from .outlines import N_VERTICES
from .text import TextStamps, caption_rows, paste

__all__ = ["FrameRenderer"]


class FrameRenderer:
    """Draws frames of one character seen by one camera, reusing one Agg canvas.

    Parameters
    ----------
    character : Character
    size : tuple of 2 int
        Image (width, height) [px]; :data:`~asmm.render.camera.DEFAULT_SIZE` by default, the videos' size.
    camera : Camera, optional
        Defaults to the front view of :func:`~asmm.render.camera.view_camera`.

    Notes
    -----
    Call :meth:`draw` with the bone frames of one pose; it returns an array
    of shape (H, W, 3), uint8.  The static layers are computed once and
    shared (cached) by renderers of the same camera and body height.
    """

    def __init__(self, character: Character, size=DEFAULT_SIZE, camera: Camera | None = None):
        self.character = character
        self.size = (int(size[0]), int(size[1]))
        self.camera = camera if camera is not None else view_camera(character, "front", self.size, bottom_rows=caption_rows(self.size))
        self.static = static_layers(self.camera, float(character.height))
        w, h = self.size
        self._limbs = LimbPainter(character, self.camera, h / 480.0)  # pixel sizes are given for 480 rows
        self.scale = self._limbs.scale
        self.figure = Figure(figsize=(w / 72.0, h / 72.0), dpi=72)
        self._renderer = RendererAgg(w, h, 72)
        ident = IdentityTransform()
        self._back = PolyCollection(np.zeros((0, N_VERTICES, 2)), transform=ident, antialiased=True)
        self._front = PolyCollection(np.zeros((0, N_VERTICES, 2)), transform=ident, antialiased=True)
        for coll in (self._back, self._front):
            coll.set_joinstyle("round")
            self.figure.add_artist(coll)
        self._text = TextStamps(self.size)
        #: Sides ("right", "left") listed in the legend of the target colours; empty for none.
        self.legend = SIDES
        # the fixed body, split into opaque pixels (copied) and edge pixels (blended)
        st = self.static
        alpha = st.body_alpha[..., 0]
        self._body_opaque = (alpha > 0.999)[..., None]
        self._body_u8 = np.clip(st.body_rgb + 0.5, 0, 255).astype(np.uint8)
        self._body_edge = np.nonzero((alpha > 0.001) & (alpha <= 0.999))
        self._body_edge_rgb = st.body_rgb[self._body_edge]
        self._body_edge_keep = 1.0 - st.body_alpha[self._body_edge]

    def _paste_body(self, buf):
        """Paste the fixed body into ``buf`` (H, W, 4): opaque pixels copied, edge pixels blended."""
        y0, y1, x0, x1 = self.static.body_box
        region = buf[y0:y1, x0:x1, :3]
        np.copyto(region, self._body_u8, where=self._body_opaque)
        e = self._body_edge
        region[e] = (self._body_edge_rgb + region[e] * self._body_edge_keep + 0.5).astype(np.uint8)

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
        pos = self._limbs.positions(frames)
        items = self._limbs.items(frames, pos, targets, trails)
        polys, face, edge, width, depth, order, samples = items.arrays()
        # in front of or behind the fixed body?
        sxy, sdepth = self.camera.project(samples)
        ix = np.clip(sxy[..., 0].astype(int), 0, w - 1)
        iy = np.clip(sxy[..., 1].astype(int), 0, h - 1)
        inside = (sxy[..., 0] >= 0) & (sxy[..., 0] < w) & (sxy[..., 1] >= 0) & (sxy[..., 1] < h)
        body = self.static.body_depth[iy, ix]
        behind = np.any(inside & (sdepth > body + 0.01 * self.scale), axis=1)
        polys[..., 1] = h - polys[..., 1]  # display coordinates: y up (polys is a new array)


        def draw_items(coll, mask):
            """Draw the items of ``mask`` with ``coll``, back to front."""
            idx = np.flatnonzero(mask)
            if idx.size == 0:
                return
            sort = idx[np.lexsort((order[idx], -depth[idx]))]
            coll.set_verts(polys[sort])
            coll.set_facecolor(face[sort])
            coll.set_edgecolor(edge[sort])
            coll.set_linewidth(width[sort])
            coll.draw(self._renderer)

        buf = np.asarray(self._renderer.buffer_rgba())
        paint_background(self.static, self.camera, arm_shadow_capsules(pos, self.scale), buf)
        draw_items(self._back, behind)
        self._paste_body(buf)
        draw_items(self._front, ~behind)
        if caption:
            paste(buf, self._text.caption(caption))
        if time is not None:
            for stamp in self._text.clock(time):
                paste(buf, stamp)
        if self.legend:
            paste(buf, self._text.legend(tuple(self.legend)))
        out = np.empty((h, w, 3), dtype=np.uint8)
        for channel in range(3):  # a copy per channel: several times faster than one of buf[..., :3]
            out[..., channel] = buf[..., channel]
        return out
