"""A pair of frames is a pair of points in the ball; slerp between them is an arc of an ellipse.

slerp(q_a, q_b, t) runs along the great circle of S³ through q_a and q_b.  That circle lies in the plane of
R⁴ spanned by q_a and q_b, so its vector parts lie in the plane of R³ spanned by the vector parts of q_a and
q_b, through the origin: the projected great circle is an ellipse centred at the origin, touching the
boundary sphere where q0 = 0.  Left: the frames along the way, at t = 0, 1/4, 1/2, 3/4, 1.
"""

import numpy as np

from pipeline.scene import (
    Camera,
    Label,
    Stage,
    curve_tube,
    figure,
    great_circle,
    marker,
    quaternion,
    triad,
)

from ._ball import (
    ball_outline,
    ball_points,
    hemisphere,
    hemisphere_colours,
    signed_pieces,
    sphere_points,
    steady_camera,
    unit,
)


def pair(plane_n, minor, phi_a, phi_b):
    """Two unit quaternions cos φ U + sin φ W (φ = phi_a, phi_b in degrees) of one great circle whose
    ellipse in the ball has semi-axes 1 (along E2) and `minor` (along E1) in the plane ⟂ `plane_n`."""
    e1 = unit(np.cross([0.0, 0.0, 1.0], plane_n))
    e2 = np.cross(plane_n, e1)
    u = np.concatenate([[np.sqrt(1 - minor**2)], minor * e1])
    w = np.concatenate([[0.0], e2])
    return tuple(np.cos(np.radians(p)) * u + np.sin(np.radians(p)) * w for p in (phi_a, phi_b))


# The pair (the still and part2/frame_pairs_motion): an ellipse clearly elliptic (MINOR), its plane square
# to the camera, and no axis of the five frames along the way pointing at the camera (each keeps >= 50% of
# its length on screen; the plane and the angles were picked by a search over views; tests/scenes/test_part2.py
# measures it).
AZIMUTH, ELEVATION = -80.0, 34.0
PLANE_N = unit([0.05, -0.8, 0.59])
MINOR = 0.7
STILL_A, STILL_B = pair(PLANE_N, MINOR, -50.0, 32.0)
TS = np.linspace(0.0, 1.0, 5)
RIGHT = np.array([-np.sin(np.radians(AZIMUTH)), np.cos(np.radians(AZIMUTH)), 0.0])  # the image's rightward
STILL_C = 1.4 * RIGHT  # the still's ball: centre and drawn radius of the unit ball
STILL_R = 1.1
STRIP = np.array([(-3.75 + 0.86 * k) * RIGHT + (0.0, 0.0, -0.1) for k in range(len(TS))])


def slerp_arc(n=96, qa=STILL_A, qb=STILL_B):
    """Quaternions slerp(q_a, q_b, t) for t in [0, 1] (n, 4) and their ball points (n, 3) with signs."""
    q = quaternion.slerp(qa, qb, np.linspace(0.0, 1.0, n))
    x, sign = ball_points(q)
    return q, x, sign


