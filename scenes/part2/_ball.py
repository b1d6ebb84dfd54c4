"""Helpers shared by the Part II figures: the quaternion ball, hemisphere colours, steady cameras.

The ball is the spherical projection of S³ (``projections.ball``): a unit quaternion q is drawn at its
vector part (q1, q2, q3); q0 = ±√(1 − |q|²) is kept as a colour, warm (palette.NORTH) for q0 ≥ 0 and cool
(palette.SOUTH) for q0 < 0.
"""

from dataclasses import replace

import numpy as np

from pipeline.algebra import projections
from pipeline.scene import Camera, curve_tube, great_circle, palette, shell

# Label text colours: darker shades of the palette colours, readable on the light studio.
TEXT = {
    "T": "#a8200f", "N": "#1d7a45", "B": "#1f4f9e", "axis": "#8a6a00", "angle": "#9c1046",
    "north": "#b35900", "south": "#1b6b8f", "frenet": "#1f4f9e", "parallel": "#1d7a45",
    "geodesic": "#b35900", "optimal": "#6c2c91", "ink": "#1a1a1a", "grey": "#555555",
}


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def hemisphere_colours(sign) -> np.ndarray:
    """(n,) signs of q0 (+1 / −1, as `projections.ball` returns them) -> (n, 3) linear RGB."""
    s = np.asarray(sign, dtype=float)
    return np.where(s[:, None] >= 0, np.array(palette.NORTH), np.array(palette.SOUTH))


def hemisphere(sign) -> str:
    """The palette material of a hemisphere sign."""
    return "north" if sign >= 0 else "south"


def ball_points(q, centre=(0.0, 0.0, 0.0), radius=1.0):
    """Unit quaternions (n, 4) -> (points (n, 3) in the drawn ball, q0 signs (n,))."""
    x, sign = projections.ball(q)
    return np.asarray(centre, float) + radius * x, sign


def split_by_sign(sign):
    """Index ranges [(start, stop, sign)] of the runs where the sign of q0 is constant (stop exclusive)."""
    s = np.asarray(sign)
    cuts = np.flatnonzero(s[1:] != s[:-1]) + 1
    starts = np.concatenate([[0], cuts])
    stops = np.concatenate([cuts, [len(s)]])
    return [(int(a), int(b), float(s[a])) for a, b in zip(starts, stops, strict=True)]


def signed_pieces(q, tol=1e-9):
    """A sampled quaternion curve (n, 4) cut where q0 changes sign: [(ball points (m, 3), sign)].

    The sign changes where the curve crosses q0 = 0, which the ball shows as the boundary sphere: the
    crossing point (q0 = 0 on the chord between the two samples, renormalized, so |x| = 1) ends one piece
    and starts the next, so each piece runs up to the boundary and the next leaves from the same point.
    """
    q = np.asarray(q, dtype=float)
    x, sign = projections.ball(q)
    pieces = []
    runs = split_by_sign(sign)
    crossings = []
    for (_, b, _), _next in zip(runs[:-1], runs[1:], strict=True):
        i = b - 1
        t = q[i, 0] / (q[i, 0] - q[i + 1, 0])
        c = (1 - t) * q[i] + t * q[i + 1]
        crossings.append(c[1:] / np.linalg.norm(c[1:]))
    for k, (a, b, s) in enumerate(runs):
        pts = [x[a:b]]
        if k > 0 and np.linalg.norm(crossings[k - 1] - x[a]) > tol:
            pts.insert(0, crossings[k - 1][None])
        if k < len(runs) - 1 and np.linalg.norm(crossings[k] - x[b - 1]) > tol:
            pts.append(crossings[k][None])
        pieces.append((np.concatenate(pts), s))
    return pieces


def ball_outline(centre=(0.0, 0.0, 0.0), radius=1.0, equator="ghost", tube_radius=0.008):
    """The see-through boundary sphere of a ball plus its equator (a depth cue) in `equator`'s material
    (None: no equator); a hemisphere's ball gets its colour on the equator, "north" or "south"."""
    out = [shell(centre, radius, thickness=0.01 * radius, material="shell")]
    if equator is not None:
        out.append(great_circle((0, 0, 1), radius=radius, center=centre, tube_radius=tube_radius,
                                material=equator))
    return out


def dashed(start, end, dashes=9, radius=0.01, material="ghost", fill=0.55):
    """A dashed straight line from start to end: `dashes` short tubes covering `fill` of the length."""
    a, b = np.asarray(start, float), np.asarray(end, float)
    out = []
    for k in range(dashes):
        t0 = k / dashes
        t1 = t0 + fill / dashes
        out.append(curve_tube(np.array([a + t0 * (b - a), a + t1 * (b - a)]), radius=radius, material=material))
    return out


def steady_camera(camera: Camera, points) -> Camera:
    """`camera` fitted to `points` (all steps' geometry) rather than to each step's own, so a
    multi-step figure keeps its framing from step to step at any preset's aspect."""
    pts = np.asarray(points, float)
    return replace(camera, frame=tuple(map(tuple, pts[:: max(1, len(pts) // 4000)])))


def sphere_points(centre=(0.0, 0.0, 0.0), radius=1.0, n=200) -> np.ndarray:
    """Points on a sphere (a Fibonacci lattice): what a ball occupies, for camera fitting."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5**0.5) * k
    r = np.sqrt(1 - z * z)
    return np.asarray(centre, float) + radius * np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
