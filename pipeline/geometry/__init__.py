"""Geometry layer: trimesh builders returning `Shape`s (docs/design.md §2).

Imports numpy, trimesh, ``pipeline.palette`` and ``pipeline.algebra`` only.
Conventions shared by all builders (see ``pipeline.geometry.tubes``): outward
counter-clockwise winding, exact shading normals in ``Shape.normals`` with split
vertices at creases (watertight after ``merge_vertices()``), optional
per-vertex linear-RGB ``Shape.colours``.
"""

from pipeline.geometry.export import export
from pipeline.geometry.glyphs import angle_arc, arc_midpoint, arrow, marker, revolve, triad
from pipeline.geometry.motion import arc_points, bead_path, growing_segment, steady_arc
from pipeline.geometry.shape import Shape, flatten
from pipeline.geometry.surfaces import disc, great_circle, grid_surface, plate, shell, sphere, sphere_curve, torus
from pipeline.geometry.tubes import curve_tube, frame_tube, ribbon

__all__ = [
    "Shape",
    "angle_arc",
    "arc_points",
    "arc_midpoint",
    "arrow",
    "bead_path",
    "curve_tube",
    "disc",
    "export",
    "flatten",
    "frame_tube",
    "great_circle",
    "grid_surface",
    "growing_segment",
    "marker",
    "plate",
    "revolve",
    "ribbon",
    "shell",
    "sphere",
    "sphere_curve",
    "steady_arc",
    "torus",
    "triad",
]
