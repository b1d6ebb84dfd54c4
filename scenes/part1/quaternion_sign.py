"""q and −q are the same rotation: θ about n̂ and θ + 2π about n̂ give one frame."""

import numpy as np

from pipeline.scene import Camera, Label, Stage, angle_arc, arc_midpoint, arrow, figure, quaternion, triad

from ._view import spiral_arc, spiral_point

AXIS = np.array([0.2, 0.35, 1.0]) / np.linalg.norm([0.2, 0.35, 1.0])
THETA = np.radians(100.0)
LEFT, RIGHT = np.array([-1.4, 0.0, 0.0]), np.array([1.4, 0.0, 0.0])


def pair():
    q = quaternion.from_axis_angle(AXIS, THETA)
    return q, -q


@figure("part1/quaternion_sign", title="q and −q give the same frame: the double cover")
def quaternion_sign():
    q, minus_q = pair()
    start = np.cross(AXIS, [1.0, 0.0, 0.0])
    start /= np.linalg.norm(start)
    objects, labels = [], []
    # −q = (cos(θ/2 + π), n̂ sin(θ/2 + π)): the rotation by θ + 2π about the same axis.
    for origin, quat, angle, name in ((LEFT, q, THETA, r"$q$"), (RIGHT, minus_q, THETA + 2 * np.pi, r"$-q$")):
        frame = quaternion.to_matrix(quat)
        centre = origin + 0.2 * AXIS
        objects += [
            triad(np.eye(3), origin=origin, length=0.9, style="ghost", radius=0.02),
            triad(frame, origin=origin, length=0.9),
            arrow(origin - 0.8 * AXIS, origin + 1.45 * AXIS, radius=0.018, material="axis"),
            (angle_arc(AXIS, angle, radius=0.45, start=start, center=centre) if angle < 2 * np.pi else
             spiral_arc(AXIS, angle, 0.3, 0.62, start=start, center=centre)),
        ]
        labels += [Label(name, at=origin + (0, 0, -1.0), size=1.2),
                   Label(rf"${np.degrees(angle):.0f}^\circ$", colour="angle",
                         at=(arc_midpoint(AXIS, angle, radius=0.45, start=start, center=centre, outset=0.3)
                             if angle < 2 * np.pi else
                             spiral_point(AXIS, angle, 0.3, 0.62, start=start, center=centre, at=angle / 2)
                             + 0.3 * start))]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0.1), azimuth=-90, elevation=55, fov=16),
                 caption="q = (cos 50°, n̂ sin 50°) and −q = (cos 230°, n̂ sin 230°): R(q) = R(−q)")
