"""Small helpers shared by the 2D (plane) figures of Part I: the plane is z = 0, seen from above."""

import numpy as np

from pipeline.scene import Camera, Label, arrow

Z = 0.0  # the drawing plane


def lift(xy, z: float = Z) -> np.ndarray:
    """(n, 2) plane points -> (n, 3) points at height z."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    return np.column_stack([xy, np.full(len(xy), z)])


def frame_arrows(origin_xy, frame2, length=0.6, radius=0.025, style=None, labels=True):
    """The 2D frame [T N] (columns of a 2x2 matrix) drawn as two arrows at origin_xy.

    Returns (shapes, labels)."""
    o = lift(origin_xy)[0]
    t = lift(frame2[:, 0], 0.0)[0]
    n = lift(frame2[:, 1], 0.0)[0]
    mats = ("ghost", "ghost") if style == "ghost" else ("T", "N")
    shapes = [arrow(o, o + length * t, radius=radius, material=mats[0]),
              arrow(o, o + length * n, radius=radius, material=mats[1])]
    labs = []
    if labels:
        pad = length + 0.15 + 0.1 * length
        labs = [Label(r"$\hat{\mathbf{T}}$", at=o + pad * t, colour="T"),
                Label(r"$\hat{\mathbf{N}}$", at=o + pad * n, colour="N")]
    return shapes, labs


def top_camera(target, azimuth=-90.0, elevation=62.0, fov=30.0, margin=1.1):
    """The plane figures' camera: from the front, tilted down onto the plane."""
    return Camera.looking_at(target=target, azimuth=azimuth, elevation=elevation, fov=fov, margin=margin)
