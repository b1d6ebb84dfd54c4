"""Rotation as complex multiplication: (a' + ib')(a + ib) carries points around S¹, and the frame
[T N] = R2(a, b) they stand for turns twice as far: θ for the frame, θ/2 on S¹.  One camera for all steps."""

import numpy as np

from pipeline.scene import Label, Stage, angle_arc, arc_midpoint, arrow, complex2d, figure, great_circle, marker

from ._plane import frame_arrows, lift, top_camera
from ._view import with_steady_camera

START = complex2d.from_angle(np.radians(30.0) * 2)  # the point a + ib at 30° on S¹
STEP = complex2d.from_angle(np.radians(50.0) * 2)  # multiply by a' + ib' = e^{i 50°}
BETA = np.radians(50.0)
STEPS = 3
Z = np.array([0.0, 0.0, 1.0])
CIRCLE_AT = np.array([-1.35, 0.0])
FRAME_AT = np.array([1.75, 0.0])
CAMERA = top_camera(target=(0, 0, 0), elevation=70)


def points(step):
    """START multiplied by STEP 0..step+1 times: (step + 2, 2) points on S¹."""
    out = [START]
    for _ in range(step + 1):
        out.append(complex2d.multiply(STEP, out[-1]))
    return np.array(out)


def _stage(step):
    pts = points(step)
    last = len(pts) - 1
    half = BETA * last  # the angle the point has moved on S¹ ...
    theta = 2 * half  # ... and the angle its frame has turned
    c, f = lift(CIRCLE_AT)[0], lift(FRAME_AT)[0]
    objects = [great_circle(Z, radius=1.0, center=c, tube_radius=0.015, material="curve")]
    labels = [Label(r"$a+ib$", at=c + lift(1.3 * pts[0])[0])]
    for k, p in enumerate(pts):
        tip = c + lift(p)[0]
        objects.append(arrow(c, c + (0.86 if k == last else 0.93) * lift(p)[0], radius=0.012,
                             material="north" if k == last else "ghost"))
        objects.append(marker(tip, radius=0.075 if k == last else 0.05, material="north" if k == last else "marker"))
    s0 = lift(pts[0])[0]
    objects.append(angle_arc(Z, half, radius=0.42, start=s0, center=c, tube_radius=0.013))
    labels += [
        Label(rf"$\theta/2={np.degrees(half):.0f}^\circ$", colour="angle", size=0.85,
              at=arc_midpoint(Z, half, radius=0.42, start=s0, center=c, outset=-0.6)),
        Label(rf"orange: $(a'+ib')^{{{last}}}(a+ib)$", at=c + (0.0, -1.3, 0.0), colour="north"),
    ]
    # The frame the latest point stands for, with the first point's frame in grey and the turn between.
    shapes, labs = frame_arrows(FRAME_AT, complex2d.frame_matrix(pts[-1]), length=0.85, radius=0.032)
    ghost, _ = frame_arrows(FRAME_AT, complex2d.frame_matrix(pts[0]), length=0.85, radius=0.02, style="ghost",
                            labels=False)
    t0 = lift(complex2d.frame_matrix(pts[0])[:, 0], 0.0)[0]
    objects += shapes + ghost + [angle_arc(Z, theta, radius=0.45, start=t0, center=f, tube_radius=0.013)]
    labels += labs + [Label(rf"$\theta={np.degrees(theta):.0f}^\circ$", colour="angle", size=0.85,
                            at=arc_midpoint(Z, theta, radius=0.45, start=t0, center=f, outset=0.3))]
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"{last} × 50° on S¹ (now at {30 + 50 * last}°): the frame R2(a, b) has turned "
                         f"{100 * last}°")


_steady = with_steady_camera(_stage, STEPS, CAMERA)


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0179 estimated;
# 0.0147 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/rotations_s1", title="2D rotations are complex multiplication on S¹", steps=STEPS,
        samples={"final": 8})
def rotations_s1(step):
    return _steady(step)
