"""Spheres, shells, discs, circles and curves drawn on spheres.

All results are closed solids with outward normals passed explicitly in
``Shape.normals`` (radial for spheres, flat for the faces of a disc, with split
vertices at the disc's rims); see ``pipeline.geometry.tubes`` for the common
conventions.
"""

from __future__ import annotations

import numpy as np
import trimesh

from pipeline.algebra.frames import as_curve
from pipeline.checks import as_unit_vec3, as_vec3, positive
from pipeline.geometry.glyphs import axis_basis, marker, revolve
from pipeline.geometry.shape import Shape
from pipeline.geometry.tubes import curve_tube
from pipeline.palette import Material

__all__ = ["disc", "great_circle", "shell", "sphere", "sphere_curve", "torus"]


def sphere(
    center=(0.0, 0.0, 0.0),
    radius: float = 1.0,
    *, material: str | Material = "glass",
    subdivisions: int = 4,
    name: str = "sphere",
) -> Shape:
    """An icosphere (2562 vertices at subdivisions=4) with exact radial normals."""
    return marker(center, radius, material=material, subdivisions=subdivisions, name=name)


def shell(
    center=(0.0, 0.0, 0.0),
    radius: float = 1.0,
    *, thickness: float = 0.01,
    material: str | Material = "shell",
    subdivisions: int = 4,
    name: str = "shell",
) -> Shape:
    """A thin closed spherical shell: the outer sphere of ``radius`` plus an inner
    sphere of ``radius - thickness`` facing inward (towards the centre), so the
    solid between them has positive volume (two watertight components)."""
    radius = positive(radius, "radius")
    thickness = positive(thickness, "thickness")
    if thickness >= radius:
        raise ValueError(f"thickness ({thickness}) must be smaller than radius ({radius})")
    outer = sphere(center, radius, material=material, subdivisions=subdivisions)
    c = as_vec3(center, "center")
    unit = outer.normals
    k = len(unit)
    verts = np.concatenate([outer.mesh.vertices, c + (radius - thickness) * unit])
    faces = np.concatenate([outer.mesh.faces, outer.mesh.faces[:, ::-1] + k])
    mesh = trimesh.Trimesh(verts, faces, process=False, validate=False)
    return Shape(mesh, material, np.concatenate([unit, -unit]), None, name)


def disc(
    center=(0.0, 0.0, 0.0),
    normal=(0.0, 0.0, 1.0),
    radius: float = 1.0,
    *, thickness: float = 0.01,
    material: str | Material = "ghost",
    sides: int = 96,
    name: str = "disc",
) -> Shape:
    """A thin closed cylinder (a coin) centred on ``center``, faces perpendicular to
    ``normal``, ``thickness`` thick; flat faces and rim have their own vertices."""
    radius = positive(radius, "radius")
    h = positive(thickness, "thickness") / 2
    sections = [[(0.0, -h), (radius, -h)], [(radius, -h), (radius, h)], [(radius, h), (0.0, h)]]
    return revolve(sections, center, normal, sides=sides, material=material, name=name)


def _circle(normal, radius, center, samples):
    e1, e2, _ = axis_basis(as_unit_vec3(normal, "normal"))
    phi = 2 * np.pi * np.arange(samples) / samples
    return as_vec3(center, "center") + radius * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)


def great_circle(
    normal=(0.0, 0.0, 1.0),
    radius: float = 1.0,
    center=(0.0, 0.0, 0.0),
    *, tube_radius: float = 0.01,
    material: str | Material = "curve",
    samples: int = 256,
    sides: int = 16,
    name: str = "great_circle",
) -> Shape:
    """A closed thin tube along the circle of ``radius`` about ``center`` in the plane
    perpendicular to ``normal`` (a great circle of the sphere of that radius),
    running counter-clockwise about ``normal``."""
    radius = positive(radius, "radius")
    samples = int(samples)
    if samples < 3:
        raise ValueError(f"samples must be at least 3, got {samples}")
    pts = _circle(normal, radius, center, samples)
    return curve_tube(pts, tube_radius, closed=True, material=material, sides=sides, name=name)


def sphere_curve(
    points,
    radius: float = 1.0,
    *, lift: float = 1.002,
    tube_radius: float = 0.012,
    closed: bool = False,
    material: str | Material = "curve",
    colours=None,
    center=(0.0, 0.0, 0.0),
    sides: int = 16,
    name: str = "sphere_curve",
) -> Shape:
    """A thin tube along a curve on the sphere of ``radius`` about ``center``.

    Each point is pushed radially onto the sphere of ``radius·lift`` (lift
    slightly above 1 keeps the tube from sinking into a drawn sphere), then
    tubed twist-free (``curve_tube``).  Every vertex is within ``tube_radius`` of
    that lifted sphere.  Pass points dense enough that chords follow the sphere.
    """
    radius = positive(radius, "radius")
    lift = positive(lift, "lift")
    c = as_vec3(center, "center")
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("points must be finite")
    d = p - c
    r = np.linalg.norm(d, axis=1)
    if (r < 1e-12).any():
        raise ValueError(f"point {int(np.argmax(r < 1e-12))} is at the sphere's centre: no direction")
    on = as_curve(c + radius * lift * d / r[:, None], closed)
    return curve_tube(on, tube_radius, closed=closed, material=material, colours=colours, sides=sides, name=name)


