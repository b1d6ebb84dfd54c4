"""Euler's theorem: every 3D frame is a spin by θ about one fixed axis n̂."""

import numpy as np

from pipeline.scene import Camera, Label, Stage, angle_arc, arc_midpoint, arrow, figure, quaternion, triad

from ._view import with_steady_camera

AXIS = np.array([1.0, 1.0, 2.0]) / np.sqrt(6.0)
ANGLES = np.radians([40.0, 80.0, 120.0])
STEPS = len(ANGLES)
# Seen from here every labelled axis (T, N, B at each step, n̂) keeps >= 55% of its length on screen
# and the θ arc (in the plane ⟂ n̂) shows 80% of its area; tests/scenes/test_part1.py measures both.
CAMERA = Camera.looking_at(target=(0.1, 0.1, 0.45), azimuth=80, elevation=30)
START = np.cross(AXIS, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(AXIS, [0.0, 0.0, 1.0]))
ARC_CENTRE = 0.35 * AXIS


def rotation(step):
    return quaternion.from_axis_angle(AXIS, ANGLES[step])


def _stage(step):
    theta = ANGLES[step]
    frame = quaternion.to_matrix(rotation(step))
    return Stage(
        objects=[
            triad(np.eye(3), style="ghost", length=1.0, radius=0.022),
            triad(frame, length=1.0, radius=0.03),
            arrow(-1.3 * AXIS, 1.55 * AXIS, radius=0.022, material="axis"),
            angle_arc(AXIS, theta, radius=0.45, start=START, center=ARC_CENTRE),
        ],
        labels=[
            Label(r"$\hat{\mathbf{n}}$", at=1.72 * AXIS, colour="axis"),
            Label(r"$\theta$", at=arc_midpoint(AXIS, theta, radius=0.62, start=START, center=ARC_CENTRE),
                  colour="angle"),
            Label(r"$\hat{\mathbf{T}}$", at=1.16 * frame[:, 0], colour="T"),
            Label(r"$\hat{\mathbf{N}}$", at=1.16 * frame[:, 1], colour="N"),
            Label(r"$\hat{\mathbf{B}}$", at=1.16 * frame[:, 2], colour="B"),
        ],
        camera=CAMERA,
        caption=f"θ = {np.degrees(theta):.0f}° about n̂ = (1, 1, 2)/√6; grey: the identity frame",
    )


_steady = with_steady_camera(_stage, STEPS, CAMERA)


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0173 estimated;
# 0.0136 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/euler_axis", title="Euler's theorem: one fixed axis n̂, one angle θ", steps=STEPS,
        samples={"final": 8})
def euler_axis(step):
    return _steady(step)
