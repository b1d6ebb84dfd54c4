"""Helpers shared by the Part II figures: the quaternion ball, hemisphere colours, steady cameras.

The ball is the spherical projection of S³ (``projections.ball``): a unit quaternion q is drawn at its
vector part (q1, q2, q3); q0 = ±√(1 − |q|²) is kept as a colour, warm (palette.NORTH) for q0 ≥ 0 and cool
(palette.SOUTH) for q0 < 0.
"""

from dataclasses import replace

import numpy as np

from pipeline.geometry.ball import ball_outline, ball_points, hemisphere_colours, signed_pieces, split_by_sign
from pipeline.scene import Camera, curve_tube

__all__ = ["ball_outline", "ball_points", "hemisphere_colours", "signed_pieces", "split_by_sign"]



def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def hemisphere(sign) -> str:
    """The palette material of a hemisphere sign."""
    return "north" if sign >= 0 else "south"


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
