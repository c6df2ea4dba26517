"""Pictures, videos and figures of a motion (headless: matplotlib Agg, numpy, imageio)."""

from .figures import plot_errors, plot_expressivity, plot_speed_profiles
from .video import render_frame, render_frames, write_png, write_pngs, write_video, write_videos

__all__ = [
    "render_frame",
    "render_frames",
    "write_video",
    "write_videos",
    "write_png",
    "write_pngs",
    "plot_speed_profiles",
    "plot_errors",
    "plot_expressivity",
]
