"""The public API for scene modules: everything a figure needs, nothing about rendering.

    from pipeline.scene import *

gives the registry decorator, the stage vocabulary (Stage, Label, Camera), the
geometry builders, the palette and the algebra modules.  Scenes describe what is
shown; the pipeline renders, denoises, labels, writes and caches.
"""

from pipeline import palette
from pipeline.algebra import complex2d, frames, quaternion
from pipeline.figures import figure, motion_frame
from pipeline.geometry import (
    Shape,
    angle_arc,
    arc_midpoint,
    arc_points,
    arrow,
    curve_tube,
    disc,
    frame_tube,
    great_circle,
    grid_surface,
    growing_segment,
    marker,
    plate,
    ribbon,
    shell,
    sphere,
    sphere_curve,
    steady_arc,
    triad,
)
from pipeline.stage import Camera, Label, Stage, steady_studio_bounds

__all__ = [
    "Camera", "Label", "Shape", "Stage", "angle_arc", "arc_midpoint", "arc_points", "arrow", "complex2d",
    "curve_tube", "disc", "figure", "frame_tube", "frames", "great_circle", "grid_surface", "growing_segment",
    "marker", "motion_frame", "palette", "plate", "quaternion", "ribbon", "shell", "sphere", "sphere_curve",
    "steady_arc", "steady_studio_bounds", "triad",
]
