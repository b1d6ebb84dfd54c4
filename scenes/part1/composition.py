"""Two rotations in turn equal the single rotation of their quaternion product q = q₂ q₁.

Three panels side by side on screen: q₁ turns the identity by θ₁ about x̂; q₂ then turns that frame
by θ₂ about the fixed ẑ; the product q₂ q₁ turns the identity straight to the same frame by θ about
n̂ (docs/design.md §2: v -> q v q̄, so q₂ q₁ applies q₁ first).  The angles (60° then 120°) are
chosen so that no axis of the product frame lies along an identity axis (the 90°/90° example
permutes the axes and hides the identity under the result), and the camera so that every arc and
labelled arrow reads (tests/scenes/test_part1.py measures it).
"""

import numpy as np

from pipeline.scene import Camera, Label, Stage, angle_arc, arrow, figure, quaternion, triad

from ._view import screen_right

X_HAT, Z_HAT = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
THETA1, THETA2 = np.radians(60.0), np.radians(120.0)
Q1 = quaternion.from_axis_angle(X_HAT, THETA1)  # θ₁ = 60° about x̂
Q2 = quaternion.from_axis_angle(Z_HAT, THETA2)  # then θ₂ = 120° about ẑ
AZIMUTH, ELEVATION = -30.0, 40.0
PANELS = np.outer([-2.7, 0.0, 2.7], screen_right(AZIMUTH))
LENGTH = 0.9  # frame arrows
ARC_LIFT, ARC_RADIUS = 0.3, 0.42  # each arc: centred this far up its axis, this wide


def product():
    """q = q₂ q₁ and its (axis n̂, angle θ)."""
    q = quaternion.multiply(Q2, Q1)
    axis, angle = quaternion.to_axis_angle(q)
    return q, axis, angle


def frames():
    """(after q₁, after q₂ applied to that, the single rotation q₂ q₁) as 3x3 frames."""
    in_turn = quaternion.to_matrix(Q2) @ quaternion.to_matrix(Q1)
    return quaternion.to_matrix(Q1), in_turn, quaternion.to_matrix(product()[0])


def panels():
    """Per panel: (origin, frame before, frame after, axis, angle, arc start, axis name, angle name)."""
    f1, f12, fq = frames()
    _, n, theta = product()
    return [
        (PANELS[0], np.eye(3), f1, X_HAT, THETA1, np.eye(3)[1], r"\hat{\mathbf{x}}", r"\theta_1"),
        (PANELS[1], f1, f12, Z_HAT, THETA2, f1[:, 0], r"\hat{\mathbf{z}}", r"\theta_2"),
        (PANELS[2], np.eye(3), fq, n, theta, np.eye(3)[0], r"\hat{\mathbf{n}}", r"\theta"),
    ]


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0187 estimated;
# 0.0153 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/composition", title="Composition: R(q₂) R(q₁) = R(q₂ q₁)",
        samples={"final": 8})
def composition():
    objects, labels = [], []
    heads = (r"$q_1$: $\theta_1=60^\circ$ about $\hat{\mathbf{x}}$",
             r"then $q_2$: $\theta_2=120^\circ$ about $\hat{\mathbf{z}}$",
             rf"$q=q_2q_1$: $\theta={np.degrees(product()[2]):.0f}^\circ$ about $\hat{{\mathbf{{n}}}}$")
    for (origin, before, after, axis, angle, start, axis_name, angle_name), head in zip(panels(), heads, strict=True):
        arc = angle_arc(axis, angle, radius=ARC_RADIUS, start=start, center=origin + ARC_LIFT * axis,
                        tube_radius=0.016)
        objects += [
            triad(before, origin=origin, length=LENGTH, style="ghost", radius=0.022),
            triad(after, origin=origin, length=LENGTH),
            arrow(origin - 0.7 * axis, origin + 1.35 * axis, radius=0.018, material="axis"),
            arc,
        ]
        labels += [Label(head, at=origin + (0, 0, -1.45), size=0.8),
                   Label(rf"${axis_name}$", at=origin + 1.55 * axis, colour="axis", size=0.9),
                   Label(rf"${angle_name}$", at=arc.label_at(0.22), colour="angle", size=0.9)]
    _, n, _ = product()
    labels.append(Label(rf"$\hat{{\mathbf{{n}}}}=({n[0]:.2f},\ {n[1]:.2f},\ {n[2]:.2f})$",
                        at=PANELS[2] + (0, 0, -1.8), colour="axis", size=0.7))
    labels.append(Label("=", at=(PANELS[1] + PANELS[2]) / 2 + (0, 0, 0.2), size=1.8))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0.05), azimuth=AZIMUTH, elevation=ELEVATION, fov=16),
                 caption="grey: the frame before each turn; the middle and right frames are the same frame")
