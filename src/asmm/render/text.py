"""Text of the frames: the caption, the clock and the legend of the target colours.

Text is rendered by Agg once into *stamps* (the premultiplied colour and the
alpha of the pixels it covers) and pasted with numpy (:func:`paste`): the
caption once per string, the clock once per character cell, the legend once
per list of sides.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import IdentityTransform

from .shading import COLOURS

__all__ = ["TextStamps", "caption_rows", "paste"]


def caption_rows(size) -> float:
    """Rows [px] at the bottom of an image of ``size`` (width, height) that the caption's box may cover.

    The box's top is about 0.105 font units above the bottom edge (a font unit is the height of a
    4:3 image, or three quarters of the width of a narrower one); this leaves a little more.
    """
    w, h = int(size[0]), int(size[1])
    return 0.12 * min(h, 0.75 * w)


def paste(buf, stamp) -> None:
    """Blend a stamp of :class:`TextStamps` into a picture.

    Parameters
    ----------
    buf : ndarray of shape (H, W, 3 or 4), uint8
        The picture, changed in place.
    stamp : tuple (y0, x0, rgb, keep) or None
        Top-left pixel of the stamp, its premultiplied colour (h, w, 3) in 0..255
        and one minus its alpha (h, w, 1); None (an empty stamp) pastes nothing.
    """
    if stamp is None:
        return
    y0, x0, rgb, keep = stamp
    region = buf[y0:y0 + rgb.shape[0], x0:x0 + rgb.shape[1], :3]
    region[...] = (rgb + region * keep + 0.5).astype(np.uint8)


class TextStamps:
    """The text stamps of the frames of one image size, rendered on demand and kept.

    Parameters
    ----------
    size : tuple of 2 int
        Image (width, height) [px].  Font sizes follow the height of a 4:3
        image, or the width of a narrower one.
    """

    def __init__(self, size):
        w, h = int(size[0]), int(size[1])
        self._height = h
        self._figure = Figure(figsize=(w / 72.0, h / 72.0), dpi=72)
        self._scratch = RendererAgg(w, h, 72)
        ident = IdentityTransform()
        text = COLOURS["text"]
        fs = min(h, 0.75 * w)
        self._font = fs
        self._caption = self._figure.text(
            0.5 * w, 0.045 * fs, "", transform=ident, ha="center", va="bottom", fontsize=0.042 * fs, color=text,
            bbox=dict(boxstyle="round,pad=0.35", facecolor=(1, 1, 1, 0.78), edgecolor=(0.3, 0.33, 0.4, 0.5)))
        self._clock = self._figure.text(0.0, h - 0.045 * fs, "", transform=ident, ha="left", va="top",
                                        fontsize=0.036 * fs, color=text, family="monospace")
        self._clock.set_text("0")
        self._clock_cell = self._clock.get_window_extent(self._scratch).width
        self._clock_right = w - 0.025 * fs
        self._legend_stamps = {}
        self._caption_stamps = {}
        self._clock_stamps = {}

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

    def legend(self, sides: tuple):
        """The stamp of the legend of the target colours of ``sides`` ("right", "left"), top left."""
        if sides not in self._legend_stamps:
            fs = self._font
            texts, y = [], self._height - 0.045 * fs
            for side in sides:
                texts.append(Text(0.025 * fs, y, "\u25cf", ha="left", va="top", fontsize=0.034 * fs,
                                  color=COLOURS[side]))
                texts.append(Text(0.057 * fs, y, f"{side} hand target", ha="left", va="top",
                                  fontsize=0.030 * fs, color=COLOURS["text"]))
                y -= 0.045 * fs
            for t in texts:
                t.set_figure(self._figure)
                t.set_transform(IdentityTransform())
            self._legend_stamps[sides] = self._stamp(texts)
        return self._legend_stamps[sides]

    def caption(self, caption: str):
        """The stamp of ``caption`` in a rounded box, bottom centre.

        Up to 65 strings are kept; then the store is emptied and starts again.
        """
        if caption not in self._caption_stamps:
            if len(self._caption_stamps) > 64:
                self._caption_stamps.clear()
            self._caption.set_text(caption)
            self._caption_stamps[caption] = self._stamp([self._caption])
        return self._caption_stamps[caption]

    def clock(self, time: float) -> list:
        """The stamps of the characters of ``"t = <time> s"`` (2 decimals), right-aligned at the top right."""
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
