"""The public API for scene modules: everything a figure needs, nothing about rendering.

    from pipeline.scene import *

gives the registry decorator, the stage vocabulary (Stage, Label, Camera), the
geometry builders, the palette and the algebra modules.  Scenes describe what is
shown; the pipeline renders, denoises, labels, writes and caches.
"""

from pipeline import palette
from pipeline.algebra import complex2d, frames, quaternion
from pipeline.figures import figure
from pipeline.geometry import (
    Shape,
    angle_arc,
    arc_midpoint,
    arrow,
    curve_tube,
    disc,
    frame_tube,
    great_circle,
    grid_surface,
    marker,
    plate,
    ribbon,
    shell,
    sphere,
    sphere_curve,
    triad,
)
from pipeline.stage import Camera, Label, Stage

__all__ = [
    "Camera", "Label", "Shape", "Stage", "angle_arc", "arc_midpoint", "arrow", "complex2d", "curve_tube",
    "disc", "figure", "frame_tube", "frames", "great_circle", "grid_surface", "marker", "palette", "plate",
    "quaternion", "ribbon", "shell", "sphere", "sphere_curve", "triad",
]
