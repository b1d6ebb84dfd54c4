"""Optimal framing of a closed curve: parallel transport does not close; two minimal twists do.

The (2, 3) torus knot, framed three ways, each as a tube with a stripe along N (left) and as
its quaternion curve in the ball of vector parts (right).  Step 1: parallel transport (green)
comes back turned by the defect Δ about T (the stripe's ends miss each other at the seam;
the S³ curve ends at q(0)h, not at q(0)).  Steps 2 and 3: the shortest closing framings
(purple), parallel transport twisted by φ(s) = −Δₙ K(s)/K, K(s) the accumulated curvature:
with Δₙ = Δ the frames close at +q(0), with Δₙ = Δ ± 2π at −q(0), the same frame.
"""

import numpy as np

from pipeline.algebra import curves, optimal, quaternion
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    angle_arc,
    arc_midpoint,
    arrow,
    curve_tube,
    figure,
    frame_tube,
    marker,
)

from ._common import STRIPE, ball_points, ball_shell

STEPS = 3
KNOT = curves.torus_knot(2, 3, R=1.0, r=0.42)
SAMPLES = 480
RADIUS = 0.07
KNOT_AT = np.array([-1.85, 0.0, 0.0])
BALL_AT = np.array([1.95, 0.0, 0.0])
BALL = 1.4


def framing():
    """optimal.OptimalFraming of the knot: parallel transport, defect, K and the two classes."""
    return optimal.optimal_framing(KNOT, SAMPLES)


def shown(step):
    """(name, q (n+1, 4), frames (n+1, 3, 3)) of the step's framing, with the frame carried once
    round appended: q[-1] is where the framing arrives back at s = L."""
    o = framing()
    if step == 0:
        q_end = quaternion.multiply(o.parallel.q[0], o.holonomy)
        return "parallel", np.vstack([o.parallel.q, q_end]), None
    c = o.closing(+1 if step == 1 else -1)
    return "optimal", np.vstack([c.q, c.sign * c.q[0]]), c


def _degrees(a):
    return f"{np.degrees(a):+.0f}°".replace("-", "−")


@figure("part3/optimal_closed_framing", title="Closing the frames of a closed curve: the two optimal twists",
        steps=STEPS)
def optimal_closed_framing(step):
    o = framing()
    material, q, cls = shown(step)
    fr = quaternion.to_matrix(q)
    pts = KNOT_AT + o.points
    loop = np.vstack([pts, pts[:1]])  # the stripe runs once round, to the carried-round frame
    objects = [
        frame_tube(pts, fr[:-1], radius=RADIUS, closed=True, material=material),
        frame_tube(loop + RADIUS * fr[:, :, 1], fr, radius=0.3 * RADIUS, material=STRIPE),
        ball_shell(BALL_AT, BALL),
        curve_tube(ball_points(q, BALL_AT, BALL), radius=0.038, material=material),
        marker(ball_points(q[:1], BALL_AT, BALL)[0], radius=0.07, material="north" if q[0, 0] >= 0 else "south"),
        marker(ball_points(q[-1:], BALL_AT, BALL)[0], radius=0.07, material="north" if q[-1, 0] >= 0 else "south"),
    ]
    if step > 0:  # parallel transport for comparison
        objects.append(curve_tube(ball_points(o.parallel.q, BALL_AT, BALL), radius=0.01, material="ghost"))
    # At the seam s = 0 = L: N at the start and N carried once round.
    t0, n0, n1 = fr[0][:, 0], fr[0][:, 1], fr[-1][:, 1]
    base0, base1 = pts[0] + RADIUS * n0, pts[0] + RADIUS * n1
    objects.append(arrow(base0, base0 + 0.45 * n0, radius=0.02, material="N"))
    start_at = ball_points(q[:1], BALL_AT, BALL)[0]
    end_at = ball_points(q[-1:], BALL_AT, BALL)[0]
    labels = [Label(r"$q(0)$", at=start_at, size=0.85, offset=(-1.9, 0.9))]
    if step == 0:
        objects.append(arrow(base1, base1 + 0.45 * n1, radius=0.02, material="N"))
        objects.append(angle_arc(t0, o.defect, radius=0.42, start=n0, center=pts[0], tube_radius=0.012))
        labels += [Label(r"$\Delta$", at=arc_midpoint(t0, o.defect, radius=0.6, start=n0, center=pts[0]),
                         colour="angle", size=0.9),
                   Label(r"$q(L) = q(0)\,h$", at=end_at, size=0.85, offset=(3.4, -0.9))]
        caption = f"parallel transport misses closure by Δ = {_degrees(o.defect)} (≡ −∫τ ds mod 2π)"
    else:
        if cls.sign < 0:
            labels.append(Label(r"$q(L) = -q(0)$", at=end_at, size=0.85, offset=(0.0, 1.0)))
        else:
            labels.append(Label(r"$q(L) = q(0)$", at=end_at, size=0.85, offset=(3.2, -0.9)))
        caption = (f"φ(s) = −Δₙ K(s)/K, Δₙ = {_degrees(cls.delta)}: closes at {'+' if cls.sign > 0 else '−'}q(0);"
                   f" length {cls.length:.2f} (PT {o.K_total / 2:.2f})")
    name = "parallel transport" if step == 0 else f"optimal, class {'+' if cls.sign > 0 else '−'}q(0)"
    labels.append(Label(name, at=KNOT_AT + (0.15, 1.7, 0.0), colour=material))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=50),
                 caption=caption)
