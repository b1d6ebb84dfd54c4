"""A one-parameter rotation is a line through the balls.

θ runs from 0 to 4π about a fixed axis n̂: q(θ) = (cos θ/2, n̂ sin θ/2) sits at sin(θ/2) n̂.  It leaves the
centre of the northern ball (q = 1), reaches the boundary at +n̂ (θ = π, q0 = 0), continues in the southern
ball to its centre (q = −1, θ = 2π), out to −n̂ (θ = 3π) and back through the northern ball to 1 (θ = 4π).
The boundary spheres of the two balls are the same points (q0 = 0): that is where the line crosses over.
"""

import numpy as np

from pipeline.scene import (
    Camera,
    Label,
    Stage,
    angle_arc,
    arrow,
    curve_tube,
    figure,
    marker,
    quaternion,
    triad,
)

from ._ball import ball_outline, ball_points, dashed, hemisphere, signed_pieces, sphere_points, steady_camera, unit

AXIS = unit([0.5, -0.22, 0.84])
ANGLES = np.pi * np.array([0.5, 1.0, 2.0, 3.0, 4.0])  # the stations of the line: inside, boundary, −1, ...
STEPS = len(ANGLES)
ANGLE_TEXT = [r"\frac{\pi}{2}", r"\pi", r"2\pi", r"3\pi", r"4\pi"]
NORTH_C, SOUTH_C = np.array([-0.1, 0.0, 0.0]), np.array([2.45, 0.0, 0.0])
TRIAD_AT = np.array([-2.75, 0.0, -0.35])
TRIAD_LEN = 1.05
PITCH = 0.07
SAMPLES_PER_PI = 90


def turns_text(theta):
    """θ counted in whole turns, as the helix of the angle arc shows it: '¼ turn', '1 turn', '1½ turns'."""
    quarters = int(round(2 * theta / np.pi))  # θ in units of π/2: quarter turns
    whole, rest = divmod(quarters, 4)
    frac = {0: "", 1: "¼", 2: "½", 3: "¾"}[rest]
    text = (str(whole) if whole else "") + frac
    return f"{text} turn" + ("s" if quarters > 4 else "")


def centre(sign):
    return NORTH_C if sign >= 0 else SOUTH_C


def trail(step):
    """θ samples from 0 to this step's angle, their quaternions q(θ) and ball points x with signs of q0."""
    theta_end = ANGLES[step]
    theta = np.linspace(0.0, theta_end, int(round(SAMPLES_PER_PI * theta_end / np.pi)) + 1)
    q = quaternion.from_axis_angle(AXIS, theta)
    x, sign = ball_points(q)
    return theta, q, x, sign


def trail_pieces(step):
    """The trail split where q0 changes sign: [(points placed in their ball (m, 3), sign)]."""
    _, q, _, _ = trail(step)
    return [(centre(s) + x, s) for x, s in signed_pieces(q)]


def _camera(azimuth=-88.0, elevation=14.0):
    pts = [sphere_points(NORTH_C, 1.0), sphere_points(SOUTH_C, 1.0), sphere_points(TRIAD_AT, TRIAD_LEN * 1.35),
           [TRIAD_AT - 1.0 * AXIS, TRIAD_AT + 1.6 * AXIS, NORTH_C + (0, 0, -1.45), SOUTH_C + (0, 0, -1.45)]]
    return steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=azimuth, elevation=elevation),
                         np.concatenate(pts))


# The view of the stills and of part2/rotation_line_motion.  At θ = 2π and 4π the frame is the identity,
# and from _camera()'s default view its N̂ = ŷ points at the camera.  From here every axis of the frames
# shown (θ = π/2, π, 2π) keeps >= 45% of its length on screen, n̂ 75%, and the θ arc (⟂ n̂) faces the
# camera (tests/scenes/test_part2.py measures it).  Over the whole turn (the motion) every axis keeps
# >= 19%: a frame turning about n̂ sweeps cones about it, and one passes near any view that shows n̂ itself.
STILL_CAMERA = _camera(azimuth=-58.0, elevation=12.0)


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0189 estimated) and not at 16
# (0.0215): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part2/rotation_line", title="θ from 0 to 4π about n̂: a line through both balls", steps=STEPS,
        samples={"draft": 25})
