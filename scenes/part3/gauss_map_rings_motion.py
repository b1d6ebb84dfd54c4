"""Animation: the ring of admissible frames sliding along the quaternion Gauss map with the point on the curve.

Left: the helix tubed with its parallel-transport frames; the frame at the moving point s and the circle
its N can turn on.  Right: the frames' quaternions q(s) in the ball, the marker at q(s), and the ring
q(s)(cos φ/2, sin φ/2, 0, 0), 0 ≤ φ < 4π: every frame whose tangent is T(s) (the frame spun about T), a
great circle of S³ through q(s) that projects to an ellipse (the still ``part3/gauss_map_rings``
explains it).  As the point runs along the curve at constant speed, the ring slides with it.

Frame k of the animation is sample 3k of the still's 361 (FRAMES = 121), so the drawn frame is the
still's own integrated frame, not an interpolation.  One structure for every frame (docs/design.md §5).
"""

import functools

import numpy as np

from pipeline.geometry.motion import bead_path
from pipeline.scene import (
    Label,
    Stage,
    figure,
    frame_tube,
    frames,
    great_circle,
    marker,
    motion_frame,
    triad,
)
from scenes.part2._ball import steady_camera

from . import gauss_map_rings as still
from ._common import STRIPE, ball_curve, ball_points, ball_shell
from .gauss_map_rings import BALL, BALL_AT, CURVE_AT, HELIX, TRIAD, TUBE, S, gauss_map

FRAMES = 121
STRIDE = (len(S) - 1) // (FRAMES - 1)  # samples of the still per frame: 3
# The still: sample 144 (frame 48), the ring seen obliquely and T̂ clear of the tube (at 0.5, T = x̂ again
# and the ring is a diameter).
STILLS = (0.4,)
# The ring as overlapping beads (``bead_path``), not a tube: where T(s) = x̂ (s = 0 and after each turn of
# the helix) the ring contains ±1 and its image in the ball is a diameter traversed there and back, which a
# tube cannot follow.  960 beads of radius RING_R stand closer than RING_R on the longest ellipse.
RING_SAMPLES, RING_R = 960, 0.018
RING_PHI = np.linspace(0.0, 4 * np.pi, RING_SAMPLES, endpoint=False)


def sample_of(t: float) -> int:
    """The still's sample index at animation time t (t = k/(FRAMES − 1) gives sample STRIDE·k)."""
    t = float(t)
    if not 0.0 <= t <= 1.0:
        raise ValueError(f"t must lie in [0, 1], got {t!r}")
    return int(round(t * (FRAMES - 1))) * STRIDE


@functools.cache
def curve_points() -> np.ndarray:
    """The helix as drawn (the still's placement), (n, 3)."""
    return CURVE_AT + HELIX(S) - HELIX(S).mean(axis=0)


def ring_at(t: float) -> np.ndarray:
    """The ring at time t: q(s)(cos φ/2, sin φ/2, 0, 0) for φ in RING_PHI, (RING_SAMPLES, 4); φ = 0 is q(s)."""
    return frames.tangent_fibre(gauss_map().q[sample_of(t)], RING_PHI)


@functools.cache
def camera():
    """The still's view, fitted also to the moving frame's arms and labels at every sample."""
    cam = still.camera()
    g, pts = gauss_map(), curve_points()
    tips = pts[:, None, :] + 1.25 * TRIAD * np.moveaxis(g.frames, 2, 1)  # (n, 3 arms, 3)
    return steady_camera(cam, np.concatenate([np.asarray(cam.frame), tips.reshape(-1, 3)]))


@figure("part3/gauss_map_rings_motion", title="The ring of frames with tangent T(s) slides along q(s)",
        steps=len(STILLS), frames=FRAMES, fps=30)
def gauss_map_rings_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    g, pts = gauss_map(), curve_points()
    i = sample_of(t)
    f = g.frames[i]
    x_i = ball_points(g.q[i:i + 1], BALL_AT, BALL)[0]
    x_end = ball_points(g.q[-1:], BALL_AT, BALL)[0]
    objects = [
        frame_tube(pts, g.frames, radius=TUBE, material="parallel", stripe=STRIPE),
        triad(f, origin=pts[i], length=TRIAD, radius=0.026),
        great_circle(f[:, 0], radius=0.5, center=pts[i], tube_radius=0.016, material="angle", name="N circle"),
        *ball_shell(BALL_AT, BALL),
        ball_curve(g.q, BALL_AT, BALL, radius=0.045),
        marker(x_i, radius=0.085, name="current"),
        marker(x_end, radius=0.055, material="south"),
        bead_path(ball_points(ring_at(t), BALL_AT, BALL), RING_R, material="angle", name="ring"),
    ]
    labels = [
        Label(r"$\hat{\mathbf{T}}$", at=pts[i] + 1.2 * TRIAD * f[:, 0], colour="T", size=0.85),
        Label(r"$\hat{\mathbf{N}}$", at=pts[i] + 1.2 * TRIAD * f[:, 1], colour="N", size=0.85),
        Label(r"$\hat{\mathbf{B}}$", at=pts[i] + 1.2 * TRIAD * f[:, 2], colour="B", size=0.85),
        Label(r"$q(s)$", at=x_i + (0.0, 0.0, 0.3), size=0.9),
        Label(r"$q(0) = 1$", at=BALL_AT + (0.0, 0.0, -0.22), colour="curve", size=0.7),
        Label(r"$q(L)$", at=x_end, colour="south", size=0.7, offset=(0.0, -1.0)),
    ]
    return Stage(objects=objects, labels=labels, camera=camera(),
                 caption=f"s = {S[i]:.2f}: the ring of all frames with tangent T(s)")
