"""Rotation as complex multiplication: (a' + ib')(a + ib) carries points around S¹."""

import numpy as np

from pipeline.scene import Label, Stage, angle_arc, arc_midpoint, complex2d, curve_tube, figure, great_circle, marker

from ._plane import lift, top_camera

START = complex2d.from_angle(np.radians(30.0) * 2)  # the point a + ib at 30° on S¹
STEP = complex2d.from_angle(np.radians(50.0) * 2)  # multiply by a' + ib' = e^{i 50°}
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
    objects = [great_circle(Z, radius=1.0, tube_radius=0.015, material="curve")]
    labels = [Label(r"$a+ib$", at=lift(1.3 * pts[0])[0])]
    for k in range(1, len(pts)):
        a0 = np.arctan2(pts[k - 1][1], pts[k - 1][0])
        a1 = a0 + np.radians(50.0)
        arc = np.linspace(a0, a1, 40)
        ring = lift(1.0 * np.column_stack([np.cos(arc), np.sin(arc)]), 0.0)
        objects.append(curve_tube(ring, radius=0.035, material="north"))
        start = lift(pts[k - 1])[0]
        objects.append(angle_arc(Z, np.radians(50.0), radius=0.42 + 0.0 * k, start=start, tube_radius=0.01))
        if k == len(pts) - 1:
            labels.append(Label(r"$\times(a'+ib')$", at=arc_midpoint(Z, np.radians(50.0), radius=1.35,
                                                                     start=start)))
    for k, p in enumerate(pts):
        objects.append(marker(lift(p)[0], radius=0.075 if k == len(pts) - 1 else 0.055,
                              material="north" if k == len(pts) - 1 else "marker"))
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0, 0, 0), elevation=70),
                 caption=f"(a' + ib')^{step + 1}(a + ib) = e^(i(30° + {50 * (step + 1)}°)): angles add")
