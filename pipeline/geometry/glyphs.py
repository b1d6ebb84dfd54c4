"""Arrows, frame triads, angle arcs and point markers.

Solids of revolution (arrow shafts, cones, discs) come from ``revolve``: a
profile in the (r, z) half-plane turned about an axis.  Each straight section of
the profile gets its own vertices with its own exact normal, so creases (the
rim of a cap, the foot of a cone) shade sharp; a cone's apex is split into one
vertex per slice with that slice's normal.  Meshes are watertight after
``merge_vertices()`` by position, and normals are passed in ``Shape.normals``
(see ``pipeline.geometry.tubes`` for the common conventions).
"""

from __future__ import annotations

import numpy as np
import trimesh

from pipeline.algebra.frames import perpendicular
from pipeline.checks import as_unit_vec3, as_vec3, positive
from pipeline.geometry.shape import Shape
from pipeline.geometry.tubes import curve_tube
from pipeline.palette import Material

__all__ = ["angle_arc", "arc_midpoint", "arrow", "marker", "revolve", "triad"]


def axis_basis(axis: np.ndarray):
    """Right-handed (e1, e2, d) with d = axis (unit) and e1 = perpendicular(axis)."""
    e1 = perpendicular(axis)
    return e1, np.cross(axis, e1), axis


def _revolve_arrays(sections, sides: int):
    """Vertices, faces, normals of a solid of revolution in local coordinates.

    sections: list of (k, 2) arrays of (r, z) rows, the whole profile running
    counter-clockwise in the (r, z) half-plane (from the bottom pole to the top
    pole via r > 0), which makes the surface face outward.  Consecutive sections
    share their boundary row (a crease).  Rows with r = 0 are poles.
    """
    theta = 2 * np.pi * np.arange(sides) / sides
    mid = theta + np.pi / sides
    j = np.arange(sides)
    jn = (j + 1) % sides
    verts, norms, faces = [], [], []
    base = 0
    for sec in sections:
        sec = np.asarray(sec, dtype=np.float64)
        seg = np.diff(sec, axis=0)
        seg_n = np.stack([seg[:, 1], -seg[:, 0]], axis=1)  # outward normal (dz, -dr)
        seg_n /= np.linalg.norm(seg_n, axis=1, keepdims=True)
        row_n = np.empty_like(sec)
        row_n[0], row_n[-1] = seg_n[0], seg_n[-1]
        if len(sec) > 2:
            avg = seg_n[:-1] + seg_n[1:]
            row_n[1:-1] = avg / np.linalg.norm(avg, axis=1, keepdims=True)
        rows = []
        for (r, z), (nr, nz) in zip(sec, row_n, strict=True):
            ang = mid if r == 0.0 else theta  # pole copies sit at slice centres
            c, s = np.cos(ang), np.sin(ang)
            verts.append(np.stack([r * c, r * s, np.full(sides, z)], axis=1))
            norms.append(np.stack([nr * c, nr * s, np.full(sides, nz)], axis=1))
            rows.append((base, r == 0.0))
            base += sides
        for (a, a_pole), (b, b_pole) in zip(rows[:-1], rows[1:], strict=True):
            if a_pole and b_pole:
                continue
            if a_pole:  # the pole copy a + j closes slice j
                faces.append(np.stack([a + j, b + jn, b + j], axis=1))
            elif b_pole:
                faces.append(np.stack([a + j, a + jn, b + j], axis=1))
            else:
                faces.append(np.stack([a + j, a + jn, b + j], axis=1))
                faces.append(np.stack([a + jn, b + jn, b + j], axis=1))
    return np.concatenate(verts), np.concatenate(faces), np.concatenate(norms)


def revolve(
    sections,
    origin=(0.0, 0.0, 0.0),
    axis=(0.0, 0.0, 1.0),
    *, sides: int = 24,
    material: str | Material = "curve",
    name: str = "revolve",
) -> Shape:
    """A closed solid of revolution about ``axis`` through ``origin``.

    sections: list of (k, 2) arrays of (r, z) profile rows, the profile going
    counter-clockwise in the (r, z) half-plane from a pole on the axis (r = 0) to
    another; each section is smooth inside and creased where it meets the next.
    z is measured along ``axis`` from ``origin``.
    """
    sides = int(sides)
    if sides < 3:
        raise ValueError(f"sides must be at least 3, got {sides}")
    origin = as_vec3(origin, "origin")
    e1, e2, d = axis_basis(as_unit_vec3(axis, "axis"))
    checked = []
    for k, sec in enumerate(sections):
        sec = np.asarray(sec, dtype=np.float64)
        if sec.ndim != 2 or sec.shape[1] != 2 or len(sec) < 2 or not np.isfinite(sec).all():
            raise ValueError(f"profile section {k} must be a finite (k >= 2, 2) array of (r, z), got {sec.shape}")
        if (sec[:, 0] < 0).any():
            raise ValueError(f"profile section {k} has a negative radius")
        if (np.linalg.norm(np.diff(sec, axis=0), axis=1) == 0).any():
            raise ValueError(f"profile section {k} repeats a point")
        checked.append(sec)
    if not checked:
        raise ValueError("revolve needs at least one profile section")
    v, f, n = _revolve_arrays(checked, sides)
    rot = np.stack([e1, e2, d], axis=1)  # local -> world
    mesh = trimesh.Trimesh(v @ rot.T + origin, f, process=False, validate=False)
    return Shape(mesh, material, n @ rot.T, None, name)


