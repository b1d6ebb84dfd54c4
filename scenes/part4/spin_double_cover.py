"""Spin(N) → SO(N) is 2:1: a full turn of a frame lifts to a path from R to −R; only 4π closes it.

Steps 1–2, Spin(3) in the ball (a rotor is a unit quaternion via i = e3e2, j = e1e3, k = e2e1; drawn at
its vector part, warm for scalar part ≥ 0, cool below, pipeline.geometry.ball): start at the rotor R of
a frame (130° about n) and keep turning the frame about the axis m, R(t) = exp(−B_m t/2) R, B_m = I m.
Step 1 runs t from 0 to 2π: the frame ρ(R(t)) is back where it started, but the rotor ends at −R,
the antipode in the other hemisphere: the path is open.  Step 2 runs on to 4π and the path closes:
the belt trick of Part I, seen in the group.  The same small triad ρ(R) = ρ(−R) stands at both ends.
Step 3, Spin(2): the rotors exp(−e12 φ/2) form a circle that runs twice around the circle SO(2) of
rotations before closing; φ and φ + 2π (R and −R) lie over the same rotation.
One camera for all three steps.
"""

import numpy as np

from pipeline.algebra import clifford, projections
from pipeline.geometry.ball import signed_pieces
from pipeline.palette import NORTH, SOUTH
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    angle_arc,
    arc_midpoint,
    arrow,
    curve_tube,
    figure,
    great_circle,
    marker,
    shell,
    triad,
)

from ._common import CL2, CL3, unit

# --- Spin(3): a rotor, and the path of a frame turned on about m
AXIS = unit([0.5, 0.2, 0.84])  # R turns the frame by THETA about n = AXIS
THETA = np.radians(130.0)
TURN_AXIS = unit([-0.26, -0.91, 0.32])  # m: the frame keeps turning about m
TURNS = (2 * np.pi, 4 * np.pi)  # how far the frame is turned in steps 1 and 2
VIEW_AZIMUTH, VIEW_ELEVATION = -65.0, 20.0
TRIAD_AT = 2.9 * np.array([-np.sin(np.radians(VIEW_AZIMUTH)), np.cos(np.radians(VIEW_AZIMUTH)), 0.0])
SMALL = 0.32  # length of the small triads at R and −R
HEMI = {1.0: "north", -1.0: "south"}

# --- Spin(2) over SO(2), drawn where the ball is
LOOP_HEIGHT, LOOP_OFFSET = 1.15, 0.32  # the Spin(2) loop: a (2, 1) curve on a torus above the base circle
SPIN2_AT = TRIAD_AT / 2 + np.array([0.0, 0.0, -0.8])  # centred in the shared view
PAIRS = np.radians([30.0, 150.0, 270.0])  # rotation angles φ whose two rotors are shown


def rotor3():
    """R = exp(−B θ/2) in Cl(3,0), B the unit bivector dual to the axis (B = e123 n)."""
    bivector = (CL3.pseudoscalar() * CL3.vector(AXIS)).grade(2)
    return clifford.rotor(bivector, THETA)


def turn_rotor(t):
    """exp(−B_m t/2), B_m = e123 m: the rotor of turning by t about m (t may be an array)."""
    bivector = (CL3.pseudoscalar() * CL3.vector(TURN_AXIS)).grade(2)
    return clifford.rotor(bivector * np.ones(np.shape(t)), t)


def path(t):
    """The lifted path R(t) = exp(−B_m t/2) R in Spin(3), as unit quaternions (..., 4)."""
    return clifford.even_cl3_to_quaternion(turn_rotor(t) * rotor3())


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
    return SPIN2_AT + np.concatenate([m[..., :, 0], np.zeros(np.shape(phi) + (1,))], axis=-1)


def spin2_point(phi):
    """The rotor exp(−e12 φ/2) drawn above SO(2): over the base point at angle φ, offset around the tube
    by the rotor's half angle, so φ and φ + 2π (R and −R) sit on opposite sides.  Also its hemisphere sign."""
    z = clifford.even_cl2_to_complex(rotor2(phi))  # e^{iφ/2} = cos φ/2 + i sin φ/2
    c, s = np.real(z), np.imag(z)
    radius = 1.0 + LOOP_OFFSET * c
    phi = np.asarray(phi, dtype=float)
    pts = np.stack([radius * np.cos(phi), radius * np.sin(phi), LOOP_HEIGHT + LOOP_OFFSET * s], axis=-1)
    return SPIN2_AT + pts, np.where(c >= 0, 1.0, -1.0)


def _path_shapes(turn):
    t = np.linspace(0.0, turn, int(240 * turn / (2 * np.pi)) + 1)
    shapes = [curve_tube(pts, radius=0.022, material=HEMI[s]) for pts, s in signed_pieces(path(t))]
    for tk in np.arange(0.5, turn / np.pi, 1.0) * np.pi:  # direction arrows at t = π/2, 3π/2, ...
        a, b = projections.ball(path(np.array([tk - 0.06, tk + 0.06])))[0]
        sign = projections.ball(path(tk))[1]
        # dark, not the path's hemisphere colour: an arrowhead of the tube's own colour merges into it
        shapes.append(arrow(a, b + 0.08 * unit(b - a), radius=0.022, head_radius=0.06, material="marker",
                            name=f"direction[{HEMI[float(sign)]}]"))
    return shapes


