"""The half-angle transform: (a, b) and (−a, −b) on S¹ give one and the same 2D frame.

On the circle: the radius to (a, b) at θ/2 (orange) and the radius to (−a, −b) at θ/2 + 180° (blue), each
with its arc from the x axis.  At the frame: doubling each angle, θ (orange) and θ + 360° (blue, a spiral
once round and on): both arcs end on the one T̂ drawn.
"""

import numpy as np

from pipeline.scene import (
    Label,
    Stage,
    angle_arc,
    arc_midpoint,
    arrow,
    complex2d,
    curve_tube,
    figure,
    great_circle,
    marker,
)

from ._plane import frame_arrows, lift, top_camera
from ._view import spiral_arc, spiral_point

THETA = np.radians(110.0)
FRAME_AT = np.array([-1.6, 0.0])
CIRCLE_AT = np.array([1.5, 0.0])
Z = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])


def half_angle_points():
    ab = complex2d.from_angle(THETA)
    return ab, -ab


def doubled_angles():
    """The angles of (a, b) and (−a, −b) on S¹, doubled: θ and θ + 2π, the turns drawn at the frame."""
    ab, minus_ab = half_angle_points()
    angles = np.arctan2([ab[1], minus_ab[1]], [ab[0], minus_ab[0]]) % (2 * np.pi)
    return 2 * angles


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0185 estimated;
# 0.0156 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/half_angle", title="Half-angle transform: (a, b) and (−a, −b) are the same frame",
        samples={"final": 8})
def half_angle():
    ab, minus_ab = half_angle_points()
    frame = complex2d.frame_matrix(ab)
    turn_p, turn_m = doubled_angles()
    shapes, labels = frame_arrows(FRAME_AT, frame, length=0.95, radius=0.032)
    c = lift(CIRCLE_AT)[0]
    o = lift(FRAME_AT)[0]
    p, m = c + lift(ab)[0], c + lift(minus_ab)[0]
    objects = shapes + [
        arrow(o, o + 0.8 * X, radius=0.012, material="ghost"),
        angle_arc(Z, turn_p, radius=0.36, start=X, center=o, tube_radius=0.014, material="north"),
        spiral_arc(Z, turn_m, 0.5, 0.78, start=X, center=o, tube_radius=0.014, material="south"),
        great_circle(Z, radius=1.0, center=c, tube_radius=0.016, material="curve"),
        arrow(c - 1.25 * X, c + 1.3 * X, radius=0.008, material="ghost"),
        arrow(c - 1.25 * np.array([0, 1, 0]), c + 1.3 * np.array([0, 1, 0]), radius=0.008, material="ghost"),
        curve_tube(np.array([c, p]), radius=0.014, material="north"),
        curve_tube(np.array([c, m]), radius=0.014, material="south"),
        angle_arc(Z, turn_p / 2, radius=0.3, start=X, center=c, tube_radius=0.013, material="north"),
        angle_arc(Z, turn_m / 2, radius=0.5, start=X, center=c, tube_radius=0.013, material="south"),
        marker(p, radius=0.075, material="north"),
        marker(m, radius=0.075, material="south"),
    ]
    labels += [
        Label(r"$\theta$", at=arc_midpoint(Z, turn_p, radius=0.36, start=X, center=o, outset=-0.17),
              colour="north", size=0.85),
        Label(r"$\theta+360^\circ$", colour="south", size=0.85,
              at=spiral_point(Z, turn_m, 0.5, 0.78, start=X, center=o, at=1.3 * np.pi) + (0.0, -0.22, 0.0)),
        Label(r"$\theta/2$", at=arc_midpoint(Z, turn_p / 2, radius=0.3, start=X, center=c, outset=0.2)
              + (0.05, 0.0, 0.0), colour="north", size=0.8),
        Label(r"$\theta/2+180^\circ$", at=c + (0.05, -0.75, 0.0), colour="south", size=0.8),
        Label(r"$(a,\,b)$", at=p + [0.05, 0.28, 0.0], colour="north"),
        Label(r"$(-a,\,-b)$", at=m + [-0.2, -0.3, 0.0], colour="south"),
    ]
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0, 0, 0)),
                 caption="a = cos θ/2, b = sin θ/2:  [T N] = [[a²−b², −2ab], [2ab, a²−b²]] for both points")
