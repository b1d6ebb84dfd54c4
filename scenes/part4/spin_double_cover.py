"""Spin(N) → SO(N) is 2:1: R and −R are one rotation.

Step 1, Spin(3): the rotor R = exp(−B θ/2) is a unit quaternion; in the ball picture (vector part,
hemisphere colour) R and −R are antipodal points in opposite hemispheres, and both act on vectors as the
same rotation (one frame).  Step 2, Spin(2): the rotors exp(−e12 φ/2) form a circle that runs twice around
the circle SO(2) of rotations before closing; φ and φ + 2π (R and −R) lie over the same rotation.
"""

import numpy as np

from pipeline.algebra import clifford, projections
from pipeline.palette import NORTH, SOUTH
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    arrow,
    curve_tube,
    figure,
    great_circle,
    marker,
    shell,
    triad,
)

from ._common import CL2, CL3, unit

# --- Spin(3): one rotor and its negative
AXIS = unit([0.5, 0.2, 0.84])  # rotation axis n; B = I n is the plane of the rotation
THETA = np.radians(130.0)
VIEW_AZIMUTH = -60.0
TRIAD_AT = 2.7 * np.array([-np.sin(np.radians(VIEW_AZIMUTH)), np.cos(np.radians(VIEW_AZIMUTH)), 0.0])  # to the right

# --- Spin(2) over SO(2)
LOOP_HEIGHT, LOOP_OFFSET = 1.15, 0.32  # the Spin(2) loop: a (2, 1) curve on a torus above the base circle
PAIRS = np.radians([30.0, 150.0, 270.0])  # rotation angles φ whose two rotors are shown


def rotor3():
    """R = exp(−B θ/2) in Cl(3,0), B the unit bivector dual to the axis (B = e123 n)."""
    bivector = (CL3.pseudoscalar() * CL3.vector(AXIS)).grade(2)
    return clifford.rotor(bivector, THETA)


def ball_points():
    """Ball projections ((x, sign) of R, (x, sign) of −R), via the quaternion of each rotor."""
    r = rotor3()
    return (projections.ball(clifford.even_cl3_to_quaternion(r)),
            projections.ball(clifford.even_cl3_to_quaternion(-r)))


def rotor2(phi):
    """exp(−e12 φ/2) in Cl(2,0) (φ may be an array: a stack of rotors)."""
    return clifford.rotor(CL2.blade("e12") * np.ones(np.shape(phi)), phi)


def so2_point(phi):
    """Where the rotor of φ lands in SO(2): the image of e1 under its rotation (a point of the base circle)."""
    m = clifford.versor_to_matrix(rotor2(phi))
    return np.concatenate([m[..., :, 0], np.zeros(np.shape(phi) + (1,))], axis=-1)


def spin2_point(phi):
    """The rotor exp(−e12 φ/2) drawn above SO(2): over the base point at angle φ, offset around the tube
    by the rotor's half angle, so φ and φ + 2π (R and −R) sit on opposite sides.  Also its hemisphere sign."""
    z = clifford.even_cl2_to_complex(rotor2(phi))  # e^{iφ/2} = cos φ/2 + i sin φ/2
    c, s = np.real(z), np.imag(z)
    radius = 1.0 + LOOP_OFFSET * c
    phi = np.asarray(phi, dtype=float)
    pts = np.stack([radius * np.cos(phi), radius * np.sin(phi), LOOP_HEIGHT + LOOP_OFFSET * s], axis=-1)
    return pts, np.where(c >= 0, 1.0, -1.0)


def _spin3():
    (x, sx), (y, sy) = ball_points()
    frame = clifford.versor_to_matrix(rotor3())
    hemis = {1.0: ("north", "north"), -1.0: ("south", "south")}
    objects = [
        shell(radius=1.0, thickness=0.01),
        curve_tube(np.array([-1.0 * AXIS, 1.0 * AXIS]), radius=0.008, material="ghost"),
        marker((0, 0, 0), radius=0.03),
        marker(x, radius=0.07, material=hemis[float(sx)][0]),
        marker(y, radius=0.07, material=hemis[float(sy)][0]),
        triad(np.eye(3), origin=TRIAD_AT, length=0.85, radius=0.016, style="ghost"),
        triad(frame, origin=TRIAD_AT, length=0.85, radius=0.028),
        arrow(TRIAD_AT - 0.8 * AXIS, TRIAD_AT + 1.2 * AXIS, radius=0.016, material="axis"),
    ]
    labels = [
        Label(r"$R$", at=x + 0.2 * unit(x) + (0, 0, 0.08), colour=hemis[float(sx)][1]),
        Label(r"$-R$", at=y + 0.22 * unit(y) - (0, 0, 0.08), colour=hemis[float(sy)][1]),
        Label(r"$1$", at=(0.0, 0.0, -0.17), size=0.8),
        Label(r"$\hat{\mathbf{n}}$", at=TRIAD_AT + 1.36 * AXIS, colour="axis"),
        Label(r"$\rho(R) = \rho(-R)$", at=TRIAD_AT + (0, 0, -1.05), colour="ink"),
        Label(r"Spin(3) $\cong S^3$", at=(0.0, 0.0, -1.36), colour="ink"),
    ]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=TRIAD_AT / 2, azimuth=VIEW_AZIMUTH, elevation=18),
                 caption=f"θ = {np.degrees(THETA):.0f}°: R and −R are antipodal, in opposite hemispheres: one rotation")


def _spin2():
    phi = np.linspace(0.0, 4 * np.pi, 720, endpoint=False)
    loop, sign = spin2_point(phi)
    colours = np.where(sign[:, None] > 0, NORTH, SOUTH)
    objects = [
        great_circle((0, 0, 1), radius=1.0, tube_radius=0.03, material="curve"),
        curve_tube(loop, radius=0.03, closed=True, colours=colours),
    ]
    labels = [Label("SO(2)", at=(1.0, -1.0, -0.05), colour="ink"),
              Label("Spin(2)", at=(-1.5, -0.45, LOOP_HEIGHT + 0.2), colour="ink")]
    for k, f in enumerate(PAIRS):
        base = so2_point(f)
        objects.append(marker(base, radius=0.06))
        for g, name in ((f, r"$R$"), (f + 2 * np.pi, r"$-R$")):
            p, s = spin2_point(g)
            objects += [marker(p, radius=0.065, material="north" if s > 0 else "south"),
                        curve_tube(np.array([p, base]), radius=0.007, material="ghost")]
            if k == 0:
                labels.append(Label(name, at=p + 0.22 * unit(p - [0, 0, LOOP_HEIGHT]) * [1, 1, 0] + (0, 0, 0.1),
                                    colour="north" if s > 0 else "south"))
    labels.append(Label(r"$\rho(\pm R)$", at=so2_point(PAIRS[0]) * 1.33 - (0, 0, 0.1), colour="ink", size=0.9))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0.6), azimuth=-75, elevation=28),
                 caption="Spin(2) wraps twice around SO(2): φ and φ + 2π (R and −R) are one rotation")


@figure("part4/spin_double_cover", title="The double cover: R and −R are the same rotation", steps=2)
def spin_double_cover(step):
    return _spin3() if step == 0 else _spin2()
