"""Animation: the closing twist spread along the knot, from parallel transport (t = 0) to the optimum.

The knot, samples and start normal of `optimal_closed_framing` (the still).  Parallel transport comes
back round the knot turned by the defect Δ about T.  At t the frames are parallel transport twisted
about T by φ_t(s) = −t Δₙ K(s)/K_tot (pipeline.algebra.optimal; K the accumulated curvature, Δₙ the
shortest class's closing angle, here Δₙ = Δ): at t = 1 the twist is the shortest closing one, so
frame(L) = frame(0).  On the left the N arrows turn along the knot and at the seam the arc from N(0)
to the N carried once round shrinks from Δ to 0; on the right the framing's quaternion curve moves in
the ball, its end q(L) = q(0) h e^{−tΔₙ i/2} sliding to q(0); parallel transport stays as a thin line.
Every frame has the same shapes and vertex counts (steady_arc for the gap) and the still's camera.
"""

import numpy as np

from pipeline.algebra import optimal, quaternion
from pipeline.scene import (
    Label,
    Stage,
    arrow,
    curve_tube,
    figure,
    frame_tube,
    great_circle,
    marker,
    motion_frame,
    steady_arc,
)

from ._common import STRIPE, ball_points
from .optimal_closed_framing import (
    ARROW,
    BALL,
    BALL_AT,
    KNOT_AT,
    RADIUS,
    VIEW,
    arrow_samples,
    camera,
    depth_colours,
    framing,
)

FRAMES = 120
GAP_RADIUS = 0.45  # the seam's mismatch arc


def ease(t: float) -> float:
    """Smoothstep 3t² − 2t³: the twist starts and settles gently (held still at both ends)."""
    t = float(np.clip(t, 0.0, 1.0))
    return t * t * (3.0 - 2.0 * t)


def closing_class() -> optimal.ClosingClass:
    """The shortest closing framing (the still's overall optimum)."""
    return framing().classes[0]


def twist(t: float) -> np.ndarray:
    """φ_t at the samples (n,): the optimal twist scaled by ease(t)."""
    return ease(t) * closing_class().twist


def morphed(t: float) -> tuple[np.ndarray, np.ndarray]:
    """(q (n+1, 4), frames (n+1, 3, 3)): the twisted framing, with the frame carried once round appended
    (parallel transport's end q(0) h twisted by φ_t(L) = −ease(t) Δₙ)."""
    o, cls = framing(), closing_class()
    q_end = quaternion.multiply(o.parallel.q[0], o.holonomy)
    q_pt = np.vstack([o.parallel.q, q_end])
    phi = np.append(twist(t), -ease(t) * cls.delta)
    q = optimal.twist_quaternions(q_pt, phi)
    return q, quaternion.to_matrix(q)


def gap(t: float) -> float:
    """The seam's mismatch: the angle about T(0) from N(0) to the N carried round, (1 − ease t) Δ (Δₙ = Δ)."""
    return framing().defect - ease(t) * closing_class().delta


def _parts(t: float):
    o = framing()
    q, fr = morphed(t)
    pts = KNOT_AT + o.points
    loop = np.vstack([pts, pts[:1]])
    in_ball = ball_points(q, BALL_AT, BALL)
    t0, n0, n1 = fr[0][:, 0], fr[0][:, 1], fr[-1][:, 1]
    g = gap(t)
    axis = t0 if g >= 0 else -t0  # steady_arc turns by a positive angle
    objects = [
        *frame_tube(pts, fr[:-1], radius=RADIUS, closed=True, material="optimal"),
        *frame_tube(loop + RADIUS * fr[:, :, 1], fr, radius=0.3 * RADIUS, material=STRIPE),
        # the ball's outline facing the camera (the still's translucent shell is too noisy at CI's 16 spp
        # for the 160×90 H.264 check)
        great_circle(VIEW, radius=BALL, center=BALL_AT, tube_radius=0.012, material="ghost"),
        marker(BALL_AT, radius=0.035, material="ghost", name="origin"),
        curve_tube(ball_points(o.parallel.q, BALL_AT, BALL), radius=0.012, material="parallel"),
        curve_tube(in_ball, radius=0.045, material="optimal", colours=depth_colours(in_ball, "optimal"),
                   name="s3_curve"),
        marker(in_ball[0], radius=0.075, material="north", name="q0"),
        marker(in_ball[-1], radius=0.075, material="north", name="qL"),
    ]
    for i in arrow_samples():
        n = fr[i][:, 1]
        objects.append(arrow(pts[i] + 0.8 * RADIUS * n, pts[i] + (RADIUS + ARROW) * n, radius=0.02, material="N",
                             name="n_arrow"))
    base0, base1 = pts[0] + RADIUS * n0, pts[0] + RADIUS * n1
    objects += [arrow(base0, base0 + 0.5 * n0, radius=0.024, material="N", name="seam_start"),
                arrow(base1, base1 + 0.5 * n1, radius=0.024, material="N", name="seam_end"),
                *steady_arc(axis, abs(g), radius=GAP_RADIUS, start=n0, center=pts[0], pitch=0.0, tube_radius=0.013)]
    mid = 0.5 * g  # the gap's label sits at the middle of the arc, outside it
    c, s = np.cos(mid), np.sin(mid)
    labels = [
        Label(r"$q(0)$", at=in_ball[0], size=0.85, offset=(-1.9, 0.9)),
        Label(r"$q(L)$", at=in_ball[-1], size=0.85, offset=(2.2, -0.9)),
        Label(f"gap {deg:+d}°".replace("-", "−") if (deg := round(np.degrees(g))) else "gap 0°",
              at=pts[0] + 0.75 * (c * n0 + s * np.cross(t0, n0)), colour="ink", size=0.75),
        # ink, not the framing's violet: saturated text is what H.264's 4:2:0 chroma blurs most at 160×90
        Label(f"twist {ease(t):.2f} × optimal", at=KNOT_AT + (0.15, 1.75, 0.0), colour="ink", size=0.8),
    ]
    return objects, labels


STILLS = (0.5,)  # the still: halfway, the twist half spread and the gap half closed


@figure("part3/optimal_closed_framing_motion", title="Spreading the closing twist along the knot",
        steps=1, frames=FRAMES, fps=30)
def optimal_closed_framing_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    objects, labels = _parts(t)
    return Stage(objects=objects, labels=labels, camera=camera(), floor=False,
                 caption="the twist −Δ K(s)/K_tot spreads in: the seam's gap closes")

