"""Some set of axes is the identity; any other frame is one rotation about n̂ applied to it."""

import numpy as np

from pipeline.scene import Camera, Label, Stage, angle_arc, arc_midpoint, arrow, figure, quaternion, triad

from ._view import screen_right

AXIS = np.array([0.3, -0.5, 0.81])
AXIS = AXIS / np.linalg.norm(AXIS)
THETA = np.radians(135.0)
# From here every labelled arrow (x̂, ŷ, ẑ; M's columns; n̂) keeps >= 60% of its length on screen and
# the θ arc ⟂ n̂ 75% of its area (tests/scenes/test_part1.py measures it); panels side by side on screen.
AZIMUTH, ELEVATION = -35.0, 20.0
LEFT, RIGHT = -1.5 * screen_right(AZIMUTH), 1.3 * screen_right(AZIMUTH)


def frame():
    return quaternion.to_matrix(quaternion.from_axis_angle(AXIS, THETA))


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0173 estimated;
# 0.0137 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/identity_frame", title="Choose the identity; every frame is one rotation about n̂ away",
        samples={"final": 8})
def identity_frame():
    m = frame()
    start = np.cross(AXIS, [1.0, 0.0, 0.0])
    start /= np.linalg.norm(start)
    names = (r"$\hat{\mathbf{x}}$", r"$\hat{\mathbf{y}}$", r"$\hat{\mathbf{z}}$")
    colours = ("T", "N", "B")
    labels = [Label(n, at=LEFT + 1.15 * e, colour=c) for n, e, c in zip(names, np.eye(3), colours, strict=True)]
    labels += [Label(r"$I$", at=LEFT + (-0.25, -0.25, -0.25)),
               Label(r"$M = R(\theta,\hat{\mathbf{n}})$", at=RIGHT + 1.25 * m[:, 0] + (0, 0, 0.2)),
               Label(r"$\hat{\mathbf{n}}$", at=RIGHT + 1.65 * AXIS, colour="axis"),
               Label(r"$\theta$", at=arc_midpoint(AXIS, THETA, radius=0.62, start=start, center=RIGHT + 0.3 * AXIS),
                     colour="angle")]
    return Stage(
        objects=[
            triad(np.eye(3), origin=LEFT, length=0.95),
            triad(np.eye(3), origin=RIGHT, length=0.95, style="ghost", radius=0.02),
            triad(m, origin=RIGHT, length=0.95),
            arrow(RIGHT - 1.1 * AXIS, RIGHT + 1.45 * AXIS, radius=0.02, material="axis"),
            angle_arc(AXIS, THETA, radius=0.45, start=start, center=RIGHT + 0.3 * AXIS),
        ],
        labels=labels,
        camera=Camera.looking_at(target=(-0.1, 0, 0.35), azimuth=AZIMUTH, elevation=ELEVATION),
        caption="θ = 135° about n̂: tr M = 1 + 2 cos θ, and M − Mᵀ points along n̂",
    )