def arrow(
    start,
    end,
    *, radius: float = 0.03,
    head_length: float | None = None,
    head_radius: float | None = None,
    material: str | Material = "axis",
    sides: int = 24,
    name: str = "arrow",
) -> Shape:
    """An arrow from ``start`` (centre of the flat base) to ``end`` (the cone's tip).

    A cylinder of ``radius`` plus a cone of ``head_radius`` (default 2.2·radius)
    and ``head_length`` (default ``min(6·radius, 0.45·length)``).  Creases (base
    rim, shaft/cone step, cone foot) are split; the apex has one vertex per slice.
    """
    a, b = as_vec3(start, "start"), as_vec3(end, "end")
    length = float(np.linalg.norm(b - a))
    if length < 1e-12 * max(1.0, float(np.abs(a).max())):
        raise ValueError("zero-length arrow: start and end coincide")
    radius = positive(radius, "radius")
    hr = 2.2 * radius if head_radius is None else positive(head_radius, "head_radius")
    hl = min(6.0 * radius, 0.45 * length) if head_length is None else positive(head_length, "head_length")
    if hr <= radius:
        raise ValueError(f"head_radius ({hr}) must exceed the shaft radius ({radius})")
    if hl > length:
        raise ValueError(f"head_length ({hl}) exceeds the arrow's length ({length})")
    zs = length - hl
    if zs > 1e-9 * length:
        sections = [
            [(0.0, 0.0), (radius, 0.0)],  # base cap
            [(radius, 0.0), (radius, zs)],  # shaft
            [(radius, zs), (hr, zs)],  # step under the head
            [(hr, zs), (0.0, length)],  # cone
        ]
    else:  # all head
        sections = [[(0.0, 0.0), (hr, 0.0)], [(hr, 0.0), (0.0, length)]]
    return revolve(sections, a, b - a, sides=sides, material=material, name=name).tagged("arrow", (a, b))


def triad(
    frame,
    origin=(0.0, 0.0, 0.0),
    *, length: float = 1.0,
    radius: float = 0.03,
    materials=("T", "N", "B"),
    style: str | None = None,
    name: str = "triad",
) -> list[Shape]:
    """Three arrows from ``origin`` along the columns of the 3x3 ``frame``.

    ``frame`` must be orthonormal to 1e-3 (left-handed frames, e.g. reflections,
    are allowed).  ``materials`` gives the arrows' materials in column order;
    ``style="ghost"`` draws all three with the "ghost" material (a reference
    frame such as the identity).  Returns ``[arrow_T, arrow_N, arrow_B]``, each
    with role "axis" (see ``Shape``).
    """
    f = np.asarray(frame, dtype=np.float64)
    if f.shape != (3, 3):
        raise ValueError(f"frame must be a 3x3 matrix, got shape {f.shape}")
    if not np.isfinite(f).all():
        raise ValueError("frame must be finite")
    err = float(np.abs(f.T @ f - np.eye(3)).max())
    if err > 1e-3:
        raise ValueError(f"frame is not orthonormal (max |F^T F - I| = {err:.2e})")
    length = positive(length, "length")
    if style == "ghost":
        materials = ("ghost",) * 3
    elif style is not None:
        raise ValueError(f"unknown triad style {style!r}; expected None or 'ghost'")
    if len(materials) != 3:
        raise ValueError(f"materials must name 3 materials, got {materials!r}")
    o = as_vec3(origin, "origin")
    return [arrow(o, o + length * f[:, k], radius=radius, material=materials[k], name=f"{name}.{'TNB'[k]}").tagged(
        "axis", (o, o + length * f[:, k])) for k in range(3)]


def _arc_setup(axis, angle, radius, start, center, pitch, tube_radius):
    n = as_unit_vec3(axis, "axis")
    angle = float(angle)
    if not np.isfinite(angle) or angle == 0.0:
        raise ValueError(f"angle must be finite and non-zero, got {angle!r}")
    radius = positive(radius, "radius")
    c = as_vec3(center, "center")
    s = perpendicular(n) if start is None else as_vec3(start, "start")
    s = s - (s @ n) * n
    if np.linalg.norm(s) < 1e-9:
        raise ValueError("start must not be parallel to axis")
    s /= np.linalg.norm(s)
    if pitch is None:
        head = 6.0 * tube_radius
        # Rise only when the arc would run into its own start.
        pitch = 4.5 * tube_radius if abs(angle) * radius > 2 * np.pi * radius - head else 0.0
    else:
        pitch = float(pitch)
        if not np.isfinite(pitch) or pitch < 0:
            raise ValueError(f"pitch must be finite and >= 0, got {pitch!r}")

    def at(phi):
        phi = np.asarray(phi, dtype=np.float64)[..., None]
        rim = np.cos(phi) * s + np.sin(phi) * np.cross(n, s)
        return c + radius * rim + pitch * np.abs(phi) / (2 * np.pi) * n

    return n, angle, radius, s, c, pitch, at