def _spin3(step):
    turn = TURNS[step]
    (x, sx), (y, sy) = ball_points()
    frame = clifford.versor_to_matrix(rotor3())
    objects = [
        shell(radius=1.0, thickness=0.01),
        marker((0, 0, 0), radius=0.03),
        *_path_shapes(turn),
        marker(x, radius=0.06, material=HEMI[float(sx)]),
        marker(y, radius=0.06, material=HEMI[float(sy)]),
        triad(frame, origin=x, length=SMALL, radius=0.012),
        triad(frame, origin=y, length=SMALL, radius=0.012),
        triad(frame, origin=TRIAD_AT, length=0.85, radius=0.028),
        arrow(TRIAD_AT - 0.9 * TURN_AXIS, TRIAD_AT + 1.25 * TURN_AXIS, radius=0.016, material="axis"),
        angle_arc(TURN_AXIS, turn, radius=0.62, center=TRIAD_AT - 0.35 * TURN_AXIS, start=frame[:, 0],
                  tube_radius=0.014, pitch=0.16),
    ]
    end = "-R" if step == 0 else "R"
    labels = [
        Label(r"$R$", at=x + 0.22 * unit(x) + (0, 0, 0.1), colour=HEMI[float(sx)]),
        Label(r"$-R$", at=y + 0.26 * unit(y) - (0, 0, 0.1), colour=HEMI[float(sy)]),
        Label(r"$1$", at=(0.0, 0.0, -0.17), size=0.8),
        Label(r"$\hat{\mathbf{m}}$", at=TRIAD_AT + 1.42 * TURN_AXIS, colour="axis"),
        Label(r"$2\pi$" if step == 0 else r"$4\pi$", colour="angle",
              at=arc_midpoint(TURN_AXIS, np.pi, radius=0.62, center=TRIAD_AT - 0.35 * TURN_AXIS,
                              start=frame[:, 0], outset=0.2 if step == 0 else 0.34)),
        Label(r"$\rho(R) = \rho(-R)$", at=TRIAD_AT + (0, 0, -1.25), colour="ink"),
        Label(r"Spin(3) $\cong S^3$", at=(0.0, 0.0, -1.3), colour="ink"),
    ]
    caption = ("turn the frame 2π about m: the frame is back, the rotor has run from R to −R: open"
               if step == 0 else
               f"turn on to 4π: the path closes at {end}; a loop in Spin(3) needs 4π (the belt trick)")
    return objects, labels, caption


def _spin2():
    phi = np.linspace(0.0, 4 * np.pi, 720, endpoint=False)
    loop, sign = spin2_point(phi)
    colours = np.where(sign[:, None] > 0, NORTH, SOUTH)
    objects = [
        great_circle((0, 0, 1), radius=1.0, center=SPIN2_AT, tube_radius=0.03, material="curve"),
        curve_tube(loop, radius=0.03, closed=True, colours=colours),
    ]
    labels = [Label("SO(2)", at=SPIN2_AT + (1.0, -1.0, -0.05), colour="ink"),
              Label("Spin(2)", at=SPIN2_AT + (-1.5, -0.45, LOOP_HEIGHT + 0.2), colour="ink")]
    for k, f in enumerate(PAIRS):
        base = so2_point(f)
        objects.append(marker(base, radius=0.06))
        for g, name in ((f, r"$R$"), (f + 2 * np.pi, r"$-R$")):
            p, s = spin2_point(g)
            objects += [marker(p, radius=0.065, material=HEMI[float(s)]),
                        curve_tube(np.array([p, base]), radius=0.007, material="ghost")]
            if k == 0:
                out = (p - SPIN2_AT - [0, 0, LOOP_HEIGHT]) * [1, 1, 0]
                labels.append(Label(name, at=p + 0.22 * unit(out) + (0, 0, 0.1), colour=HEMI[float(s)]))
    labels.append(Label(r"$\rho(\pm R)$", at=SPIN2_AT + (so2_point(PAIRS[0]) - SPIN2_AT) * 1.33 - (0, 0, 0.1),
                        colour="ink", size=0.9))
    return objects, labels, "Spin(2) wraps twice around SO(2): φ and φ + 2π (R and −R) are one rotation"


def _scene(step):
    return _spin3(step) if step < 2 else _spin2()


def camera():
    """One camera for all steps, fitted to what every step shows."""
    view = Camera.looking_at(target=(0.0, 0.0, 0.0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION)
    pts = np.concatenate([Stage(objects=o, labels=lab, camera=view).fit_points()
                          for o, lab, _ in (_scene(k) for k in range(3))])
    return Camera.looking_at(target=(0.0, 0.0, 0.0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION, frame=pts)


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0191 estimated) and not at 16
# (0.0207): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part4/spin_double_cover", title="The double cover: R and −R are the same rotation", steps=3,
        samples={"draft": 25})
def spin_double_cover(step):
    objects, labels, caption = _scene(step)
    return Stage(objects=objects, labels=labels, camera=camera(), caption=caption)
