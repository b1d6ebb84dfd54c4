"""Two reflections make a rotation: mirrors ⊥ m, then ⊥ n, at angle α turn x by 2α.

x ↦ −m x m ↦ −n(−m x m)n = (nm) x (mn).  The rotor R = nm = m·n + n∧m = cos α − B̂ sin α
(B̂ the unit bivector of m∧n) turns the m∧n plane by 2α about the mirrors' common line.
The mirrors are upright plates meeting along the z axis (drawn: the rotation axis); x lies in the xy
plane, the plane of B̂ (drawn as a translucent disc, B̂ = m∧n / |m∧n|, oriented from m to n).
Steps: the mirrors, then the first reflection, then the second (α = 50°); then α = 70°.
"""

from dataclasses import replace

import numpy as np

from pipeline.algebra import clifford
from pipeline.scene import Camera, Label, Stage, angle_arc, arc_midpoint, arrow, curve_tube, disc, figure, plate

from ._common import CL3, IMAGE, MIDWAY, MIRROR_M, MIRROR_N, PLANE, coords, vec

STEPS = 4
Z = np.array([0.0, 0.0, 1.0])  # the mirrors' intersection line: the rotation axis
X_ANGLE = np.radians(-35.0)
X = np.array([np.cos(X_ANGLE), np.sin(X_ANGLE), 0.0])  # the vector reflected twice
FIRST_PLANE = 0.0  # direction (angle in the xy plane) of the first mirror; the second is at +α
ALPHAS = np.radians([50.0, 50.0, 50.0, 70.0])  # angle between the mirrors, per step
SHOWN = (0, 1, 2, 2)  # how many reflections each step shows
MIRROR_WIDTH, MIRROR_HEIGHT, MIRROR_SINK = 2.3, 0.95, 0.07  # upright plates standing on the floor
NORMAL_AT, NORMAL_Z = 0.8, 0.45  # where the normals stand on their mirrors


AXIS_TOP = 1.35  # the drawn rotation axis runs from the floor to here
PLANE_RADIUS = 1.3
VIEW_AZIMUTH, VIEW_ELEVATION = -55.0, 24.0  # m, n and x all seen well across the line of sight
PLANE_LOOK = replace(PLANE, opacity=0.2)  # faint: B̂ under the vectors


def bivector_plane(alpha):
    """B̂ = m∧n / |m∧n| in Cl(3,0), and the unit normal of its plane (the dual axis, −I B̂ = m × n / |m × n|)."""
    m, n = (vec(v) for v in mirrors(alpha))
    wedge = m ^ n
    unit_b = wedge * (1.0 / np.sqrt(-(wedge * wedge).scalar))
    axis = (unit_b * CL3.pseudoscalar() * -1.0).grade(1)  # B̂ = I a  ⇔  a = −I B̂
    return unit_b, coords(axis)


def horizontal(angle) -> np.ndarray:
    return np.array([np.cos(angle), np.sin(angle), 0.0])


def mirrors(alpha):
    """Unit normals (m, n) of the two mirrors; the angle from m to n is α (about +z)."""
    return horizontal(FIRST_PLANE - np.pi / 2), horizontal(FIRST_PLANE + alpha - np.pi / 2)


def images(alpha):
    """(−m x m, −n(−m x m)n, (nm) x (mn)) as coordinates, all computed in Cl(3,0)."""
    m, n = (vec(v) for v in mirrors(alpha))
    x = vec(X)
    once = clifford.reflect(x, m)
    twice = clifford.reflect(once, n)
    rotor = clifford.rotor_from_reflections(m, n)  # R = n m
    return coords(once), coords(twice), coords(clifford.sandwich(rotor, x))


def mirror(direction, material):
    """The upright plate through the z axis along the horizontal `direction` (an angle)."""
    centre = (0.5 * MIRROR_HEIGHT - MIRROR_SINK) * Z
    return plate(centre, horizontal(direction), Z, MIRROR_WIDTH, MIRROR_HEIGHT, material=material)


