"""Shared vocabulary of the Part IV (Clifford algebra) figures: colours, mirrors, Cl(3) vectors.

Palette meaning in Part IV (on top of pipeline.palette):
    the vector acted on, x        slate        ("curve")
    its final image               violet       (IMAGE)
    an intermediate image         light violet (MIDWAY)
    mirror normals m, n           gold         ("axis", like a rotation axis)
    mirrors (planes ⊥ m, ⊥ n)     translucent blue / green plates (MIRROR_M, MIRROR_N)
    bivector planes               translucent amber plate (PLANE)
    angles                        magenta      ("angle")
    R and −R (sign of the scalar) warm / cool  ("north" / "south")
"""

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

from pipeline.algebra import clifford
from pipeline.palette import Material, srgb_to_linear
from pipeline.scene import Shape

CL2 = clifford.Algebra(2)
CL3 = clifford.Algebra(3)

IMAGE = Material("plastic", srgb_to_linear("#7b3fa0"))
MIDWAY = Material("plastic", srgb_to_linear("#c39bd6"))
MIRROR_M = Material("plastic", srgb_to_linear("#7fa8d8"), roughness=0.15, opacity=0.35)
MIRROR_N = Material("plastic", srgb_to_linear("#8cc99a"), roughness=0.15, opacity=0.35)
PLANE = Material("plastic", srgb_to_linear("#f2c46d"), roughness=0.2, opacity=0.35)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def vec(coords, alg=CL3) -> clifford.Multivector:
    """Coordinates -> the Clifford vector Σ c_i e_i."""
    return alg.vector(coords)


def coords(v: clifford.Multivector) -> np.ndarray:
    """A Clifford vector -> its coordinates (checks it has no other grades)."""
    if set(v.grades_present()) - {1}:
        raise ValueError(f"expected a vector, got grades {v.grades_present()}")
    return np.asarray(v.vector_coefficients(), dtype=float)



def convex_solid(points, material, name: str = "convex_solid"):
    """The convex hull of `points` (n, 3) as a flat-shaded closed mesh: each triangle has its own vertices
    and its outward face normal (a translucent cell, a polyhedron), so edges stay crisp."""
    pts = np.asarray(points, dtype=float)
    hull = ConvexHull(pts)
    verts, norms = [], []
    for tri, eq in zip(hull.simplices, hull.equations, strict=True):
        a, b, c = pts[tri]
        if np.cross(b - a, c - a) @ eq[:3] < 0:  # wind every triangle outward
            b, c = c, b
        verts += [a, b, c]
        norms += [eq[:3]] * 3
    faces = np.arange(len(verts)).reshape(-1, 3)
    mesh = trimesh.Trimesh(np.array(verts), faces, process=False, validate=False)
    return Shape(mesh, material, np.array(norms, dtype=float), None, name)
