"""Helpers of the Part II animations: glyphs whose mesh keeps one structure while they move.

An animation's frames must share one scene structure (same shapes, same vertex counts) so Dr.Jit
compiles its kernels once (docs/design.md §5).  `angle_arc` picks its sample count from the angle;
`steady_arc` uses a fixed count, and `growing_segment` draws a growing piece of a curve with a fixed
count, reduced to a stub of length `STUB` (hidden under a marker) before it starts.
"""

import numpy as np
import trimesh

from pipeline.scene import Shape, arrow, curve_tube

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
    at the point of `angle`.
    """
    angle = max(float(angle), 1e-3)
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


def bounds_anchors(stage_at, samples: int = 9, margin: float = 0.08) -> list:
    """Two specks (radius 1e-4, far below a pixel at any preset) at the corners of a box holding every
    frame's objects: the box over `samples` values of t (`stage_at(t)` builds the Stage), grown by
    `margin` of its diagonal.

    The renderer places the key light and the floor from the stage's bounds (docs/design.md §5), so a
    moving subject would move the light and the floor from frame to frame: a flicker over the still
    regions, and new values in every frame's kernels.  With these anchors every frame's bounds are the
    same box, so the studio stays put.
    """
    from pipeline.scene import marker

    boxes = [stage_at(t).bounds() for t in np.linspace(0.0, 1.0, samples)]
    lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
    pad = margin * np.linalg.norm(hi - lo)
    return [marker(lo - pad, radius=1e-4, material="ghost", name="bounds_anchor"),
            marker(hi + pad, radius=1e-4, material="ghost", name="bounds_anchor")]
