"""The even subalgebras: Cl(2)⁺ = span{1, e12} is ℂ, Cl(3)⁺ is ℍ; their rotors turn vectors.

Left, Cl(2,0): e12² = −1, so a + b e2e1 is the complex number a + ib (clifford.complex_to_even_cl2); the
rotor R = exp(−e12 θ/2) = e^{iθ/2} turns v by θ in the e1e2 plane (drawn facing the viewer: e1 to the
right, e2 up).  Right, Cl(3,0): the rotor
R = exp(−B θ/2) for a unit bivector B turns the plane of B by θ about its dual axis n; R is the unit
quaternion (cos θ/2, n sin θ/2) under i = e3e2, j = e1e3, k = e2e1 and R v R̃ = q v q̄; the frame
e_i' = R e_i R̃ (colours T, N, B) stands beside the plane, over the ghost of e1, e2, e3.
"""

import numpy as np

from pipeline.algebra import clifford
from pipeline.scene import Camera, Label, Stage, angle_arc, arc_midpoint, arrow, disc, figure, triad

from ._common import CL2, IMAGE, PLANE, coords, unit, vec

LEFT, RIGHT = np.array([-2.3, 0.0, 0.0]), np.array([0.7, 0.0, 0.0])
FRAME_AT = np.array([2.75, 0.0, 0.0])  # the right panel's frame R e_i R̃, beside its plane
THETA = np.radians(75.0)
# Cl(2): where e1, e2 are drawn (the plane faces the camera), and the vector v (in e1, e2 coordinates)
E1_WORLD, E2_WORLD = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
V2 = np.array([np.cos(np.radians(40.0)), np.sin(np.radians(40.0))])
# Cl(3): the plane of B, spanned by u -> w (B = u∧w, normalized), and its dual axis n = u × w.  n leans
# back from the camera by ~57° so the plane is seen open and n stands clearly out of it.
VIEW_AZIMUTH, VIEW_ELEVATION = -90.0, 12.0
_AZ, _EL = np.radians(VIEW_AZIMUTH), np.radians(VIEW_ELEVATION)
_TOWARDS = np.array([np.cos(_EL) * np.cos(_AZ), np.cos(_EL) * np.sin(_AZ), np.sin(_EL)])
_RIGHT = unit(np.cross(-_TOWARDS, [0.0, 0.0, 1.0]))
_UP = np.cross(_RIGHT, -_TOWARDS)
AXIS3 = unit(0.55 * _TOWARDS + 0.83 * _UP)
_ACROSS = np.cross(AXIS3, _RIGHT)
U3 = unit(np.cos(np.radians(-100.0)) * _RIGHT + np.sin(np.radians(-100.0)) * _ACROSS)
W3 = np.cross(AXIS3, U3)
N3 = np.cross(U3, W3)  # = AXIS3


def cl2_rotation():
    """(v, R v R̃) in e1, e2 coordinates, R = exp(−e12 θ/2) in Cl(2,0), and R as a complex number."""
    rotor = clifford.rotor(CL2.blade("e12"), THETA)
    v = vec(V2, CL2)
    return V2, coords(clifford.sandwich(rotor, v)), clifford.even_cl2_to_complex(rotor)


def cl3_rotor():
    """R = exp(−B θ/2) in Cl(3,0) with B = u∧w."""
    return clifford.rotor(vec(U3) ^ vec(W3), THETA)


def cl3_rotation():
    """(v, R v R̃, frame R e_i R̃ as columns, R as a quaternion); v = u lies in the plane of B."""
    rotor = cl3_rotor()
    return (U3, coords(clifford.sandwich(rotor, vec(U3))), clifford.versor_to_matrix(rotor),
            clifford.even_cl3_to_quaternion(rotor))


def to_world2(xy):
    """e1, e2 coordinates -> the left panel's world points."""
    xy = np.asarray(xy, dtype=float)
    return LEFT + xy[..., 0, None] * E1_WORLD + xy[..., 1, None] * E2_WORLD


