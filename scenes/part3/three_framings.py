"""Three framings of one curve and their quaternion curves: Frenet, geodesic reference, parallel
transport; the Frenet flip is a jump q -> q i in S³.

Left: the space curve x(t) = (1.6 t + 0.3 t², 0.5 t⁵, 0.9 t³), t in [-1, 1], which has an inflection
at t = 0 (x'' ∥ x' there: κ = 0, and x' × x'' changes sign), drawn three times one above the other, each tube with a
light stripe and slate arrows along its N: Frenet (brown, top), geodesic reference q = normalize(1 + ẑ·T, ẑ × T)
times the fixed turn taking x̂ to ẑ (pink, middle) and parallel transport from the Frenet
frame at t = -1 (teal, bottom).  Right: their quaternion curves in the ball of vector parts,
drawn as c q(t) with one fixed unit quaternion c = TURN (Part I's "choose the identity": R(c q) =
R(c) R(q), the same frames seen after one fixed turn of space), picked so that all three curves lie
inside the ball (|q⃗| <= 0.93) and the Frenet jump is seen side on.  From the world's identity
(c = 1) the parallel-transport curve runs along the ball's boundary (q0 about 0.1) and the three crowd
at its left edge.  The Frenet curve breaks at the inflection: its two sides differ by q -> q i (a half
turn about T, N and B reversed; the left factor c keeps it a right factor i), drawn as the magenta
quarter great circle between them.
"""

import functools

import numpy as np

from pipeline.algebra import quaternion as quat
from pipeline.algebra.curves import Curve
from pipeline.scene import Camera, Label, Stage, arrow, figure, frame_tube, frames

from ._common import STRIPE, ball_curve, ball_points, ball_shell

SAMPLES = 200  # even: no sample at the inflection t = 0
CURVE_AT = np.array([-2.3, 0.0, 0.0])
SPACING = 1.25
BALL_AT = np.array([2.45, 0.0, 0.0])
BALL = 2.25
RADIUS = 0.06
NAMES = ("frenet", "geodesic", "parallel")
TITLES = ("Frenet", "geodesic reference", "parallel transport")
ARROWS_AT = (10, 45, 80, 119, 154, 189)  # N arrows, three either side of the inflection
TURN = quat.normalize(np.array([0.85, 0.28, 0.12, 0.43]))  # the picture's identity frame (docstring)


def _x(t, k):
    c = [(1.6 * t + 0.3 * t ** 2, 0.5 * t ** 5, 0.9 * t ** 3), (1.6 + 0.6 * t, 2.5 * t ** 4, 2.7 * t ** 2),
         (0.6 + 0 * t, 10.0 * t ** 3, 5.4 * t), (0 * t, 30.0 * t ** 2, 5.4 + 0 * t)][k]
    return np.stack(c, axis=-1)


CURVE = Curve("inflected quintic", _x, (-1.0, 1.0))
T_SAMPLES = np.linspace(-1.0, 1.0, SAMPLES)


@functools.cache
def framings():
    """{name: Framing} of the three framings at T_SAMPLES, and the index before the flip."""
    fr = frames.frenet_framing(CURVE, T_SAMPLES)
    T = fr.frames[:, :, 0]
    geo = frames.geodesic_reference(T, column=0)
    pt = frames.parallel_transport_ode(CURVE, T_SAMPLES, initial_normal=fr.frames[0][:, 1])
    q = pt.q if pt.q[0] @ fr.q[0] > 0 else -pt.q
    flip = SAMPLES // 2 - 1
    return {"frenet": fr, "geodesic": geo, "parallel": frames.Framing(q, pt.frames)}, flip


def turned(q):
    """The quaternion curves as drawn: c q for unit quaternions q (n, 4), c = TURN; (n, 4)."""
    return quat.multiply(TURN, q)


def jump():
    """(q before, q after, q before · i) at the Frenet flip, the sign of `after` chosen nearest."""
    f, flip = framings()
    a, b = f["frenet"].q[flip], f["frenet"].q[flip + 1]
    ai = quat.multiply(a, np.array([0.0, 1.0, 0.0, 0.0]))
    return a, (b if b @ ai >= 0 else -b), ai


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0187 estimated) and not at 16
# (0.0207): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part3/three_framings", title="One curve, three framings, three quaternion curves",
        samples={"draft": 25})
def three_framings():
    f, flip = framings()
    pts = CURVE(T_SAMPLES)
    objects = [ball_shell(BALL_AT, BALL)]
    labels = []
    for k, name in enumerate(NAMES):
        at = CURVE_AT + (0.0, 0.0, SPACING * (1 - k))
        parts = ((0, flip + 1), (flip + 1, SAMPLES)) if name == "frenet" else ((0, SAMPLES),)
        for a, b in parts:  # the Frenet tube in two pieces: its stripe jumps across the inflection
            objects += frame_tube(at + pts[a:b], f[name].frames[a:b], radius=RADIUS, material=name, stripe=STRIPE)
        for i in ARROWS_AT:
            n = f[name].frames[i][:, 1]
            objects.append(arrow(at + pts[i] + RADIUS * n, at + pts[i] + (RADIUS + 0.32) * n, radius=0.016,
                                 material="curve", name=f"{name} N"))
        labels.append(Label(TITLES[k], at=at + (0.0, 0.0, 0.55), colour=name, size=0.8))
        q = turned(f[name].q)
        # every quaternion curve halts and turns back at the inflection (kappa = 0: the frame's rate
        # vanishes there and changes sign), so each is drawn as two tubes, split there
        for a, b in ((0, flip + 1), (flip + 1, SAMPLES)):
            objects.append(ball_curve(q[a:b], BALL_AT, BALL, radius=0.036, material=name, hemispheres=False))
    a, b, _ = jump()
    arc = quat.slerp(turned(a), turned(b), np.linspace(0.0, 1.0, 40))
    objects.append(ball_curve(arc, BALL_AT, BALL, radius=0.018, material="angle", hemispheres=False))
    mid = ball_points(arc[20:21], BALL_AT, BALL)[0]
    labels.append(Label(r"flip: $q \to q\,i$", at=mid, colour="angle", size=0.8, offset=(0.0, 1.0)))
    labels.append(Label("inflection", at=CURVE_AT + pts[flip] + (0.0, 0.0, SPACING - 0.3), colour="ink", size=0.7))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0.0, 0.0, 0.0), azimuth=-90, elevation=20),
                 caption="Frenet jumps at the inflection by q → q·i (N, B reversed); parallel transport is smooth")
