"""Rotation as complex multiplication: (a' + ib')(a + ib) carries points around S¹."""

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

from ._plane import lift, top_camera

START = complex2d.from_angle(np.radians(30.0) * 2)  # the point a + ib at 30° on S¹
STEP = complex2d.from_angle(np.radians(50.0) * 2)  # multiply by a' + ib' = e^{i 50°}
BETA = np.radians(50.0)
Z = np.array([0.0, 0.0, 1.0])


def points(step):
    """START multiplied by STEP 0..step+1 times: (step + 2, 2) points on S¹."""
    out = [START]
    for _ in range(step + 1):
        out.append(complex2d.multiply(STEP, out[-1]))
    return np.array(out)


@figure("part1/rotations_s1", title="2D rotations are complex multiplication on S¹", steps=3)
def rotations_s1(step):
    pts = points(step)
    last = len(pts) - 1
    objects = [great_circle(Z, radius=1.0, tube_radius=0.015, material="curve")]
    labels = [Label(r"$a+ib$", at=lift(1.3 * pts[0])[0])]
    for k, p in enumerate(pts):
        tip = lift(p)[0]
        objects.append(arrow((0, 0, 0), 0.93 * tip, radius=0.012, material="north" if k == last else "ghost"))
        objects.append(marker(tip, radius=0.075 if k == last else 0.05, material="north" if k == last else "marker"))
    # The latest multiplication: the arc it travels on S¹ and its angle at the centre.
    a0 = np.arctan2(pts[-2][1], pts[-2][0])
    arc = np.linspace(a0, a0 + BETA, 48)
    objects.append(curve_tube(lift(np.column_stack([np.cos(arc), np.sin(arc)])), radius=0.035, material="north"))
    start = lift(pts[-2])[0]
    objects.append(angle_arc(Z, BETA, radius=0.4, start=start, tube_radius=0.012))
    labels += [
        Label(r"$50^\circ$", at=arc_midpoint(Z, BETA, radius=0.58, start=start), colour="angle"),
        Label(rf"$(a'+ib')^{{{step + 1}}}(a+ib)$", at=lift(1.38 * pts[-1])[0]),
    ]
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0, 0, 0), elevation=70),
                 caption=f"each multiplication by a' + ib' = e^(i·50°) adds 50°: now at {30 + 50 * (step + 1)}°")