def _left():
    v, rv, _ = cl2_rotation()
    normal = np.cross(E1_WORLD, E2_WORLD)
    vw, rvw = to_world2(v) - LEFT, to_world2(rv) - LEFT
    objects = [
        disc(LEFT, normal=normal, radius=1.25, thickness=0.012, material=PLANE),
        arrow(LEFT, LEFT + 1.15 * E1_WORLD, radius=0.014, material="ghost"),
        arrow(LEFT, LEFT + 1.15 * E2_WORLD, radius=0.014, material="ghost"),
        arrow(LEFT, LEFT + vw, radius=0.03, material="curve"),
        arrow(LEFT, LEFT + rvw, radius=0.03, material=IMAGE),
        angle_arc(normal, THETA, radius=0.45, start=vw, center=LEFT),
    ]
    labels = [
        Label(r"$\mathbf{e}_1$", at=LEFT + 1.32 * E1_WORLD, colour="ink", size=0.85),
        Label(r"$\mathbf{e}_2$", at=LEFT + 1.3 * E2_WORLD + 0.12 * E1_WORLD, colour="ink", size=0.85),
        Label(r"$\mathbf{v}$", at=LEFT + 1.18 * vw, colour="vector"),
        Label(r"$R\mathbf{v}\tilde{R}$", at=LEFT + 1.22 * rvw, colour="image"),
        Label(r"$\theta$", at=arc_midpoint(normal, THETA, radius=0.62, start=vw, center=LEFT), colour="angle"),
        Label(r"$\mathrm{Cl}(2)^+\cong\mathbb{C}$,  $i=\mathbf{e}_2\mathbf{e}_1$", at=LEFT - 1.5 * E2_WORLD),
        Label(r"$R=e^{-\mathbf{e}_{12}\theta/2}=e^{i\theta/2}$", at=LEFT - 2.05 * E2_WORLD),
    ]
    return objects, labels


def _right():
    v, rv, frame, _ = cl3_rotation()
    objects = [
        disc(RIGHT, normal=N3, radius=1.05, thickness=0.012, material=PLANE),
        arrow(RIGHT - 0.5 * N3, RIGHT + 1.25 * N3, radius=0.016, material="axis"),
        triad(np.eye(3), origin=FRAME_AT, length=0.75, radius=0.014, style="ghost"),
        triad(frame, origin=FRAME_AT, length=0.75, radius=0.024),
        arrow(RIGHT, RIGHT + v, radius=0.03, material="curve"),
        arrow(RIGHT, RIGHT + rv, radius=0.03, material=IMAGE),
        angle_arc(N3, THETA, radius=0.8, start=v, center=RIGHT),
    ]
    labels = [
        Label(r"$\mathbf{n}$", at=RIGHT + 1.42 * N3, colour="axis"),
        Label(r"$B=I\mathbf{n}$", at=RIGHT + 0.75 * unit(0.6 * v - rv), colour="ink", size=0.85),
        Label(r"$\mathbf{v}$", at=RIGHT + 1.17 * v, colour="vector"),
        Label(r"$R\mathbf{v}\tilde{R}$", at=RIGHT + 1.25 * rv, colour="image"),
        Label(r"$\theta$", at=arc_midpoint(N3, THETA, radius=0.95, start=v, center=RIGHT), colour="angle"),
        *[Label(rf"$\mathbf{{e}}_{k + 1}'$", at=FRAME_AT + 0.98 * frame[:, k], colour="TNB"[k]) for k in range(3)],
        Label(r"$\mathbf{e}_i'=R\,\mathbf{e}_i\tilde{R}$", at=FRAME_AT + (0.0, 0.0, -0.95), colour="ink"),
        Label(r"$\mathrm{Cl}(3)^+\cong\mathbb{H}$", at=(RIGHT + FRAME_AT) / 2 - 1.5 * E2_WORLD),
        Label(r"$i=\mathbf{e}_3\mathbf{e}_2,\ j=\mathbf{e}_1\mathbf{e}_3,\ k=\mathbf{e}_2\mathbf{e}_1$",
              at=(RIGHT + FRAME_AT) / 2 - 2.05 * E2_WORLD),
    ]
    return objects, labels


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0187 estimated) and not at 16
# (0.0211): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part4/clifford_subalgebras", title="Even subalgebras: ℂ inside Cl(2), ℍ inside Cl(3)",
        samples={"draft": 25})
def clifford_subalgebras():
    left_objects, left_labels = _left()
    right_objects, right_labels = _right()
    return Stage(objects=left_objects + right_objects, labels=left_labels + right_labels,
                 camera=Camera.looking_at(target=(0, 0, -0.2), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION),
                 caption=f"θ = {np.degrees(THETA):.0f}°: R = exp(−Bθ/2) is q = (cos θ/2, n sin θ/2), and R v R̃ = q v q̄")