def torus(
    major_radius: float = 1.0,
    minor_radius: float = 0.25,
    center=(0.0, 0.0, 0.0),
    normal=(0.0, 0.0, 1.0),
    *, material: str | Material = "shell",
    major_samples: int = 128,
    minor_sides: int = 48,
    name: str = "torus",
) -> Shape:
    """A torus of revolution about ``normal`` (closed, watertight, exact normals)."""
    major_radius = positive(major_radius, "major_radius")
    minor_radius = positive(minor_radius, "minor_radius")
    if minor_radius >= major_radius:
        raise ValueError("minor_radius must be smaller than major_radius")
    pts = _circle(normal, major_radius, center, int(major_samples))
    return curve_tube(pts, minor_radius, closed=True, material=material, sides=minor_sides, name=name)


def plate(center, across, up, width, height, *, thickness=0.015, material="ghost", name="plate") -> Shape:
    """A thin rectangular plate (a mirror, a plane patch): a box of width × height × thickness
    centred on `center`, its width along `across` and its height along `up` (made
    perpendicular to `across`); the thin direction is across × up.  Flat faces with their own
    vertices and normals (crisp edges), outward winding; watertight after merging vertices."""
    c = as_vec3(center, "center")
    a = as_unit_vec3(across, "across")
    u = as_vec3(up, "up")
    u = u - (u @ a) * a
    if np.linalg.norm(u) < 1e-9:
        raise ValueError("plate: `up` must not be parallel to `across`")
    u = u / np.linalg.norm(u)
    width, height = positive(width, "width"), positive(height, "height")
    thickness = positive(thickness, "thickness")
    w = np.cross(a, u)
    half = np.array([width, height, thickness]) / 2
    axes = np.stack([a, u, w])  # rows: local x, y, z
    verts, norms, faces = [], [], []
    for k in range(3):  # faces ⟂ local axis k, at ±half[k]
        i, j = (k + 1) % 3, (k + 2) % 3  # (i, j, k) cyclic: e_i × e_j = e_k
        for s in (1.0, -1.0):
            corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
            base = len(verts)
            for ci, cj in corners:
                local = np.zeros(3)
                local[k] = s * half[k]
                local[i] = ci * half[i]
                local[j] = cj * half[j] * s  # mirrored order on the −side keeps the winding outward
                verts.append(c + local @ axes)
                norms.append(s * axes[k])
            faces += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    mesh = trimesh.Trimesh(np.array(verts), np.array(faces), process=False, validate=False)
    return Shape(mesh, material, np.array(norms), None, name)


def grid_surface(points, *, material="curve", colours=None, wrap_u: bool = False, wrap_v: bool = False,
                 name: str = "grid_surface") -> Shape:
    """Triangulate points (nu, nv, 3) on a parameter grid; colours (nu, nv, 3) linear RGB or None.

    wrap_u / wrap_v join the last row / column to the first (the grid then must not repeat
    them).  Smooth shading from trimesh's area-weighted vertex normals, oriented away from the
    grid's centroid on average (right for closed surfaces such as tori).
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3 or p.shape[0] < 2 or p.shape[1] < 2:
        raise ValueError(f"grid_surface needs points of shape (nu >= 2, nv >= 2, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("grid_surface: points must be finite")
    nu, nv = p.shape[:2]
    idx = np.arange(nu * nv).reshape(nu, nv)
    iu = np.arange(nu if wrap_u else nu - 1)
    iv = np.arange(nv if wrap_v else nv - 1)
    a = idx[iu[:, None], iv[None, :]]
    b = idx[(iu[:, None] + 1) % nu, iv[None, :]]
    c = idx[(iu[:, None] + 1) % nu, (iv[None, :] + 1) % nv]
    d = idx[iu[:, None], (iv[None, :] + 1) % nv]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    verts = p.reshape(-1, 3)
    mesh = trimesh.Trimesh(verts, faces, process=False, validate=False)
    normals = np.asarray(mesh.vertex_normals)
    if np.sum(normals * (verts - verts.mean(axis=0))) < 0:
        mesh = trimesh.Trimesh(verts, faces[:, ::-1], process=False, validate=False)
        normals = np.asarray(mesh.vertex_normals)
    cols = None if colours is None else np.asarray(colours, dtype=np.float64).reshape(-1, 3)
    return Shape(mesh, material, normals, cols, name)