def arc_midpoint(
    axis,
    angle: float,
    *, radius: float = 0.5,
    start=None,
    center=(0.0, 0.0, 0.0),
    pitch: float | None = None,
    tube_radius: float = 0.015,
    outset: float = 0.0,
) -> np.ndarray:
    """The 3D point (3,) halfway along ``angle_arc`` with the same arguments.

    ``outset`` moves it radially away from the axis (to place a label just
    outside the arc).  ``tube_radius`` only matters for the automatic pitch.
    """
    n, angle, radius, s, c, pitch, at = _arc_setup(axis, angle, radius, start, center, pitch, tube_radius)
    p = at(angle / 2)
    radial = p - c - ((p - c) @ n) * n
    return p + float(outset) * radial / np.linalg.norm(radial)


def angle_arc(
    axis,
    angle: float,
    *, radius: float = 0.5,
    start=None,
    center=(0.0, 0.0, 0.0),
    tube_radius: float = 0.015,
    arrowhead: bool = True,
    material: str | Material = "angle",
    pitch: float | None = None,
    sides: int = 16,
    name: str = "angle_arc",
) -> Shape:
    """A thin tube along the circular arc of ``angle`` about ``axis`` (right-hand rule).

    The arc is ``center + radius·R(axis, φ)·ŝ`` for φ from 0 to ``angle`` (negative
    angles turn the other way), ŝ the unit part of ``start`` perpendicular to the
    axis (default ``perpendicular(axis)``).  With ``arrowhead`` the end is a cone
    whose tip is exactly the arc's end point.

    The Shape has role "arc" and anchor (centre, an odd number of points along the arc
    from angle 0 to the tip), for ``pipeline.lint``; ``shape.label_at(outset)`` is the arc's
    label anchor, equal to ``arc_midpoint`` with the same arguments (no need to repeat them).

    Multiple turns: the arc rises along the axis by ``pitch`` per full turn,
    ``+ pitch·|φ|/2π·axis``, so the turns of a 4π arc do not overlap.  Default
    pitch: 0 while the arc leaves room for its head before coming back to its
    start, else 4.5·tube_radius (more than head plus tube).  For animations across
    2π, pass ``pitch`` explicitly so it does not switch on between frames.
    """
    tube_radius = positive(tube_radius, "tube_radius")
    n, angle, radius, s, c, pitch, at = _arc_setup(axis, angle, radius, start, center, pitch, tube_radius)
    speed = np.hypot(radius, pitch / (2 * np.pi))  # arc length per radian
    total = abs(angle) * speed
    sign = np.sign(angle)
    head_len = min(6.0 * tube_radius, 0.5 * total) if arrowhead else 0.0
    phi_end = angle - sign * (0.75 * head_len) / speed  # tube ends inside the cone
    samples = max(8, int(np.ceil(96 * abs(phi_end) / (2 * np.pi))) + 1)
    tube = curve_tube(at(np.linspace(0.0, phi_end, samples)), tube_radius, sides=sides, material=material)
    count = max(9, samples) | 1  # odd: the middle anchor point is exactly at angle / 2 (Shape.label_at)
    anchor = np.concatenate([c[None], at(np.linspace(0.0, angle, count))])
    if not arrowhead:
        return Shape(tube.mesh, material, tube.normals, None, name, "arc", anchor)
    tip = at(angle)
    foot = at(angle - sign * head_len / speed)
    h = float(np.linalg.norm(tip - foot))
    cone = revolve(
        [[(0.0, 0.0), (2.5 * tube_radius, 0.0)], [(2.5 * tube_radius, 0.0), (0.0, h)]], foot, tip - foot, sides=sides
    )
    mesh = trimesh.Trimesh(
        np.concatenate([tube.mesh.vertices, cone.mesh.vertices]),
        np.concatenate([tube.mesh.faces, cone.mesh.faces + len(tube.mesh.vertices)]),
        process=False,
        validate=False,
    )
    return Shape(mesh, material, np.concatenate([tube.normals, cone.normals]), None, name, "arc", anchor)


def marker(
    center,
    radius: float = 0.05,
    *, material: str | Material = "marker",
    subdivisions: int = 2,
    name: str = "marker",
) -> Shape:
    """A small sphere (icosphere, 162 vertices at the default subdivisions) at ``center``.

    Normals are the exact radial directions.
    """
    c = as_vec3(center, "center")
    radius = positive(radius, "radius")
    ico = trimesh.creation.icosphere(subdivisions=int(subdivisions), radius=1.0)
    unit = np.asarray(ico.vertices)
    unit = unit / np.linalg.norm(unit, axis=1, keepdims=True)
    mesh = trimesh.Trimesh(unit * radius + c, ico.faces, process=False, validate=False)
    return Shape(mesh, material, unit.copy(), None, name)
