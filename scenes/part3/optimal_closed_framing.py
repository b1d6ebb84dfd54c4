"""Optimal framing of a closed curve: parallel transport does not close; two minimal twists do.

The (2, 3) torus knot, framed three ways, each as a tube with a stripe along N and green N
arrows at a few samples (left), and as its quaternion curve in the ball of vector parts (right,
darker where it is farther from the camera, so its front and back read apart).  The seam s = 0
is put on the inner, steep part of the knot, where the tangent is well off the image plane and
the angle about it is seen nearly face-on.  Step 1: parallel transport (teal) comes back turned
by the defect Δ about T (the stripe's ends and the two seam arrows miss each other; the S³ curve
ends at q(0)h, not at q(0)).  Steps 2 and 3: the shortest closing framings (violet), parallel
transport twisted by φ(s) = −Δₙ K(s)/K_tot, K(s) the accumulated curvature: the frames close at
+q(0) when Δₙ ≡ D (mod 4π), at −q(0) (the same frame) when Δₙ ≡ D + 2π, D the holonomy's angle
on S³ (h = (cos D/2, sin D/2, 0, 0); for this knot D = Δ).  The parallel-transport curve stays in
the ball as a thin teal line for comparison.
"""

from functools import lru_cache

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
    palette,
)

from ._common import STRIPE, ball_points, ball_shell

STEPS = 3
_KNOT = curves.torus_knot(2, 3, R=1.0, r=0.42)
SEAM = np.pi / 3  # the knot's parameter at s = 0: the inner strand, where |T_z| is largest
KNOT = curves.Curve("torus knot (2, 3) from t = π/3", lambda t, k: _KNOT.derivative(np.asarray(t) + SEAM, k),
                    _KNOT.domain, _KNOT.period)
SAMPLES = 480
RADIUS = 0.07
ARROWS = 10  # N arrows round the knot
ARROW = 0.32
KNOT_AT = np.array([-1.85, 0.0, 0.0])
BALL_AT = np.array([1.95, 0.0, 0.0])
BALL = 1.4
AZIMUTH, ELEVATION = -90.0, 62.0
VIEW = np.array([np.cos(np.radians(ELEVATION)) * np.cos(np.radians(AZIMUTH)),
                 np.cos(np.radians(ELEVATION)) * np.sin(np.radians(AZIMUTH)), np.sin(np.radians(ELEVATION))])


NORMAL_TURN = 2.9  # N(0): the default perpendicular(T(0)) turned by this angle about T(0), which
# keeps the three quaternion curves off the ball's boundary (mean |q0| 0.3-0.6 rather than 0.2)


@lru_cache(maxsize=1)
def initial_normal() -> np.ndarray:
    """N(0) (3,): the default start normal turned by NORMAL_TURN about T(0)."""
    f0 = optimal.optimal_framing(KNOT, SAMPLES).parallel.frames[0]
    return np.cos(NORMAL_TURN) * f0[:, 1] + np.sin(NORMAL_TURN) * f0[:, 2]


@lru_cache(maxsize=1)
def framing():
    """optimal.OptimalFraming of the knot: parallel transport, defect, K and the two classes."""
    return optimal.optimal_framing(KNOT, SAMPLES, initial_normal=initial_normal())


def shown(step):
    """(name, q (n+1, 4), frames (n+1, 3, 3)) of the step's framing, with the frame carried once
    round appended: q[-1] is where the framing arrives back at s = L."""
    o = framing()
    if step == 0:
        q_end = quaternion.multiply(o.parallel.q[0], o.holonomy)
        return "parallel", np.vstack([o.parallel.q, q_end]), None
    c = o.closing(+1 if step == 1 else -1)
    return "optimal", np.vstack([c.q, c.sign * c.q[0]]), c


def depth_colours(points, material) -> np.ndarray:
    """Per-point colours (n, 3): the material's colour, darker the farther the point lies from the
    camera within the ball (factor 1 at the near side of the ball, 0.45 at the far side)."""
    base = np.asarray(palette.material(material).colour)
    near = np.clip(((np.asarray(points) - BALL_AT) @ VIEW / BALL + 1) / 2, 0.0, 1.0)
    return base * (0.45 + 0.55 * near)[:, None]