def scene(alpha, shown):
    """(objects, labels): mirrors at angle α and the first `shown` reflections of x."""
    m, n = mirrors(alpha)
    once, twice, _ = images(alpha)
    back_m, back_n = -horizontal(FIRST_PLANE), -horizontal(FIRST_PLANE + alpha)  # the mirrors' far halves
    foot_m, foot_n = NORMAL_AT * back_m + NORMAL_Z * Z, NORMAL_AT * back_n + NORMAL_Z * Z
    tag = MIRROR_WIDTH / 2 + 0.15
    objects = [
        mirror(FIRST_PLANE, MIRROR_M),
        mirror(FIRST_PLANE + alpha, MIRROR_N),
        # Each normal stands on its mirror, on the far side of the axis from the vectors.
        arrow(foot_m, foot_m + 0.5 * m, radius=0.022, material="axis"),
        arrow(foot_n, foot_n + 0.5 * n, radius=0.022, material="axis"),
        angle_arc(Z, alpha, radius=0.55, start=back_m, center=NORMAL_Z * Z, tube_radius=0.016),
        arrow((0, 0, 0), X, radius=0.028, material="curve"),
        disc((0, 0, 0), normal=Z, radius=PLANE_RADIUS, thickness=0.008, material=PLANE_LOOK),
        arrow(-MIRROR_SINK * Z, AXIS_TOP * Z, radius=0.014, material="marker"),
    ]
    labels = [
        Label(r"$\mathbf{m}$", at=foot_m + 0.66 * m, colour="axis"),
        Label(r"$\mathbf{n}$", at=foot_n + 0.66 * n, colour="axis"),
        Label(r"$\alpha$", at=arc_midpoint(Z, alpha, radius=0.55, start=back_m, center=NORMAL_Z * Z, outset=0.14),
              colour="angle", size=0.9),
        Label(r"$\mathbf{x}$", at=1.15 * X, colour="vector"),
        # each mirror's name above its far end
        Label("mirror ⊥ m", at=(tag - 0.15) * back_m + (MIRROR_HEIGHT + 0.05) * Z, colour="mirror", size=0.9),
        Label("mirror ⊥ n", at=(tag - 0.15) * back_n + (MIRROR_HEIGHT + 0.05) * Z, colour="mirror", size=0.9),
        Label("rotation axis", at=(AXIS_TOP + 0.14) * Z, colour="ink", size=0.85),
        Label(r"plane of $\hat{B}$", at=PLANE_RADIUS * horizontal(-0.5 * np.pi + 0.35) + (0, 0, -0.1), colour="axis",
              size=0.85),
    ]
    if shown >= 1:
        objects += [arrow((0, 0, 0), once, radius=0.028, material=MIDWAY),
                    curve_tube(np.array([X, once]), radius=0.007, material="ghost")]
        labels.append(Label(r"$-\mathbf{m}\mathbf{x}\mathbf{m}$", at=1.2 * once, colour="midway", size=0.9))
    if shown >= 2:
        objects += [arrow((0, 0, 0), twice, radius=0.03, material=IMAGE),
                    curve_tube(np.array([once, twice]), radius=0.007, material="ghost"),
                    angle_arc(Z, 2 * alpha, radius=0.55, start=X, tube_radius=0.012)]
        labels += [Label(r"$(\mathbf{nm})\,\mathbf{x}\,(\mathbf{mn})$", at=1.22 * twice, colour="image",
                         size=0.9),
                   # on the arc's first stretch, between x and the first mirror: a sector no vector crosses
                   Label(r"$2\alpha$", at=0.72 * horizontal((X_ANGLE + FIRST_PLANE) / 2), colour="angle",
                         size=0.9)]
    return objects, labels


def camera():
    """One camera for every step: fitted to the complete picture at both mirror angles."""
    view = Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION)
    whole = np.concatenate([Stage(objects=o, labels=lab, camera=view).fit_points()
                            for o, lab in (scene(a, 2) for a in sorted(set(ALPHAS)))])
    return Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION, frame=whole)


# Sample budget: at 16 spp its noisiest still scored mean FLIP 0.0291 at ci, above the bar of 0.02
# (bench/bench_clean.py; README, Time to a clean slide).
@figure("part4/two_reflections", title="Two reflections make a rotation by twice the mirrors' angle",
        steps=STEPS,
        samples={"draft": 64, "final": 36})
def two_reflections(step):
    alpha = ALPHAS[step]
    objects, labels = scene(alpha, SHOWN[step])
    deg = np.degrees(alpha)
    captions = (
        f"mirrors ⊥ m and ⊥ n at α = {deg:.0f}°, meeting along the vertical axis",
        "reflect in the first mirror: x ↦ −m x m",
        f"then ⊥ n: x ↦ (nm) x (mn), turned by 2α = {2 * deg:.0f}° about the mirrors' line",
        f"α = {deg:.0f}°: the rotor R = nm = cos α − B̂ sin α turns x by 2α = {2 * deg:.0f}°",
    )
    return Stage(objects=objects, labels=labels, camera=camera(), caption=captions[step])
