"""The half-angle transform: (a, b) and (−a, −b) on S¹ give one and the same 2D frame."""

import numpy as np

from pipeline.scene import Label, Stage, angle_arc, arc_midpoint, arrow, complex2d, figure, great_circle, marker

from ._plane import frame_arrows, lift, top_camera

THETA = np.radians(110.0)
FRAME_AT = np.array([-1.5, 0.0])
CIRCLE_AT = np.array([1.4, 0.0])
Z = np.array([0.0, 0.0, 1.0])


def half_angle_points():
    ab = complex2d.from_angle(THETA)
    return ab, -ab


@figure("part1/half_angle", title="Half-angle transform: (a, b) and (−a, −b) are the same frame")
def half_angle():
    ab, minus_ab = half_angle_points()
    frame = complex2d.frame_matrix(ab)
    shapes, labels = frame_arrows(FRAME_AT, frame, length=0.9, radius=0.03)
    c = lift(CIRCLE_AT)[0]
    o = lift(FRAME_AT)[0]
    x = np.array([1.0, 0.0, 0.0])
    p, m = c + lift(ab)[0], c + lift(minus_ab)[0]
    objects = shapes + [
        arrow(o, o + 0.75 * x, radius=0.012, material="ghost"),
        angle_arc(Z, THETA, radius=0.42, start=x, center=o, tube_radius=0.012),
        great_circle(Z, radius=1.0, center=c, tube_radius=0.02, material="curve"),
        arrow(c - 1.25 * x, c + 1.3 * x, radius=0.008, material="ghost"),
        arrow(c - 1.25 * np.array([0, 1, 0]), c + 1.3 * np.array([0, 1, 0]), radius=0.008, material="ghost"),
        angle_arc(Z, THETA / 2, radius=0.35, start=x, center=c, tube_radius=0.012),
        marker(p, radius=0.075, material="north"),
        marker(m, radius=0.075, material="south"),
    ]
    labels += [
        Label(r"$\theta$", at=arc_midpoint(Z, THETA, radius=0.58, start=x, center=o), colour="angle"),
        Label(r"$\theta/2$", at=arc_midpoint(Z, THETA / 2, radius=0.6, start=x, center=c), colour="angle"),
        Label(r"$(a,\,b)$", at=p + [0.05, 0.28, 0.0]),
        Label(r"$(-a,\,-b)$", at=m + [0.0, -0.3, 0.0]),
    ]
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0, 0, 0)),
                 caption="a = cos θ/2, b = sin θ/2:  [T N] = [[a²−b², −2ab], [2ab, a²−b²]] for both points")