def long_arc(n=160, qa=STILL_A, qb=STILL_B):
    """slerp(q_a, −q_b, t): the same great circle the other way round, through the southern hemisphere,
    to −q_b, the same frame as q_b.  (n, 4).  Flipping b → −b when a·b < 0 is what avoids it; here the
    slerp formula is written out, because ``quaternion.slerp`` always takes the short way."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    w = np.arccos(np.clip(qa @ -qb, -1.0, 1.0))
    return (np.sin((1 - t) * w) * qa + np.sin(t * w) * -qb) / np.sin(w)


def great_circle_points(n=256, qa=STILL_A, qb=STILL_B):
    """The whole great circle through q_a and q_b: cos φ q_a + sin φ q_b⊥, φ in [0, 2π) (n, 4)."""
    b = qb - (qa @ qb) * qa
    b /= np.linalg.norm(b)
    phi = 2 * np.pi * np.arange(n) / n
    return np.cos(phi)[:, None] * qa + np.sin(phi)[:, None] * b


def plane_normal(qa=STILL_A, qb=STILL_B):
    """Unit normal of the plane of the two vector parts (through the origin of the ball)."""
    return unit(np.cross(qa[1:], qb[1:]))


def strip_frames():
    """The frames R(slerp(q_a, q_b, t)) shown along the strip, (len(TS), 3, 3)."""
    return quaternion.to_matrix(quaternion.slerp(STILL_A, STILL_B, TS))


@figure("part2/frame_pairs", title="Two frames, two points: slerp is an ellipse arc centred at 0")
def frame_pairs():
    BALL_C, R = STILL_C, STILL_R  # noqa: N806 (the ball)
    _, arc, sign = slerp_arc()
    arc = R * arc
    gx, gsign = ball_points(great_circle_points(), radius=R)
    objects = [
        ball_outline(BALL_C, radius=R, equator=None),
        great_circle(plane_normal(), radius=R, center=BALL_C, tube_radius=0.008, material="curve"),
        curve_tube(BALL_C + gx, radius=0.016, closed=True, material="north", colours=hemisphere_colours(gsign),
                   name="ellipse"),
        curve_tube(BALL_C + arc, radius=0.045, material="north", colours=hemisphere_colours(sign), name="arc"),
        marker(BALL_C, radius=0.035, material="marker", name="origin"),
    ]
    long_q = long_arc()
    for x, sg in signed_pieces(long_q):  # the long way, to −q_b: dashed by hemisphere colour
        pts = BALL_C + R * x
        for k in range(0, len(pts) - 6, 10):
            objects.append(curve_tube(pts[k:k + 6], radius=0.022, material=hemisphere(sg), name="long_arc"))
    minus_b = BALL_C + R * ball_points(-STILL_B[None])[0][0]
    objects.append(marker(minus_b, radius=0.085, material="south", name="minus_b"))
    ends, end_sign = ball_points(np.array([STILL_A, STILL_B]), radius=R)
    for p in ends:
        objects.append(curve_tube(np.array([BALL_C, BALL_C + p]), radius=0.011, material="curve"))
    beads, bead_sign = ball_points(quaternion.slerp(STILL_A, STILL_B, TS), radius=R)
    for k, (p, s) in enumerate(zip(beads, bead_sign, strict=True)):
        key = k in (0, len(TS) - 1)
        objects.append(marker(BALL_C + p, radius=0.085 if key else 0.06, material=hemisphere(s) if key else "marker",
                              name="key" if key else "bead"))
    for k, (origin, frame) in enumerate(zip(STRIP, strip_frames(), strict=True)):
        key = k in (0, len(TS) - 1)
        objects.append(triad(frame, origin=origin, length=0.7 if key else 0.55, radius=0.03 if key else 0.022))
    mid = arc[len(arc) // 2]
    labels = [
        Label(r"$q_a$", at=BALL_C + ends[0] + 0.2 * unit(ends[0]), colour="north"),
        Label(r"$q_b$", at=BALL_C + ends[1] + 0.2 * unit(ends[1]), colour="north"),
        Label(r"$0$", at=BALL_C + (0.0, 0.0, -0.2), colour="grey", size=0.7),
        Label(r"$-q_b$: same frame, long way", at=minus_b + (0.35, 0, -0.32),
              colour="south", size=0.72),
        Label(r"slerp$(q_a,q_b,t)$", at=BALL_C + 0.45 * mid + (-0.15, 0, 0.5), size=0.8),
        Label(r"$q_a$", at=STRIP[0] + (0, 0, -0.85), colour="north"),
        Label(r"$q_b$", at=STRIP[-1] + (0, 0, -0.85), colour="north"),
        Label(r"$t=\frac{1}{2}$", at=STRIP[2] + (0, 0, -0.85), colour="grey", size=0.8),
    ]
    return Stage(objects=objects, labels=labels,
                 camera=CAMERA,
                 caption="slerp to q_b: an ellipse arc centred at 0; to −q_b (the same frame) the long way round")


CAMERA = steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION), np.concatenate(
    [sphere_points(STILL_C, STILL_R * 1.3), [STILL_C + 1.6 * STILL_R * RIGHT], STRIP - 0.6 * RIGHT - (0, 0, 0.9),
     STRIP + 0.6 * RIGHT + (0, 0, 0.7)]))
