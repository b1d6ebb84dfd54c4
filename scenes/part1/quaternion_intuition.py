"""The key to quaternion intuition: q⃗ = n̂ sin(θ/2) points along the axis that turns I into M, and its
length says how far to turn.

Left: the frame M = R(θ, n̂) over the identity (grey), its axis n̂ and the turn θ.  Right: the unit ball
of vector parts, with q⃗ drawn from its centre along n̂; the earlier steps' tips stay as beads, so the
growth of |q⃗| = sin(θ/2) with θ (0 at the identity, 1 at a half turn on the sphere) is seen.
"""

import numpy as np

from pipeline.geometry.ball import ball_outline
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    angle_arc,
    arc_midpoint,
    arrow,
    curve_tube,
    figure,
    marker,
    quaternion,
    triad,
)

from ._view import screen_right, with_steady_camera

AXIS = np.array([1.0, 1.0, 2.0]) / np.sqrt(6.0)
ANGLES = np.radians([45.0, 90.0, 135.0, 180.0])
STEPS = len(ANGLES)
AZIMUTH, ELEVATION = -25.0, 15.0  # n̂ (and q⃗) keep 90% of their length, every frame axis 50%, the θ arc 40%
FRAME_AT = -1.45 * screen_right(AZIMUTH)
BALL_AT = 1.45 * screen_right(AZIMUTH)
R = 1.0  # drawn radius of the unit ball
START = -np.cross(AXIS, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(AXIS, [0.0, 0.0, 1.0]))
CAMERA = Camera.looking_at(target=(0.0, 0.0, 0.3), azimuth=AZIMUTH, elevation=ELEVATION)


def quaternion_at(step):
    return quaternion.from_axis_angle(AXIS, ANGLES[step])


def vector_part(step):
    """q⃗ of the step's rotation (its length is sin(θ/2))."""
    return quaternion_at(step)[1:]


def _stage(step):
    theta = ANGLES[step]
    m = quaternion.to_matrix(quaternion_at(step))
    qv = vector_part(step)
    arc_c = FRAME_AT + 0.3 * AXIS
    objects = [
        triad(np.eye(3), origin=FRAME_AT, style="ghost", length=0.9, radius=0.02),
        triad(m, origin=FRAME_AT, length=0.9, radius=0.03),
        arrow(FRAME_AT - 0.9 * AXIS, FRAME_AT + 1.35 * AXIS, radius=0.02, material="axis"),
        angle_arc(AXIS, theta, radius=0.52, start=START, center=arc_c),
        ball_outline(BALL_AT, R, equator="ghost"),
        curve_tube(np.array([BALL_AT - R * AXIS, BALL_AT + R * AXIS]), radius=0.009, material="axis"),
        arrow(BALL_AT, BALL_AT + R * qv, radius=0.035, material="north"),
    ]
    objects += [marker(BALL_AT + R * vector_part(k), radius=0.055) for k in range(step)]
    size = np.linalg.norm(qv)
    labels = [
        Label(r"$\hat{\mathbf{n}}$", at=FRAME_AT + 1.5 * AXIS, colour="axis"),
        Label(r"$M$", at=FRAME_AT + (0.0, 0.0, -0.75)),
        Label(rf"$\theta={np.degrees(theta):.0f}^\circ$", colour="angle", size=0.85,
              at=arc_midpoint(AXIS, theta, radius=0.52, start=START, center=arc_c, outset=0.3)),
        Label(r"$\vec{\mathbf{q}}$", colour="north", at=BALL_AT + R * qv + 0.22 * screen_right(AZIMUTH)),
        Label(r"$\vec{\mathbf{q}}=\hat{\mathbf{n}}\sin(\theta/2)$", colour="north", size=0.85,
              at=BALL_AT + (0.0, 0.0, R + 0.3)),
        Label(r"$|\vec{\mathbf{q}}|=1$", at=BALL_AT + (0.0, 0.0, -R - 0.25), colour="grey", size=0.75),
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"θ = {np.degrees(theta):.0f}°: q⃗ lies along n̂ with length sin(θ/2) = {size:.2f}")


_steady = with_steady_camera(_stage, STEPS, CAMERA)


@figure("part1/quaternion_intuition", title="The key to quaternion intuition: q⃗ = n̂ sin(θ/2)", steps=STEPS)
def quaternion_intuition(step):
    return _steady(step)
