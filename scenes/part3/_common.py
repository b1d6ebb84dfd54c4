"""Helpers shared by the Part III figures: label colours, hemisphere colouring, the S³ ball."""

import numpy as np

from pipeline.geometry import ball
from pipeline.geometry.ball import hemisphere_colours
from pipeline.scene import curve_tube, marker, palette, shell

# The stripe that marks N on a framed tube: a light cream, visible on every framing colour.
STRIPE = palette.Material("plastic", palette.srgb_to_linear("#f4efe0"), roughness=0.3)


def ball_points(q, center=(0.0, 0.0, 0.0), scale: float = 1.0) -> np.ndarray:
    """The spherical projection of S³ to the unit ball (vector part), placed at `center`, scaled."""
    return ball.ball_points(q, center, scale)[0]


def ball_curve(q, center=(0.0, 0.0, 0.0), scale: float = 1.0, radius: float = 0.02, closed: bool = False,
               material="curve", hemispheres: bool = True):
    """A quaternion curve (n, 4) drawn in the ball, coloured by hemisphere (or in `material`)."""
    cols = hemisphere_colours(q) if hemispheres else None
    return curve_tube(ball_points(q, center, scale), radius=radius, closed=closed, material=material,
                      colours=cols)


def ball_shell(center=(0.0, 0.0, 0.0), scale: float = 1.0):
    """The boundary sphere |q_vec| = 1 (q0 = 0) of the ball picture, translucent, with a marked centre."""
    return [shell(center, scale), marker(center, radius=0.025 * scale, material="ghost")]


def laid_out(points, *framings):
    """Points centred and turned so their longest extent is along x, the next along y, running
    left to right, with the last framing's N leaning up (towards the camera) on the whole; the
    same rigid rotation is applied to the frames."""
    p = points - (points.min(axis=0) + points.max(axis=0)) / 2
    _, _, vt = np.linalg.svd(p - p.mean(axis=0), full_matrices=False)
    if np.linalg.det(vt) < 0:
        vt[2] = -vt[2]
    if (p[-1] - p[0]) @ vt[0] < 0:  # run left to right: a half turn about the third axis
        vt[:2] = -vt[:2]
    if np.mean(framings[-1][:, :, 1] @ vt[2]) < -0.05:  # a half turn about the first axis
        vt[1:] = -vt[1:]
    p = p @ vt.T
    p -= (p.min(axis=0) + p.max(axis=0)) / 2
    return (p, *[vt @ f for f in framings])
