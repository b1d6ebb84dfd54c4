"""Two rotations in turn equal the single rotation of their quaternion product Q = q₂ * q₁."""

import numpy as np

from pipeline.scene import Camera, Label, Stage, angle_arc, arc_midpoint, arrow, figure, quaternion, triad

Q1 = quaternion.from_axis_angle([1.0, 0.0, 0.0], np.pi / 2)  # 90° about x
Q2 = quaternion.from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)  # then 90° about z
PANELS = np.array([[-2.6, 0.0, 0.0], [0.0, 0.0, 0.0], [2.6, 0.0, 0.0]])


def frames():
    """(after q1, after q2 applied to that, the single rotation Q) as 3x3 frames."""
    in_turn = quaternion.to_matrix(Q2) @ quaternion.to_matrix(Q1)
    product = quaternion.to_matrix(quaternion.multiply(Q2, Q1))
    return quaternion.to_matrix(Q1), in_turn, product


def _perp(n):
    v = np.cross(n, [0.3, 0.5, 0.8])
    return v / np.linalg.norm(v)


@figure("part1/composition", title="Composition: R(q₂) R(q₁) = R(q₂ * q₁)")
def composition():
    f1, f12, fq = frames()
    axis_q, theta_q = quaternion.to_axis_angle(quaternion.multiply(Q2, Q1))
    objects, labels = [], []
    product_text = rf"$Q=q_2*q_1$: {np.degrees(theta_q):.0f}° about $\hat{{\mathbf{{n}}}}$"
    steps = [(PANELS[0], np.eye(3), f1, np.array([1.0, 0, 0]), np.pi / 2, r"$q_1$: 90° about $\hat{\mathbf{x}}$"),
             (PANELS[1], f1, f12, np.array([0, 0, 1.0]), np.pi / 2, r"then $q_2$: 90° about $\hat{\mathbf{z}}$"),
             (PANELS[2], np.eye(3), fq, axis_q, theta_q, product_text)]
    for origin, before, after, axis, angle, text in steps:
        start = _perp(axis)
        objects += [
            triad(before, origin=origin, length=0.9, style="ghost", radius=0.02),
            triad(after, origin=origin, length=0.9),
            arrow(origin - 0.9 * axis, origin + 1.3 * axis, radius=0.018, material="axis"),
            angle_arc(axis, angle, radius=0.4, start=start, center=origin + 0.25 * axis),
        ]
        labels += [Label(text, at=origin + (0, 0, -1.25), size=0.85),
                   Label(r"$\theta$", at=arc_midpoint(axis, angle, radius=0.58, start=start,
                                                      center=origin + 0.25 * axis), colour="angle", size=0.8)]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0.05), azimuth=-70, elevation=20, fov=16),
                 caption="the middle and right frames agree: quaternion multiplication composes rotations")
