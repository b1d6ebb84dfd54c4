"""Animation: slerp from frame q_a to frame q_b, the moving frame and its point on the ellipse arc.

q(t) = slerp(q_a, q_b, t) runs at constant speed along the great circle of S³ through q_a and q_b; in
the ball its vector part moves on the ellipse centred at 0 in the plane of the two vector parts
(`frame_pairs`, the still, explains why).  Left: the frame R(q(t)) between ghosts of R(q_a) and R(q_b).
Right: the point of q(t), the arc travelled so far (a fixed vertex count, grown), the radius to it.
"""

import numpy as np

from pipeline.scene import (
    Camera,
    Label,
    Stage,
    curve_tube,
    disc,
    figure,
    great_circle,
    growing_segment,
    marker,
    motion_frame,
    palette,
    quaternion,
    triad,
)

from ._ball import ball_outline, ball_points, hemisphere, hemisphere_colours, sphere_points, steady_camera, unit
from .frame_pairs import (
    AZIMUTH,
    ELEVATION,
    RIGHT,
    STILL_A,
    STILL_B,
    STILL_C,
    STILL_R,
    great_circle_points,
    plane_normal,
)

# The still's pair, ball and view: no axis of R(q(t)) points at the camera for any t (each keeps more
# than half its length on screen; tests/scenes/test_animations.py measures it at 31 values of t).
QA, QB = STILL_A, STILL_B
BALL_C, R = STILL_C, STILL_R

# The arc's plane, faint: the moving point stays in it (the still dropped its plane; the motion needs it).
PLANE_MAT = palette.Material("plastic", palette.srgb_to_linear("#c9bfa8"), roughness=0.5, opacity=0.45)

FRAMES = 90
TRIAD_AT = -2.0 * RIGHT
TRIAD_LEN = 1.0


def moving(t: float) -> np.ndarray:
    """q(t) = slerp(q_a, q_b, t)."""
    return quaternion.slerp(QA, QB, float(t))


def arc_so_far(t: float) -> np.ndarray:
    """Ball points of slerp(q_a, q_b, s) for s from 0 to t (64 points, a stub before it starts)."""
    def curve(s):
        return BALL_C + R * ball_points(quaternion.slerp(QA, QB, s))[0]
    return growing_segment(curve, 0.0, 1.0, t, samples=64)


def _camera():
    pts = np.concatenate([sphere_points(BALL_C, 1.12 * R), sphere_points(TRIAD_AT, 1.15 * TRIAD_LEN),
                          [BALL_C + (0, 0, -R - 0.35), TRIAD_AT + (0, 0, -1.45)]])
    return steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION), pts)


CAMERA = _camera()


STILLS = (0.7,)  # the still: past halfway


@figure("part2/frame_pairs_motion", title="slerp(q_a, q_b, t): the frame turns, its point runs along the arc",
        steps=1, frames=FRAMES, fps=30)
def frame_pairs_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    q = moving(t)
    frame = quaternion.to_matrix(q)
    gx, gsign = ball_points(great_circle_points(), radius=R)
    (p,), (s,) = ball_points(q[None], radius=R)
    ends, _ = ball_points(np.array([QA, QB]), radius=R)
    objects = [
        ball_outline(BALL_C, radius=R, equator=None),
        disc(BALL_C, plane_normal(), radius=0.995 * R, thickness=0.006, material=PLANE_MAT),
        great_circle(plane_normal(), radius=R, center=BALL_C, tube_radius=0.008, material="curve"),
        curve_tube(BALL_C + gx, radius=0.014, closed=True, material="north", colours=hemisphere_colours(gsign),
                   name="ellipse"),
        curve_tube(arc_so_far(t), radius=0.045, material="north", name="arc"),
        marker(BALL_C, radius=0.035, material="marker", name="origin"),
        marker(BALL_C + ends[0], radius=0.07, material="marker", name="key"),
        marker(BALL_C + ends[1], radius=0.07, material="marker", name="key"),
        curve_tube(np.array([BALL_C, BALL_C + p]), radius=0.013, material="curve", name="radius"),
        marker(BALL_C + p, radius=0.095, material=hemisphere(s), name="current"),
        triad(quaternion.to_matrix(QA), origin=TRIAD_AT, length=TRIAD_LEN, style="ghost", radius=0.016),
        triad(quaternion.to_matrix(QB), origin=TRIAD_AT, length=TRIAD_LEN, style="ghost", radius=0.016),
        triad(frame, origin=TRIAD_AT, length=TRIAD_LEN, radius=0.03),
    ]
    labels = [
        Label(r"$q_a$", at=BALL_C + ends[0] + 0.22 * unit(ends[0]), colour="north"),
        Label(r"$q_b$", at=BALL_C + ends[1] + 0.22 * unit(ends[1]), colour="north"),
        Label(r"$0$", at=BALL_C + (0.0, 0.0, -0.2), colour="grey", size=0.7),
        # inside the ellipse (toward 0), the end labels outside: the two never touch at t = 0 or 1
        Label(r"$q(t)$", at=BALL_C + 0.62 * p, colour="north", size=0.85, offset=(0.0, 0.6)),
        Label(r"$R(q(t))$", at=TRIAD_AT + (0.0, 0.0, -1.3), size=0.85),
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"t = {t:.2f}: q(t) = slerp(q_a, q_b, t), constant speed along the great circle")
