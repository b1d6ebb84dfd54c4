"""The spherical projection trick: drop the last coordinate, keep its sign.

S¹ becomes the interval x ∈ [−1, 1] (two branches y = ±√(1 − x²)), S² two discs (z = ±√(1 − x² − y²)),
S³ the solid ball of vector parts (q1, q2, q3) with q0 = ±√(1 − |q|²).  Warm: the kept sign is +,
cool: it is −.
"""

import numpy as np

from pipeline.algebra import projections
from pipeline.scene import Camera, Label, Stage, curve_tube, disc, figure, great_circle, marker, palette, quaternion

from ._ball import ball_outline, dashed, hemisphere, unit

PANELS = np.array([[-3.0, 0.0, 0.0], [-0.4, 0.0, 0.0], [2.75, 0.0, 0.0]])
BALL_R = 0.78  # the two balls of the S³ panel
BALL_SHIFT = 0.86  # their centres: panel centre ∓ BALL_SHIFT x̂ (north left, south right)
CIRCLE_ANGLES = np.radians([40.0, 115.0, 200.0, 290.0])  # distinct x: no two land on one point
SPHERE_DIRS = [(40.0, 35.0), (55.0, 200.0), (-35.0, 110.0), (-50.0, 300.0)]  # (latitude, longitude) degrees
QUATS = quaternion.from_axis_angle(
    np.array([unit([1, 0.2, 0.9]), unit([-0.8, 0.1, 0.5]), unit([0.6, -0.3, -0.7]), unit([-0.5, 0.4, -0.6])]),
    np.radians([100.0, 250.0, 70.0, 290.0]),
)
DISC_MAT = palette.Material("plastic", palette.srgb_to_linear("#d9d6cf"), roughness=0.5, opacity=0.55)


def circle_points():
    """Points of S¹ (n, 2), their interval coordinates x (n,) and kept signs of y (n,)."""
    p = np.column_stack([np.cos(CIRCLE_ANGLES), np.sin(CIRCLE_ANGLES)])
    x, sign = projections.circle_to_interval(p)
    return p, x, sign


def s2_points():
    """Points of S² (n, 3), their disc coordinates (n, 2) and kept signs of z (n,)."""
    lat, lon = np.radians(np.array(SPHERE_DIRS)).T
    p = np.column_stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    xy, sign = projections.sphere_to_discs(p)
    return p, xy, sign


def s3_points():
    """The sample quaternions (n, 4), their ball points (n, 3) and signs of q0 (n,)."""
    x, sign = projections.ball(QUATS)
    return QUATS, x, sign


def _arc(a0, a1, centre, n=80):
    a = np.linspace(a0, a1, n)
    return centre + np.column_stack([np.cos(a), np.zeros(n), np.sin(a)])


def circle_panel(c):
    p, x, sign = circle_points()
    objs = [
        curve_tube(_arc(0.0, np.pi, c), radius=0.022, material="north"),
        curve_tube(_arc(np.pi, 2 * np.pi, c), radius=0.022, material="south"),
        curve_tube(np.array([c - (1, 0, 0), c + (1, 0, 0)]), radius=0.04, material="curve", name="interval"),
    ]
    for pt, xi, s in zip(p, x, sign, strict=True):
        on = c + (pt[0], 0.0, pt[1])
        down = c + (xi, 0.0, 0.0)
        objs += [marker(on, radius=0.07, material=hemisphere(s)), dashed(on, down, dashes=5, radius=0.008),
                 marker(down, radius=0.065, material=hemisphere(s), name="interval_point")]
    labels = [
        Label(r"$y=\pm\sqrt{1-x^2}$", at=c + (0, 0, -1.32), size=0.75),
        Label(r"$-1$", at=c + (-1.22, 0, 0.0), colour="grey", size=0.75),
        Label(r"$+1$", at=c + (1.22, 0, 0.0), colour="grey", size=0.75),
    ]
    return objs, labels


def sphere_panel(c):
    p, xy, sign = s2_points()
    objs = [disc(c, (0, 0, 1), radius=1.0, thickness=0.02, material=DISC_MAT)]
    for lat in np.radians([30.0, 60.0]):
        for s, mat in ((1, "north"), (-1, "south")):
            objs.append(great_circle((0, 0, 1), radius=np.cos(lat), center=c + (0, 0, s * np.sin(lat)),
                                     tube_radius=0.01, material=mat))
    for lon in np.radians([0.0, 60.0, 120.0]):
        n = (np.sin(lon), -np.cos(lon), 0.0)
        objs.append(great_circle(n, radius=1.0, center=c, tube_radius=0.007, material="ghost"))
    objs.append(great_circle((0, 0, 1), radius=1.0, center=c, tube_radius=0.014, material="curve"))
    for pt, d, s in zip(p, xy, sign, strict=True):
        on = c + pt
        down = c + (d[0], d[1], 0.03)
        objs += [marker(on, radius=0.07, material=hemisphere(s)), dashed(on, down, dashes=5, radius=0.008),
                 marker(down, radius=0.06, material=hemisphere(s), name="disc_point")]
    labels = [Label(r"$z=\pm\sqrt{1-x^2-y^2}$", at=c + (0, 0, -1.32), size=0.75)]
    return objs, labels


def ball_centre(c, sign):
    """Centre of the S³ panel's ball for a sign of q0: the northern ball left, the southern right."""
    return np.asarray(c, float) + (-BALL_SHIFT if sign >= 0 else BALL_SHIFT) * np.array([1.0, 0.0, 0.0])


def ball_panel(c):
    _, x, sign = s3_points()
    objs = []
    for s in (1.0, -1.0):
        bc = ball_centre(c, s)
        objs += ball_outline(bc, BALL_R, equator=hemisphere(s))
        objs.append(marker(bc, radius=0.03, material="marker"))
    for xi, s in zip(x, sign, strict=True):
        bc = ball_centre(c, s)
        objs += [curve_tube(np.array([bc, bc + BALL_R * xi]), radius=0.007, material="ghost"),
                 marker(bc + BALL_R * xi, radius=0.065, material=hemisphere(s), name="ball_point")]
    labels = [Label(r"$q_0=\pm\sqrt{1-|\mathbf{q}|^2}$", at=c + (0, 0, -1.32), size=0.75),
              Label(r"$q_0\geq 0$", at=ball_centre(c, 1) + (0, 0, BALL_R + 0.22), colour="north", size=0.7),
              Label(r"$q_0<0$", at=ball_centre(c, -1) + (0, 0, BALL_R + 0.22), colour="south", size=0.7)]
    return objs, labels


@figure("part2/sphere_projection", title="Spherical projection: drop one coordinate, keep its sign")
def sphere_projection():
    objects, labels = [], []
    names = (r"$S^1\to[-1,1]$", r"$S^2\to$ disc", r"$S^3\to$ two balls")
    for panel, c, name in zip((circle_panel, sphere_panel, ball_panel), PANELS, names, strict=True):
        objs, labs = panel(c)
        objects += objs
        labels += labs + [Label(name, at=c + (0, 0, 1.42), size=0.95)]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=16),
                 caption="S³: two balls glued at the rim; warm: the dropped coordinate is ≥ 0, cool: < 0")
