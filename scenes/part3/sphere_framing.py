"""The sphere framed by its geodesic reference frame, and the frame's quaternion map.

Left: the unit sphere with the frame [e₁, e₂, N] (red, green, blue; N the outward normal) at
points of three latitudes: each frame is the smallest rotation taking ẑ to N.  Right: the
quaternions q = (cos θ/2, −sin θ/2 sin φ, sin θ/2 cos φ, 0) of those frames in the ball of
vector parts: q₃ ≡ 0, so the map fills the unit disc of the (q₁, q₂) plane, latitude θ going
to the circle of radius sin θ/2.  The north pole goes to the centre q = 1; the whole rim
(q₀ = 0) is the south pole, where the frame is singular (it depends on the direction φ from
which the pole is approached).
"""

import numpy as np

from pipeline.algebra import surface_frames
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    disc,
    figure,
    great_circle,
    marker,
    palette,
    shell,
    sphere,
    sphere_curve,
    triad,
)

from ._common import ball_points

GRID = surface_frames.sphere_geodesic_reference(n_theta=13, n_phi=17)  # theta step 15°, phi step 22.5°
LATITUDES = (3, 6, 9)  # theta = 45°, 90°, 135°
EVERY_PHI = 2  # frames every 45° of azimuth
SPHERE_AT = np.array([-1.55, 0.0, 0.0])
DISC_AT = np.array([1.45, 0.0, 0.0])
DISC = 1.2  # drawn radius of the unit ball / disc
SURFACE = palette.Material("plastic", palette.srgb_to_linear("#cfcdc6"), roughness=0.5)


def latitude_image(i):
    """The quaternion map of latitude theta_i over the full phi grid: (n_phi, 4)."""
    return GRID.q[i]


@figure("part3/sphere_framing", title="Framing the sphere: geodesic reference frames and their quaternion map")
def sphere_framing():
    th = GRID.u
    objects = [sphere(SPHERE_AT, 1.0, material=SURFACE)]
    dense = np.linspace(0.0, 2 * np.pi, 181)[:-1]
    for i in LATITUDES:
        ring = np.stack([np.sin(th[i]) * np.cos(dense), np.sin(th[i]) * np.sin(dense),
                         np.full_like(dense, np.cos(th[i]))], axis=1)
        objects.append(sphere_curve(SPHERE_AT + ring, radius=1.0, center=SPHERE_AT, tube_radius=0.014,
                                    closed=True, material="geodesic"))
        for j in range(0, len(GRID.v) - 1, EVERY_PHI):
            p = SPHERE_AT + GRID.points[i, j]
            objects.append(triad(GRID.frames[i, j], origin=p, length=0.3, radius=0.013))
            objects.append(marker(ball_points(GRID.q[i, j:j + 1], DISC_AT, DISC)[0], radius=0.035,
                                  material="geodesic"))
        objects.append(great_circle((0, 0, 1), radius=DISC * np.sin(th[i] / 2), center=DISC_AT, tube_radius=0.012,
                                    material="geodesic"))
    objects += [
        marker(SPHERE_AT + (0, 0, 1.0), radius=0.05, material="north"),
        marker(SPHERE_AT + (0, 0, -1.0), radius=0.05, material="angle"),
        disc(DISC_AT, normal=(0, 0, 1), radius=DISC, thickness=0.01, material="ghost"),
        great_circle((0, 0, 1), radius=DISC, center=DISC_AT, tube_radius=0.022, material="angle"),
        shell(DISC_AT, DISC),
        marker(DISC_AT, radius=0.05, material="north"),
    ]
    labels = [
        Label("north pole", at=SPHERE_AT + (0.0, 0.0, 1.3), colour="north", size=0.85),
        Label(r"$q = 1$", at=DISC_AT + (0.0, 0.0, 0.2), colour="north", size=0.85),
        Label(r"rim $q_0 = 0$: the south pole", at=DISC_AT + (0.0, -DISC, -0.32), colour="angle", size=0.85),
        Label(r"$q_1$", at=DISC_AT + (1.15 * DISC, 0.0, 0.0), colour="curve", size=0.75),
        Label(r"$q_2$", at=DISC_AT + (0.0, 1.15 * DISC, 0.0), colour="curve", size=0.75),
        Label("south pole", at=SPHERE_AT + (0.0, 0.0, -1.45), colour="angle", size=0.85),
    ]
    f = GRID.frames[6, 12]  # the frame facing the camera (theta = 90°, phi = 270°)
    p = SPHERE_AT + GRID.points[6, 12]
    for col, (name, ink) in enumerate(((r"$\mathbf{e}_1$", "T"), (r"$\mathbf{e}_2$", "N"), (r"$\mathbf{N}$", "B"))):
        labels.append(Label(name, at=p + 0.45 * f[:, col], colour=ink, size=0.8))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=32),
                 caption="q = normalize(1 + ẑ·N, ẑ × N):  q₃ ≡ 0, latitude θ ↦ circle of radius sin θ/2")
