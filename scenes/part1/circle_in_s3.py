"""q1 = q2 = 0: the rotations about ẑ are the circle q0² + q3² = 1, Part I's S¹ sitting inside S³.

With q = (cos θ/2, 0, 0, sin θ/2) the 3x3 matrix R3(q) becomes [[a²−b², −2ab, 0], [2ab, a²−b², 0], [0, 0, 1]]
with (a, b) = (q0, q3): the 2D half-angle frame of Part I, turning about ẑ.  Left: the circle (q0, q3) with
the point; middle: the frame R3(q); right: S³ as two balls (the spherical projection, docs/design.md §4),
where the circle is the vertical diameter of each ball: up the northern one (q0 ≥ 0) to the pole q = k at
θ = 180°, then back down through the southern one (q0 < 0).
"""

import numpy as np

from pipeline.geometry.ball import ball_outline, ball_points
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    angle_arc,
    arc_midpoint,
    arrow,
    curve_tube,
    figure,
    great_circle,
    marker,
    quaternion,
    triad,
)

from ._view import with_steady_camera

ANGLES = np.radians([100.0, 180.0, 280.0])
STEPS = len(ANGLES)
CIRCLE_C = np.array([-3.0, 0.0, 0.0])  # the (q0, q3) circle, in the xz plane facing the camera
FRAME_C = np.array([-0.6, 0.0, -0.35])
NORTH_C, SOUTH_C = np.array([1.45, 0.0, 0.0]), np.array([3.75, 0.0, 0.0])
R = 1.0
FRAME_L = 1.0  # the middle frame's arrows
ARC_LIFT = 0.3  # its θ arc, this far up ẑ: clear of the grey identity axes
Z = np.array([0.0, 0.0, 1.0])
CAMERA = Camera.looking_at(target=(0.4, 0.0, 0.0), azimuth=-90, elevation=35)


def rotation(step):
    """q = (cos θ/2, 0, 0, sin θ/2): the step's rotation about ẑ."""
    return quaternion.from_axis_angle(Z, ANGLES[step])


def _circle_point(q):
    """(q0, q3) drawn in the xz plane: q0 to the right, q3 up."""
    return CIRCLE_C + R * np.array([q[0], 0.0, q[3]])


def _stage(step):
    q = rotation(step)
    theta = ANGLES[step]
    north = q[0] >= 0
    half = np.linspace(-np.pi / 2, np.pi / 2, 91)
    arc_n = CIRCLE_C + R * np.stack([np.cos(half), np.zeros_like(half), np.sin(half)], axis=1)
    p = _circle_point(q)
    x, sign = ball_points(q[None], radius=R)
    ball_c = NORTH_C if sign[0] >= 0 else SOUTH_C
    objects = [
        great_circle((0, 1, 0), radius=R, center=CIRCLE_C, tube_radius=0.02, material="south"),
        curve_tube(arc_n, radius=0.026, material="north"),
        arrow(CIRCLE_C - 1.25 * np.array([1.0, 0, 0]), CIRCLE_C + 1.3 * np.array([1.0, 0, 0]), radius=0.008,
              material="ghost"),
        arrow(CIRCLE_C - 1.25 * Z, CIRCLE_C + 1.3 * Z, radius=0.008, material="ghost"),
        curve_tube(np.array([CIRCLE_C, p]), radius=0.012, material="north" if north else "south"),
        angle_arc((0, -1, 0), theta / 2, radius=0.35, start=(1, 0, 0), center=CIRCLE_C, tube_radius=0.012),
        marker(p, radius=0.075, material="north" if north else "south"),
        # The frame R3(q): the 2D frame of (a, b) = (q0, q3) in the xy plane, ẑ kept.
        triad(np.eye(3), origin=FRAME_C, style="ghost", length=FRAME_L, radius=0.02),
        triad(quaternion.to_matrix(q), origin=FRAME_C, length=FRAME_L, radius=0.034),
        angle_arc(Z, theta, radius=0.42, start=(1, 0, 0), center=FRAME_C + ARC_LIFT * Z, tube_radius=0.014),
        ball_outline(NORTH_C, R, equator="north"),
        ball_outline(SOUTH_C, R, equator="south"),
        curve_tube(np.array([NORTH_C - R * Z, NORTH_C + R * Z]), radius=0.022, material="north"),
        curve_tube(np.array([SOUTH_C - R * Z, SOUTH_C + R * Z]), radius=0.022, material="south"),
        marker(ball_c + x[0], radius=0.1, material="marker"),
    ]
    labels = [
        Label(r"$q_0$", at=CIRCLE_C + (1.45, 0.0, 0.0), colour="grey", size=0.8),
        Label(r"$q_3$", at=CIRCLE_C + (0.0, 0.0, 1.45), colour="grey", size=0.8),
        Label(r"$\theta/2$", at=CIRCLE_C + (0.45, 0.0, -0.2), colour="angle", size=0.8),  # under the arc's start
        Label(r"$(q_0,\,q_3)$", at=p + 0.35 * (p - CIRCLE_C) / R, colour="north" if north else "south"),
        Label(r"$R_3(q)$ about $\hat{\mathbf{z}}$", at=FRAME_C + (0.0, 0.0, -0.7), size=0.8),
        Label(rf"$\theta={np.degrees(theta):.0f}^\circ$", colour="angle", size=0.8,
              at=arc_midpoint(Z, theta, radius=0.42, start=(1, 0, 0), center=FRAME_C + ARC_LIFT * Z, outset=0.25)),
        Label(r"$q_0\geq 0$", at=NORTH_C + (0, 0, -R - 0.22), colour="north"),
        Label(r"$q_0<0$", at=SOUTH_C + (0, 0, -R - 0.22), colour="south"),
        Label(r"$q=(q_0,0,0,q_3)$", at=ball_c + (0.0, 0.0, R + 0.3), size=0.75),
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"θ = {np.degrees(theta):.0f}°: half the circle q1 = q2 = 0 in each ball: its diameter")


_steady = with_steady_camera(_stage, STEPS, CAMERA)


@figure("part1/circle_in_s3", title="q₁ = q₂ = 0: rotations about ẑ are Part I's circle S¹ inside S³", steps=STEPS)
def circle_in_s3(step):
    return _steady(step)