def arrow_samples():
    """Sample indices of the N arrows round the knot (the seam sample 0 excluded)."""
    return (np.arange(1, ARROWS + 1) * SAMPLES // (ARROWS + 1)).astype(int)


def _degrees(a):
    return f"{np.degrees(a):+.0f}°".replace("-", "−")


@lru_cache(maxsize=1)
def camera() -> Camera:
    """One camera for all steps: the knot and the whole ball."""
    o = framing()
    ring = np.linspace(0, 2 * np.pi, 60)
    ball = np.concatenate([BALL_AT + BALL * np.stack([np.cos(ring), np.sin(ring), 0 * ring], 1),
                           BALL_AT + BALL * np.stack([0 * ring, np.cos(ring), np.sin(ring)], 1)])
    pts = np.concatenate([KNOT_AT + o.points, ball, KNOT_AT + o.points + (0.0, 0.0, 0.5),
                          [KNOT_AT + (0.15, 1.75, 0.0)]])
    return Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION, frame=pts)


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0148 estimated;
# 0.0121 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part3/optimal_closed_framing", title="Closing the frames of a closed curve: the two optimal twists",
        steps=STEPS,
        samples={"final": 8})
def optimal_closed_framing(step):
    o = framing()
    material, q, cls = shown(step)
    fr = quaternion.to_matrix(q)
    pts = KNOT_AT + o.points
    loop = np.vstack([pts, pts[:1]])  # the stripe runs once round, to the carried-round frame
    in_ball = ball_points(q, BALL_AT, BALL)
    objects = [
        frame_tube(pts, fr[:-1], radius=RADIUS, closed=True, material=material),
        frame_tube(loop + RADIUS * fr[:, :, 1], fr, radius=0.3 * RADIUS, material=STRIPE),
        ball_shell(BALL_AT, BALL),
        curve_tube(in_ball, radius=0.045, material=material, colours=depth_colours(in_ball, material)),
        marker(in_ball[0], radius=0.075, material="north" if q[0, 0] >= 0 else "south"),
        marker(in_ball[-1], radius=0.075, material="north" if q[-1, 0] >= 0 else "south"),
    ]
    for i in arrow_samples():
        n = fr[i][:, 1]
        objects.append(arrow(pts[i] + 0.8 * RADIUS * n, pts[i] + (RADIUS + ARROW) * n, radius=0.02, material="N"))
    if step > 0:  # parallel transport for comparison
        pt_ball = ball_points(o.parallel.q, BALL_AT, BALL)
        objects.append(curve_tube(pt_ball, radius=0.012, material="parallel"))
    # At the seam s = 0 = L: N at the start (and, for parallel transport, N carried once round).
    t0, n0, n1 = fr[0][:, 0], fr[0][:, 1], fr[-1][:, 1]
    base0, base1 = pts[0] + RADIUS * n0, pts[0] + RADIUS * n1
    objects.append(arrow(base0, base0 + 0.5 * n0, radius=0.024, material="N"))
    labels = [Label(r"$q(0)$", at=in_ball[0], size=0.85, offset=(-1.9, 0.9))]
    if step == 0:
        objects.append(arrow(base1, base1 + 0.5 * n1, radius=0.024, material="N"))
        objects.append(angle_arc(t0, o.defect, radius=0.45, start=n0, center=pts[0], tube_radius=0.013))
        labels += [Label(r"$\Delta$", at=arc_midpoint(t0, o.defect, radius=0.7, start=n0, center=pts[0]),
                         colour="angle", size=0.9),
                   Label(r"$q(L) = q(0)\,h$", at=in_ball[-1], size=0.85, offset=(3.4, -0.9))]
        caption = (f"parallel transport misses closure by Δ = {_degrees(o.defect)} about T (≡ −∫τ v ds mod 2π)")
    else:
        if cls.sign < 0:
            labels.append(Label(r"$q(L) = -q(0)$", at=in_ball[-1], size=0.85, offset=(0.0, 1.0)))
        else:
            labels.append(Label(r"$q(L) = q(0)$", at=in_ball[-1], size=0.85, offset=(3.2, -0.9)))
        caption = (f"φ = −Δₙ K(s)/K_tot, Δₙ = {_degrees(cls.delta)}: closes at "
                   f"{'+' if cls.sign > 0 else '−'}q(0), length {cls.length:.2f} (transport: {o.K_total / 2:.2f})")
    name = "parallel transport" if step == 0 else f"optimal, class {'+' if cls.sign > 0 else '−'}q(0)"
    labels.append(Label(name, at=KNOT_AT + (0.15, 1.75, 0.0), colour=material))
    return Stage(objects=objects, labels=labels, camera=camera(), caption=caption, floor=False)