def rotation_line(step):
    theta = ANGLES[step]
    q = quaternion.from_axis_angle(AXIS, theta)
    frame = quaternion.to_matrix(q)
    objects = [ball_outline(NORTH_C, equator="north", tube_radius=0.012),
               ball_outline(SOUTH_C, equator="south", tube_radius=0.012)]
    for c in (NORTH_C, SOUTH_C):
        objects += [dashed(c - AXIS, c + AXIS, dashes=14, radius=0.013),
                    marker(c, radius=0.05, material="marker"),
                    marker(c + AXIS, radius=0.04, material="marker"), marker(c - AXIS, radius=0.04, material="marker")]
    for pts, s in trail_pieces(step):
        objects.append(curve_tube(pts, radius=0.032, material=hemisphere(s), name="trail"))
    x, sign = ball_points(q[None])
    objects.append(marker(centre(sign[0]) + x[0], radius=0.085, material=hemisphere(sign[0]), name="current"))
    start = unit(np.cross(AXIS, [0.0, 1.0, 0.0]))
    arc_c = TRIAD_AT + 0.3 * AXIS
    objects += [
        triad(np.eye(3), origin=TRIAD_AT, length=TRIAD_LEN, style="ghost", radius=0.018),
        triad(frame, origin=TRIAD_AT, length=TRIAD_LEN, radius=0.028),
        arrow(TRIAD_AT - 0.9 * AXIS, TRIAD_AT + 1.45 * AXIS, radius=0.018, material="axis"),
        angle_arc(AXIS, theta, radius=0.36, start=start, center=arc_c, pitch=PITCH, tube_radius=0.012),
    ]
    north_txt, south_txt = "north", "south"
    labels = [
        Label(r"$\hat{\mathbf{n}}$", at=TRIAD_AT + 1.62 * AXIS, colour="axis"),
        Label(rf"$\theta={ANGLE_TEXT[step]}$: {turns_text(theta)}", at=TRIAD_AT + (0.0, 0.0, -1.45),
              colour="angle", size=0.8),
        Label(r"$\hat{\mathbf{T}}$", at=TRIAD_AT + 1.32 * TRIAD_LEN * frame[:, 0], colour="T", size=0.8),
        Label(r"$\hat{\mathbf{N}}$", at=TRIAD_AT + 1.32 * TRIAD_LEN * frame[:, 1], colour="N", size=0.8),
        Label(r"$\hat{\mathbf{B}}$", at=TRIAD_AT + 1.32 * TRIAD_LEN * frame[:, 2], colour="B", size=0.8),
        Label(r"$q=1$", at=NORTH_C + (0.3, 0, -0.16), colour=north_txt, size=0.75),
        Label(r"$q=-1$", at=SOUTH_C + (0.34, 0, -0.16), colour=south_txt, size=0.75),
        Label(r"$\theta=\pi$", at=NORTH_C + 1.22 * AXIS, colour="grey", size=0.75),
        Label(r"$\theta=\pi$", at=SOUTH_C + 1.22 * AXIS, colour="grey", size=0.75),
        Label(r"$3\pi$", at=NORTH_C - 1.2 * AXIS, colour="grey", size=0.75),
        Label(r"$3\pi$", at=SOUTH_C - 1.2 * AXIS, colour="grey", size=0.75),
        Label(r"north: $q_0\geq 0$", at=NORTH_C + (0, 0, -1.35), colour=north_txt, size=0.85),
        Label(r"south: $q_0<0$", at=SOUTH_C + (0, 0, -1.35), colour=south_txt, size=0.85),
    ]
    where = "northern" if sign[0] >= 0 else "southern"
    angle = ["π/2", "π", "2π", "3π", "4π"][step]
    return Stage(objects=objects, labels=labels, camera=STILL_CAMERA,
                 caption=f"θ = {angle}: q = (cos θ/2, n̂ sin θ/2) is the point sin(θ/2) n̂ of the {where} ball")
