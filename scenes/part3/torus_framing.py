"""The torus framed by its coordinate frame, and the frame's quaternion map: a torus in S³.

Left: the torus ((R + r cos v) cos u, (R + r cos v) sin u, r sin v) with the frame
[e₁, e₂, N] = [x_u/|x_u|, x_v/|x_v|, outward normal] (red, green, blue) at grid points, one
u-circle (gold) and one v-circle (magenta) drawn.  Right: the quaternions
q(u, v) = e^{uk/2} e^{−vj/2} ½(1, 1, 1, 1) of all these frames, u and v each once round twice
(one turn takes q to −q, the same frame).  They fill the Clifford torus |z₁| = |z₂| = 1/√2 of
S³, shown by stereographic projection from the point p = (1, 0, −1, 0)/√2 farthest from it
(a round torus with radii √2 and 1), coloured by hemisphere; z₁ = (q₀ − q₂ + i(q₁ + q₃))/√2,
z₂ = (q₀ + q₂ + i(q₁ − q₃))/√2 (surface_frames.clifford_coordinates).  The projection magnifies
the part near -POLE and shrinks the part near POLE: the cool q₀ < 0 half comes out as the smaller
inner part, as a label says.  The two coordinate circles
become the torus's slanted Villarceau circles: great circles of S³.
"""

import numpy as np

from pipeline.algebra import projections, quaternion, surface_frames
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, grid_surface, palette, triad

from ._common import hemisphere_colours

R_MAJOR, R_MINOR = 1.0, 0.4
SURFACE = surface_frames.torus_coordinate_frames(R_MAJOR, R_MINOR, n_u=145, n_v=73)  # u, v in [0, 2π]
MAP = surface_frames.torus_coordinate_frames(R_MAJOR, R_MINOR, n_u=289, n_v=73, full=True)  # u in [0, 4π]
POLE = np.array([1.0, 0.0, -1.0, 0.0]) / np.sqrt(2.0)  # z1 = 1, z2 = 0: on a core circle, off the torus
# Display turn of the projected space: its torus axis (x) upright, like the torus on the left.
UPRIGHT = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
TORUS_AT = np.array([-1.75, 0.0, 0.0])
MAP_AT = np.array([1.65, 0.0, 0.0])
MAP_SCALE = 0.58
QUARTERS = np.pi / 2 * np.arange(4)  # the drawn u-circles (v = const) and v-circles (u = const)
TRIAD_EVERY = 18  # grid steps between triads (45° in u, 90° in v)
TORUS_LOOK = palette.Material("plastic", palette.srgb_to_linear("#b3b0a8"), roughness=0.5)
MAP_LOOK = palette.Material("plastic", palette.NORTH, roughness=0.35)


def project(q) -> np.ndarray:
    """Stereographic projection of S³ from POLE (q -> stereographic(-POLE⁻¹ q), an isometry of S³
    taking POLE to -1 first), turned upright, scaled and placed: (..., 3)."""
    moved = quaternion.multiply(-quaternion.conjugate(POLE), q)
    return MAP_AT + MAP_SCALE * projections.stereographic(moved) @ UPRIGHT.T


def _index(grid, value):
    return int(np.argmin(np.abs(grid - value)))


def u_circle(v):
    """q along the u-circle at this v, u over [0, 4π): a closed loop in S³ (m, 4)."""
    return MAP.q[:-1, _index(MAP.v, v)]


def v_circle(u):
    """q along the v-circle at this u, v over [0, 4π) (q(u, v + 2π) = −q(u, v)): (m, 4)."""
    half = MAP.q[_index(MAP.u, u), :-1]
    return np.concatenate([half, -half])


# Sample budget: at 16 spp its noisiest still scored mean FLIP 0.0326 at ci, above the bar of 0.02
# (bench/bench_clean.py; README, Time to a clean slide).
@figure("part3/torus_framing", title="Framing the torus: coordinate frames and their quaternion map in S³",
        samples={"draft": 64, "final": 36})
def torus_framing():
    pts = TORUS_AT + SURFACE.points
    objects = [grid_surface(pts[:-1, :-1], material=TORUS_LOOK, wrap_u=True, wrap_v=True)]
    for i in range(0, len(SURFACE.u) - 1, TRIAD_EVERY):
        for j in range(0, len(SURFACE.v) - 1, TRIAD_EVERY):
            objects.append(triad(SURFACE.frames[i, j], origin=pts[i, j], length=0.3, radius=0.014))
    lift = 1.0 + 0.012 / R_MINOR  # lines just above the surface
    core = TORUS_AT + np.stack([R_MAJOR * np.cos(SURFACE.u), R_MAJOR * np.sin(SURFACE.u), 0 * SURFACE.u], axis=1)
    ucircs = [core[:-1] + lift * (pts[:-1, _index(SURFACE.v, v)] - core[:-1]) for v in QUARTERS]
    vcircs = [core[i] + lift * (pts[i, :-1] - core[i]) for i in (_index(SURFACE.u, u) for u in QUARTERS)]
    objects += [curve_tube(c, radius=0.014, closed=True, material="axis") for c in ucircs]
    objects += [curve_tube(c, radius=0.014, closed=True, material="angle") for c in vcircs]
    image = project(MAP.q[:-1, :-1])
    objects.append(grid_surface(image, material=MAP_LOOK, colours=hemisphere_colours(MAP.q[:-1, :-1].reshape(-1, 4)),
                                wrap_u=True, wrap_v=True))
    objects += [curve_tube(project(u_circle(v)), radius=0.022, closed=True, material="axis") for v in QUARTERS]
    objects += [curve_tube(project(v_circle(u)), radius=0.022, closed=True, material="angle") for u in QUARTERS]
    ucirc, vcirc = ucircs[1], vcircs[3]
    labels = [
        Label(r"$u$", at=ucirc[40] + (0.0, 0.0, 0.2), colour="axis", size=0.9, offset=(0.0, 1.0)),
        Label(r"$v$", at=vcirc[9] + (0.0, -0.15, 0.15), colour="angle", size=0.9, offset=(-1.3, 0.0)),
        Label(r"the torus in $\mathbb{R}^3$", at=TORUS_AT + (0.0, -1.35, -0.75), colour="curve", size=0.85),
        Label(r"its frames $q(u, v)$ in $S^3$", at=MAP_AT + (0.0, -1.35, -0.75), colour="curve", size=0.85),
        Label(r"(stereographic: $q_0 < 0$ drawn small)", at=MAP_AT + (0.0, 0.0, 1.2),
              colour="grey", size=0.65),  # above the S³ torus: below its name there is no room at ci
    ]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=35),
                 caption="Clifford torus |z₁| = |z₂|, z₁,₂ = (q₀ ∓ q₂ + i(q₁ ± q₃))/√2; warm q₀ ≥ 0")
