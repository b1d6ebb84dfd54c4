"""Surface frame optimization: on a sphere cap, the frames with N fixed to the normal leave one
free angle per point; the least-energy choice against the geodesic reference.

Left: a cap of the unit sphere (polar radius 46° round a centre 57° from ẑ), drawn turned to
face the camera, with the tangents e₁ (red) and e₂ (green) of the frames [e₁, e₂, N] at a 5 x 5
subgrid (N is the normal, towards the viewer, and not drawn).  Right:
the quaternion map q: cap -> S³ of the same frames in the ball of vector parts.  Step 1: the
geodesic reference q_ref = normalize(1 + ẑ·N, ẑ × N); its map lies flat in the q₃ = 0 plane.
Step 2: the twist field θ about N minimising the Dirichlet energy E = ∫ |∇q|² dA
(pipeline.algebra.surface_optimization: cotangent energy on the grid, scipy trust-ncg),
q = q_ref e^{θk/2}; the reference e₁ stay as grey arrows (the angle between is θ), and the
reference map's rim as an orange loop: the optimal map bends out of the plane and is smaller.
"""

import functools

import numpy as np

from pipeline.algebra import surface_optimization as so
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    arrow,
    curve_tube,
    figure,
    grid_surface,
    marker,
    palette,
    quaternion,
)

from ._common import ball_points, ball_shell

STEPS = 2
CENTRE = np.array([np.sin(1.0), 0.0, np.cos(1.0)])  # 57° from ẑ: the reference is far from optimal
HALF_ANGLE = 0.8
GRID = 17
EVERY = 4  # triads every 4th grid point: a 5 x 5 subgrid
CAP_AT = np.array([-1.7, 0.0, -0.3])
CAP_SCALE = 1.7
BALL_AT = np.array([1.85, 0.0, 0.0])
BALL = 1.6
FACING = np.array([0.0, -np.cos(np.radians(35)), np.sin(np.radians(35))])  # cap centre -> towards the camera
SURFACE = palette.Material("plastic", palette.srgb_to_linear("#cfcdc6"), roughness=0.5)


@functools.cache
def solved():
    """The optimum (so.OptimalSurfaceFraming) on the GRID x GRID cap."""
    return so.optimize_surface_framing(so.sphere_cap(CENTRE, HALF_ANGLE, GRID))


def display_rotation() -> np.ndarray:
    """The rigid turn (3, 3) that shows the cap's centre facing the camera (frames turn with it)."""
    c, d = CENTRE, FACING
    q = quaternion.normalize(np.concatenate([[1.0 + c @ d], np.cross(c, d)]))
    return quaternion.to_matrix(q)


def camera() -> Camera:
    """One view for both steps: fitted to the cap, the ball and the heading."""
    box = BALL_AT + BALL * np.concatenate([np.eye(3), -np.eye(3)]) * 1.15
    heading = CAP_AT + (0.0, 0.0, 2.4)
    return Camera.looking_at(target=(0.0, 0.0, 0.0), azimuth=-90, elevation=28,
                             frame=np.vstack([cap_points().reshape(-1, 3), box, heading]))


def shown(step):
    """(q (GRID, GRID, 4), frames (GRID, GRID, 3, 3)) of the step's framing, in S³ / SO(3)."""
    o = solved()
    if step == 0:
        return o.patch.q_ref, quaternion.to_matrix(o.patch.q_ref)
    return o.q, o.frames


def cap_points() -> np.ndarray:
    """The cap as drawn: CAP_AT + CAP_SCALE * M p, (GRID, GRID, 3)."""
    return CAP_AT + CAP_SCALE * solved().patch.points @ display_rotation().T


def map_points(q) -> np.ndarray:
    """The quaternion map in the ball (vector parts), (..., 3)."""
    return ball_points(q.reshape(-1, 4), BALL_AT, BALL).reshape(q.shape[:-1] + (3,))


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0196 estimated) and not at 16
# (0.0213): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part3/surface_optimization", title="Framing a surface patch: the least-energy frames", steps=STEPS,
        samples={"draft": 25})
def surface_optimization(step):
    o = solved()
    q, fr = shown(step)
    M = display_rotation()
    pts = cap_points()
    look = "geodesic" if step == 0 else "optimal"
    objects = [grid_surface(pts, material=SURFACE, name="cap")]
    sub = range(0, GRID, EVERY)
    ref = quaternion.to_matrix(o.patch.q_ref)
    for i in sub:
        for j in sub:
            f = M @ fr[i, j]
            base = pts[i, j] + 0.012 * f[:, 2]
            if step == 1:  # the reference e1 under the optimal one: the twist theta between them
                objects.append(arrow(base, base + 0.34 * (M @ ref[i, j])[:, 0], radius=0.011, material="ghost",
                                     name="reference e1"))
            objects.append(arrow(base, base + 0.34 * f[:, 0], radius=0.014, material="T", name="e1"))
            objects.append(arrow(base, base + 0.2 * f[:, 1], radius=0.011, material="N", name="e2"))
            objects.append(marker(map_points(q[i, j]), radius=0.024, material="marker"))
    for axis in np.eye(3):
        objects.append(arrow(BALL_AT, BALL_AT + 1.08 * BALL * axis, radius=0.007, material="curve"))
    objects += [ball_shell(BALL_AT, BALL),
                grid_surface(map_points(q), material=look, name="map")]
    if step == 1:  # the reference map's rim, for comparison
        rim = np.concatenate([o.patch.q_ref[:, 0], o.patch.q_ref[-1, 1:], o.patch.q_ref[-2::-1, -1],
                              o.patch.q_ref[0, -2:0:-1]])
        objects.append(curve_tube(map_points(rim), radius=0.01, closed=True, material="geodesic",
                                  name="reference map"))
    c = GRID // 2
    f = M @ fr[c, c]
    p = pts[c, c]
    labels = [Label(r"$\mathbf{e}_1$", at=p + 0.45 * f[:, 0], colour="T", size=0.75),
              Label(r"$\mathbf{e}_2$", at=p + 0.3 * f[:, 1], colour="N", size=0.75)]
    labels += [
        Label("geodesic reference" if step == 0 else "least energy", at=CAP_AT + (0.0, 0.0, 2.4),
              colour=look, size=0.95),
        Label(r"$q_1$", at=BALL_AT + (1.14 * BALL, 0.0, 0.0), colour="curve", size=0.75),
        Label(r"$q_2$", at=BALL_AT + (0.0, 1.14 * BALL, 0.0), colour="curve", size=0.75),
        Label(r"$q_3$", at=BALL_AT + (0.0, 0.0, 1.14 * BALL), colour="curve", size=0.75),
        Label(r"$q = 1$", at=BALL_AT, colour="ink", size=0.7, offset=(0.0, -0.9)),
    ]
    E = o.reference_energy if step == 0 else o.energy
    if step == 0:
        caption = f"q_ref = normalize(1 + ẑ·N, ẑ × N): flat map (q₃ = 0), E = ∫|∇q|² dA = {E:.3f}"
    else:
        caption = (f"q = q_ref e^(θk/2), θ of least E: E = {E:.3f}  (reference {o.reference_energy:.3f});"
                   f" twist range {np.degrees(np.ptp(o.theta)):.0f}°")
    return Stage(objects=objects, labels=labels, camera=camera(), caption=caption)
