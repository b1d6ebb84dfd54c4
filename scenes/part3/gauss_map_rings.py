"""The quaternion Gauss map of a framed curve, and the "sliding rings" of admissible frames.

Left: a helix tubed with its parallel-transport frames (green, stripe along N).  Right: the
frames' sign-continuous quaternions q(s) in the ball of vector parts (q1, q2, q3), coloured
by hemisphere.  At a few samples, the fibre q(s)(cos φ/2, sin φ/2, 0, 0), 0 ≤ φ < 4π: every
frame with the same tangent T(s) (the frame spun by φ about T), a great circle of S³ that
projects to an ellipse through q(s).  As s runs, the ring slides along the curve.
"""

from functools import lru_cache

import numpy as np

from pipeline.algebra import curves
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    curve_tube,
    figure,
    frame_tube,
    frames,
    great_circle,
    marker,
    triad,
)

from ._common import STRIPE, ball_curve, ball_points, ball_shell

STEPS = 3
_H = curves.helix(a=0.6, b=0.28, turns=2.0)
_T0 = _H.tangent(0.0)
# A fixed rotation that lays the helix on its side with its first tangent along x̂, so that its
# first parallel-transport frame is the identity and the Gauss map starts at the ball's centre.
TURN = np.array([_T0, np.cross([1.0, 0.0, 0.0], _T0), [1.0, 0.0, 0.0]])
HELIX = curves.Curve("helix on its side", lambda t, k: _H.derivative(t, k) @ TURN.T, _H.domain)
S = HELIX.parameters(361)
# Sample indices of the rings, one per step: where the ring is seen obliquely (neither face-on,
# when it would trace the ball's outline, nor edge-on) from the camera below.
RING_AT = (15, 125, 200)
PHI = np.linspace(0.0, 4 * np.pi, 240, endpoint=False)
# View at right angles to the helix's axis (b, a, 0)/|.|, which then runs across the image.
AXIS = np.array([0.28, 0.6, 0.0]) / np.hypot(0.28, 0.6)
AZIMUTH = np.degrees(np.arctan2(AXIS[1], AXIS[0])) - 90.0
CURVE_AT = -2.3 * AXIS
BALL_AT = 1.55 * AXIS
BALL = 1.25  # drawn radius of the unit ball
TUBE = 0.055  # the helix tube's radius
TRIAD = 0.8  # triad arm length


def gauss_map():
    """Parallel-transport framing of the helix: Framing(q (n, 4) sign-continuous, frames)."""
    return frames.parallel_transport_ode(HELIX, S, initial_normal=(0.0, 1.0, 0.0))


def ring(k):
    """The fibre over T(s_k): q(s_k)(cos φ/2, sin φ/2, 0, 0) for φ in [0, 4π), shape (m, 4)."""
    return frames.tangent_fibre(gauss_map().q[RING_AT[k]], PHI)


def scene(step):
    """(objects, labels) of one step."""
    g = gauss_map()
    pts = CURVE_AT + HELIX(S) - HELIX(S).mean(axis=0)
    i = RING_AT[step]
    f = g.frames[i]
    x_i = ball_points(g.q[i:i + 1], BALL_AT, BALL)[0]
    x_end = ball_points(g.q[-1:], BALL_AT, BALL)[0]
    objects = [
        frame_tube(pts, g.frames, radius=TUBE, material="parallel", stripe=STRIPE),
        triad(f, origin=pts[i], length=TRIAD, radius=0.026),
        great_circle(f[:, 0], radius=0.5, center=pts[i], tube_radius=0.016, material="angle"),
        ball_shell(BALL_AT, BALL),
        ball_curve(g.q, BALL_AT, BALL, radius=0.045),
        marker(x_i, radius=0.085),
        marker(x_end, radius=0.055, material="south"),
        curve_tube(ball_points(ring(step), BALL_AT, BALL), radius=0.016, closed=True, material="angle"),
    ]
    labels = [
        Label(r"$\hat{\mathbf{T}}$", at=pts[i] + 1.2 * TRIAD * f[:, 0], colour="T", size=0.85),
        Label(r"$\hat{\mathbf{N}}$", at=pts[i] + 1.2 * TRIAD * f[:, 1], colour="N", size=0.85),
        Label(r"$\hat{\mathbf{B}}$", at=pts[i] + 1.2 * TRIAD * f[:, 2], colour="B", size=0.85),
        Label(r"$\phi$", at=pts[i] + 0.62 * (f[:, 1] - f[:, 2]) / np.sqrt(2), colour="angle", size=0.85),
        Label(r"$q(s)$", at=x_i + (0.0, 0.0, 0.3), size=0.9),
        Label(r"$q(0) = 1$", at=BALL_AT + (0.0, 0.0, -0.22), colour="curve", size=0.7),
        Label(r"$q(L)$", at=x_end, colour="south", size=0.7, offset=(0.0, -1.0)),
    ]
    return objects, labels


@lru_cache(maxsize=1)
def camera() -> Camera:
    """One view for all steps, fitted to all of them."""
    view = dict(target=(0, 0, 0), azimuth=AZIMUTH + 28, elevation=26)
    whole = [Stage(objects=o, labels=lab, camera=Camera.looking_at(**view)).fit_points()
             for o, lab in map(scene, range(STEPS))]
    return Camera.looking_at(**view, frame=np.concatenate(whole))


# No sample budget: at draft its noisiest still is clean at the preset's 16 spp (mean FLIP 0.0195 estimated;
# bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide).
@figure("part3/gauss_map_rings", title="The quaternion Gauss map and its sliding rings", steps=STEPS)
def gauss_map_rings(step):
    objects, labels = scene(step)
    return Stage(objects=objects, labels=labels, camera=camera(),
                 caption=f"s = {S[RING_AT[step]]:.2f}: the ring q(s)(cos φ/2, sin φ/2, 0, 0) = all frames with "
                         "tangent T(s)")
