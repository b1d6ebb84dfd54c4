"""Quaternion frames of a curve: a (2,3) torus knot and its frame curve q(t) in the balls.

Each framing of the knot (Frenet, parallel transport, geodesic reference) is a sign-continuous path of unit
quaternions, drawn by the spherical projection: the part with q0 ≥ 0 in the northern ball, the part with
q0 < 0 in the southern one.  The path passes from one ball to the other where it touches the boundary
sphere (q0 = 0), at the same point of both spheres: the crossings are numbered 1, 2, ... in both balls.
The path is coloured by hemisphere (warm north, cool south); the framing's own colour is the knot's stripe
along N, so the framing's twist shows.  Black dots: t = 0 on the knot, q(0) in the ball.
"""

import numpy as np

from pipeline.algebra import curves, frames
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, frame_tube, marker

from ._ball import ball_outline, hemisphere, signed_pieces, sphere_points, steady_camera

KNOT = curves.torus_knot(p=2, q=3, R=1.0, r=0.4)
T = np.linspace(0.0, 2 * np.pi, 361)  # one period, both ends (the last frame is compared with the first)
KNOT_AT = np.array([-3.45, 0.0, 0.0])
SCALE = 1.2  # the knot is drawn 1.2 times its size (scaling a curve does not change its frames)
NORTH_C, SOUTH_C = np.array([0.2, 0.0, 0.0]), np.array([2.85, 0.0, 0.0])
R = 1.2  # drawn radius of the unit balls
FRAMINGS = ("frenet", "parallel", "geodesic")
NAMES = {"frenet": "Frenet frame", "parallel": "parallel transport",
         "geodesic": r"geodesic reference ($\hat{\mathbf{z}}$)"}


def framing(name):
    """The knot's framing `name` at the samples T: a Framing (q (n, 4) sign-continuous, frames (n, 3, 3))."""
    if name == "frenet":
        return frames.frenet_framing(KNOT, T)
    if name == "parallel":
        return frames.parallel_transport_ode(KNOT, T)
    if name == "geodesic":
        return frames.geodesic_reference(KNOT.tangent(T))
    raise ValueError(f"unknown framing {name!r}")


def centre(sign):
    return NORTH_C if sign >= 0 else SOUTH_C


def frame_curve(name):
    """The framing's quaternion path cut where q0 changes sign: [(points placed in their ball, sign)]."""
    return [(centre(s) + R * x, s) for x, s in signed_pieces(framing(name).q)]


def crossings(name):
    """Where the framing's path crosses q0 = 0, in the order it does: unit vector parts (k, 3).  Each is one
    point of S³ on the boundary of both balls: the path leaves one ball there and enters the other."""
    pieces = frame_curve(name)
    return np.array([(a[-1] - centre(s)) / R for a, s in pieces[:-1]])


def closing_angle(name):
    """The angle about T taking the frame at t = 0 to the frame at t = 2π (0 when the framing closes)."""
    f = framing(name).frames
    m = f[0].T @ f[-1]
    return float(np.arctan2(m[2, 1], m[1, 1]))


def _camera():
    pts = np.concatenate([sphere_points(NORTH_C, R), sphere_points(SOUTH_C, R), KNOT(T) * SCALE + KNOT_AT,
                          [KNOT_AT + (0, 0, 1.0), NORTH_C + (0, 0, -R - 0.4)]])
    return steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=28), pts)


CAMERA = _camera()


# Sample budget: at 16 spp its noisiest still scored mean FLIP 0.0314 at ci, above the bar of 0.02
# (bench/bench_clean.py; README, Time to a clean slide).
@figure("part2/knot_quaternion_map", title="A torus knot's frames as a curve on S³: three framings", steps=3,
        samples={"draft": 64, "final": 36})
def knot_quaternion_map(step):
    name = FRAMINGS[step]
    fr = framing(name)
    pts = SCALE * KNOT(T) + KNOT_AT
    objects = [
        frame_tube(pts[:-1], fr.frames[:-1], radius=0.11, closed=True, material="curve", stripe=name,
                   stripe_radius=0.05),
        ball_outline(NORTH_C, R, equator="north", tube_radius=0.012),
        ball_outline(SOUTH_C, R, equator="south", tube_radius=0.012),
        marker(NORTH_C, radius=0.03), marker(SOUTH_C, radius=0.03),
    ]
    pieces = frame_curve(name)
    for p, s in pieces:  # coloured by hemisphere, like every ball of Part II
        objects.append(curve_tube(p, radius=0.03, material=hemisphere(s), name="frame_curve"))
    labels = [Label(NAMES[name], at=KNOT_AT + (0, 0, 1.2), colour=name),
              Label(r"$t=0$", at=pts[0] + (0.4, 0, -0.3), colour="grey", size=0.75)]
    for k, x in enumerate(crossings(name)):  # the same point of S³ (q0 = 0) on both boundary spheres
        for c in (NORTH_C, SOUTH_C):
            objects.append(marker(c + R * x, radius=0.06, material="marker", name="crossing"))
            labels.append(Label(str(k + 1), at=c + (R + 0.2) * x, colour="ink", size=0.6))
    first, last = pieces[0][0][0], pieces[-1][0][-1]
    objects += [marker(first, radius=0.075, material="marker", name="start"),
                marker(last, radius=0.06, material="marker", name="end"),
                marker(pts[0], radius=0.15, material="marker", name="knot_start")]
    alpha = np.degrees(closing_angle(name))
    closes = np.allclose(fr.q[0], fr.q[-1], atol=1e-6)
    if closes:
        labels.append(Label(r"$q(0)=q(2\pi)$", at=first + (0.0, 0, 0.25), colour="ink", size=0.8))
    else:
        end_text = r"$q(2\pi)=-q(0)$" if np.allclose(fr.q[0], -fr.q[-1], atol=1e-6) else r"$q(2\pi)$"
        labels += [Label(r"$q(0)$", at=first + (0.0, 0, 0.25), colour="ink", size=0.8),
                   Label(end_text, at=last + (0.0, 0, -0.26), size=0.75)]
    labels += [
        Label(r"$q_0\geq 0$", at=NORTH_C + (0, 0, -R - 0.3), colour="north", size=0.85),
        Label(r"$q_0<0$", at=SOUTH_C + (0, 0, -R - 0.3), colour="south", size=0.85),
    ]
    captions = {
        "frenet": "Frenet: the frame closes up, its quaternion path ends at −q(0), the same frame",
        "parallel": f"parallel transport: twist-free, but the frame comes back turned {abs(alpha):.0f}° about T",
        "geodesic": "geodesic reference q = normalize(1 + ẑ·T, ẑ × T)·q_fix: a closed loop on S³",
    }
    return Stage(objects=objects, labels=labels, camera=CAMERA, caption=captions[name])
