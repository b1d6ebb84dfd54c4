"""Glyphs whose mesh keeps one structure while they move, for animations.

An animation's frames must share one scene structure (same shapes, same vertex counts) so Dr.Jit
compiles its kernels once (docs/design.md §5).  `angle_arc` picks its sample count from the angle;
`steady_arc` uses a fixed count, and `growing_segment` draws a growing piece of a curve with a fixed
count, reduced to a stub of length `STUB` (hidden under a marker) before it starts.
"""

import numpy as np
import trimesh

from pipeline.checks import positive
from pipeline.geometry.glyphs import arrow
from pipeline.geometry.shape import Shape
from pipeline.geometry.tubes import curve_tube

STUB = 1e-3  # the drawn length of a piece that has not started yet (under the marker where it will start)


def arc_points(axis, angle, *, radius, start, center, pitch, samples=97):
    """`samples` points center + radius·R(axis, φ)·ŝ + pitch·φ/2π·axis for φ from 0 to `angle` (as angle_arc)."""
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    s = np.asarray(start, float) - (np.asarray(start, float) @ n) * n
    s /= np.linalg.norm(s)
    phi = np.linspace(0.0, float(angle), samples)[:, None]
    return (np.asarray(center, float) + radius * (np.cos(phi) * s + np.sin(phi) * np.cross(n, s))
            + pitch * np.abs(phi) / (2 * np.pi) * n)


def steady_arc(axis, angle, *, radius, start, center, pitch, tube_radius=0.012, material="angle", samples=97):
    """An angle arc with an arrowhead whose mesh has the same vertex count at every angle > 0.

    Returns [arc]: one Shape (role "arc", anchored along the arc, like `angle_arc`'s): a tube along
    `arc_points` to where the head begins, and an arrowhead along the arc's last stretch ending exactly
    at the point of `angle`.  An arc shorter than two arrowheads (12 tube radii along it) is drawn
    thinner in proportion, so at angle 0 it vanishes instead of leaving a speck.
    """
    angle = max(float(angle), 1e-3)
    tube_radius = float(tube_radius) * min(1.0, angle / (12.0 * float(tube_radius) / float(radius)))
    head = min(6.0 * tube_radius / radius, 0.5 * angle)  # radians of arc under the head
    body = arc_points(axis, angle - 0.75 * head, radius=radius, start=start, center=center, pitch=pitch,
                      samples=samples)
    tip_pts = arc_points(axis, angle, radius=radius, start=start, center=center, pitch=pitch, samples=samples)
    foot = arc_points(axis, angle - head, radius=radius, start=start, center=center, pitch=pitch, samples=2)[-1]
    tube = curve_tube(body, radius=tube_radius, material=material)
    head = arrow(foot, tip_pts[-1], radius=tube_radius, head_length=0.999 * np.linalg.norm(tip_pts[-1] - foot),
                 head_radius=2.5 * tube_radius, material=material)
    mesh = trimesh.Trimesh(np.concatenate([tube.mesh.vertices, head.mesh.vertices]),
                           np.concatenate([tube.mesh.faces, head.mesh.faces + len(tube.mesh.vertices)]),
                           process=False, validate=False)
    anchor = np.concatenate([np.asarray(center, float)[None], tip_pts[:: max(1, samples // 12)], tip_pts[-1:]])
    return [Shape(mesh, material, np.concatenate([tube.vertex_normals(), head.vertex_normals()]), None,
                  "angle_arc", "arc", anchor)]


def growing_segment(curve, lo, hi, value, *, samples=48):
    """Parameters of the drawn part of a piece [lo, hi] of a curve at parameter `value`: `samples`
    values from lo to clip(value, lo + stub, hi), where stub makes the piece `STUB` long at the start.

    `curve(u)` maps parameters (m,) to points (m, 3); the result is those points (samples, 3).
    """
    u = np.linspace(lo, hi, 257)
    p = curve(u)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    u_stub = float(np.interp(STUB, arc, u)) if arc[-1] > STUB else hi
    end = min(max(float(value), u_stub), hi)
    return curve(np.linspace(lo, end, samples))



def bead_path(centres, radius: float, *, colours=None, material="north", subdivisions: int = 1, name="beads"):
    """A path drawn as overlapping beads: one Shape of len(centres) icospheres, one per point.

    Unlike a tube it needs no tangent, so it draws cusps, retraced stretches and jumps (a path on S³
    crossing from one ball to the other) with the same mesh at every frame: its vertex count
    depends on len(centres) only.  Beads closer than `radius` read as a tube.

    Parameters
    ----------
    centres : (n, 3) array_like
        Bead centres, n >= 1.
    radius : float
        Bead radius, > 0.
    colours : (n, 3) array_like, optional
        Linear RGB per bead (e.g. ``hemisphere_colours``); None keeps the material's colour.
    material, name : as for ``marker``.
    subdivisions : int
        Icosphere subdivisions (1: 42 vertices a bead).

    Returns
    -------
    Shape

    Examples
    --------
    >>> s = bead_path(np.zeros((5, 3)), 0.1)
    >>> s.mesh.vertices.shape
    (210, 3)
    """
    c = np.asarray(centres, dtype=float)
    if c.ndim != 2 or c.shape[1] != 3 or len(c) < 1 or not np.isfinite(c).all():
        raise ValueError(f"centres must be finite points of shape (n, 3) with n >= 1, got {c.shape}")
    radius = positive(radius, "radius")
    ico = trimesh.creation.icosphere(subdivisions=int(subdivisions), radius=1.0)
    unit = np.asarray(ico.vertices) / np.linalg.norm(ico.vertices, axis=1, keepdims=True)
    m = len(unit)
    verts = (c[:, None, :] + radius * unit[None]).reshape(-1, 3)
    faces = (np.asarray(ico.faces)[None] + m * np.arange(len(c))[:, None, None]).reshape(-1, 3)
    vc = None
    if colours is not None:
        col = np.asarray(colours, dtype=float)
        if col.shape != c.shape:
            raise ValueError(f"colours must have shape {c.shape} (one linear RGB per bead), got {col.shape}")
        vc = np.repeat(col, m, axis=0)
    mesh = trimesh.Trimesh(verts, faces, process=False, validate=False)
    return Shape(mesh, material, np.tile(unit, (len(c), 1)), vc, name)
