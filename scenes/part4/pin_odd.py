"""Pin(2) → O(2): the even part covers the rotations, the odd part (unit vectors) the reflections.

Pin(N) has two components, the even products of unit vectors (Spin(N)) and the odd ones; the twisted
adjoint ρ(V) x = α(V) x V⁻¹ (clifford.versor_to_matrix) sends them 2:1 onto the two components of O(N),
det +1 (SO(N)) and det −1 (reflections and their products with rotations).  Drawn for N = 2, where every
component is a circle:

    top left     Spin(2): the rotors R = exp(−e12 φ/2) = cos φ/2 + e2e1 sin φ/2 at (cos φ/2, sin φ/2);
    top right    the odd part: the unit vectors n = cos ψ e1 + sin ψ e2, at (cos ψ, sin ψ);
    bottom       each element M of O(2) drawn at M e1 on its circle, with the frame (M e1, M e2) at the
                 centre: counter-clockwise (det +1) under Spin(2), clockwise (det −1) under the odd part.

R and −R (φ and φ + 2π) land on one rotation; n and −n on one reflection, x ↦ −n x n in the mirror ⊥ n.
"""

from dataclasses import replace

import numpy as np

from pipeline.algebra import clifford
from pipeline.scene import Camera, Label, Stage, arrow, curve_tube, figure, great_circle, marker

from ._common import CL2, MIRROR_M, coords

PHI = np.radians(110.0)  # the rotation shown
PSI = np.radians(35.0)  # the direction of the unit vector n shown
RADIUS = 0.8
COLUMNS = {"even": -2.3, "odd": 2.3}  # x of the two columns
TOP, BOTTOM = 1.35, -1.1  # z of Pin(2) and of O(2)
FACING = np.array([0.0, -1.0, 0.0])  # every circle lies in an xz plane, facing the camera
MIRROR_LINE = replace(MIRROR_M, opacity=1.0)  # the mirror ⊥ n in the plane: a line, drawn solid


def where(column, row, xy):
    """Plane coordinates (..., 2) on the circle of (column, row) -> world points."""
    xy = np.asarray(xy, dtype=float)
    centre = np.array([COLUMNS[column], 0.0, row])
    return centre + RADIUS * (xy[..., 0, None] * np.array([1.0, 0, 0]) + xy[..., 1, None] * np.array([0, 0, 1.0]))


def rotor(phi):
    """R = exp(−e12 φ/2) in Cl(2,0)."""
    return clifford.rotor(CL2.blade("e12"), phi)


def unit_vector(psi):
    """n = cos ψ e1 + sin ψ e2 in Cl(2,0)."""
    return CL2.vector([np.cos(psi), np.sin(psi)])


def pin_points():
    """Top row: (±R as points (cos φ/2, sin φ/2) via i = e2e1; ±n as points (cos ψ, sin ψ))."""
    z = clifford.even_cl2_to_complex(rotor(PHI))
    r = np.array([z.real, z.imag])
    n = coords(unit_vector(PSI))
    return (r, -r), (n, -n)


def images():
    """The O(2) matrices of R, −R, n, −n (twisted adjoint)."""
    R, n = rotor(PHI), unit_vector(PSI)
    return [clifford.versor_to_matrix(v) for v in (R, -R, n, -n)]


def _circle(column, row, material):
    return great_circle(FACING, radius=RADIUS, center=where(column, row, [0.0, 0.0]), tube_radius=0.022,
                        material=material)


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0109 estimated;
# 0.0090 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part4/pin_odd", title="Pin(2) → O(2): two components, each covered twice",
        samples={"final": 8})
def pin_odd():
    (r, mr), (n, mn) = pin_points()
    M_r, _, M_n, _ = images()
    objects = [_circle("even", TOP, "curve"), _circle("odd", TOP, "curve"),
               _circle("even", BOTTOM, "curve"), _circle("odd", BOTTOM, "curve")]
    labels = [
        Label("Spin(2): even", at=where("even", TOP, [0.0, 1.45]), colour="ink", size=0.9),
        Label("odd: unit vectors", at=where("odd", TOP, [0.0, 1.45]), colour="ink", size=0.9),
        Label("SO(2): det +1", at=where("even", BOTTOM, [0.0, -1.5]), colour="ink", size=0.9),
        Label("reflections: det −1", at=where("odd", BOTTOM, [0.0, -1.5]), colour="ink", size=0.9),
        Label("Pin(2)", at=(0.0, 0.0, TOP), colour="ink"),
        Label("O(2)", at=(0.0, 0.0, BOTTOM), colour="ink"),
    ]
    # Spin(2): ±R, both over one rotation.
    for p, name, mat in ((r, r"$R$", "north"), (mr, r"$-R$", "south")):
        objects.append(marker(where("even", TOP, p), radius=0.085, material=mat))
        labels.append(Label(name, at=where("even", TOP, 1.3 * p), colour=mat))
    # The odd part: ±n as arrows from the circle's centre, the mirror ⊥ n as a line.
    c = where("odd", TOP, [0.0, 0.0])
    for p, name, mat in ((n, r"$\mathbf{n}$", "axis"), (mn, r"$-\mathbf{n}$", "axis")):
        objects.append(arrow(c, where("odd", TOP, p), radius=0.024, material=mat))
        labels.append(Label(name, at=where("odd", TOP, 1.28 * p), colour="axis"))
    perp = np.array([-n[1], n[0]])
    objects.append(curve_tube(np.array([where("odd", TOP, -perp), where("odd", TOP, perp)]), radius=0.016,
                              material=MIRROR_LINE))
    # O(2): each element at M e1, with its frame (M e1, M e2) from the centre.
    for column, M, what in (("even", M_r, r"$\rho(\pm R)$"), ("odd", M_n, r"$\rho(\pm\mathbf{n})$")):
        c = where(column, BOTTOM, [0.0, 0.0])
        objects += [arrow(c, where(column, BOTTOM, M[:, 0]), radius=0.026, material="T"),
                    arrow(c, where(column, BOTTOM, 0.7 * M[:, 1]), radius=0.026, material="N"),
                    marker(where(column, BOTTOM, M[:, 0]), radius=0.06)]
        labels.append(Label(what, at=where(column, BOTTOM, 1.38 * M[:, 0]), colour="ink", size=0.9))
    for p in (r, mr):  # the covering: ghost lines from both preimages down to their image
        objects.append(curve_tube(np.array([where("even", TOP, p), where("even", BOTTOM, M_r[:, 0])]),
                                  radius=0.006, material="ghost"))
    for p in (n, mn):
        objects.append(curve_tube(np.array([where("odd", TOP, p), where("odd", BOTTOM, M_n[:, 0])]),
                                  radius=0.006, material="ghost"))
    # the reflection's mirror: the line ⊥ n, fixed by ρ(n)
    objects.append(curve_tube(np.array([where("odd", BOTTOM, -perp), where("odd", BOTTOM, perp)]), radius=0.016,
                              material=MIRROR_LINE))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0.0, 0.0, 0.1), azimuth=-90.0, elevation=6.0),
                 caption="±R give one rotation; ±n give one reflection x ↦ −n x n, its frame turned over")
