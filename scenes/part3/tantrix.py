"""The tangent indicatrix (tantrix): the unit tangent T(s) of a curve traced on the unit sphere S².

Left: the (2, 3) torus knot (trefoil) with its tangent at one point.  Right: the same tangent
drawn from the centre of a translucent unit sphere; as s runs once round the knot, its tip
traces the tantrix, a closed curve on S².  Seen from high above, where the knot's crossings are
clean; no floor, so no soft shadow reads as a second knot.
"""

import numpy as np

from pipeline.algebra import curves
from pipeline.scene import Camera, Label, Stage, arrow, curve_tube, figure, marker, shell, sphere_curve

KNOT = curves.torus_knot(2, 3, R=1.0, r=0.42)
SAMPLES = 720
T = KNOT.parameters(SAMPLES)
KNOT_AT = np.array([-1.75, 0.0, 0.0])
SPHERE_AT = np.array([1.75, 0.0, 0.0])
S0 = 2.36  # the marked parameter value: the front of the knot, T across the view


def knot_points():
    return KNOT_AT + KNOT(T)


def tantrix():
    """T(s) (n, 3): the knot's unit tangents, points of the unit sphere."""
    return KNOT.tangent(T)


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0106 estimated;
# 0.0088 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part3/tantrix", title="The tantrix: the unit tangent T(s) traced on the sphere S²",
        samples={"final": 8})
def tantrix_figure():
    x0 = KNOT_AT + KNOT(S0)
    t0 = KNOT.tangent(S0)
    objects = [
        curve_tube(knot_points(), radius=0.06, closed=True, material="curve"),
        arrow(x0, x0 + 0.8 * t0, radius=0.03, material="T"),
        marker(x0, radius=0.075),
        shell(SPHERE_AT, 1.0),
        sphere_curve(SPHERE_AT + tantrix(), radius=1.0, center=SPHERE_AT, tube_radius=0.025, closed=True,
                     material="T"),
        arrow(SPHERE_AT, SPHERE_AT + 0.97 * t0, radius=0.025, material="T"),
        marker(SPHERE_AT, radius=0.04),
        marker(SPHERE_AT + t0, radius=0.06),
    ]
    labels = [
        Label(r"$\mathbf{x}(s)$", at=x0, colour="curve", offset=(0.0, -1.2)),
        Label(r"$\hat{\mathbf{T}}(s)$", at=x0 + 1.05 * t0 + (0, 0, 0.15), colour="T"),
        Label(r"$\hat{\mathbf{T}}(s)$", at=SPHERE_AT + 1.3 * t0, colour="T"),
        Label(r"$S^2$", at=SPHERE_AT + (-0.85, 0.0, 1.0), colour="curve"),
    ]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=62),
                 caption="x' = v T:  the tantrix is T(s) on S²; it closes because the knot does", floor=False)
