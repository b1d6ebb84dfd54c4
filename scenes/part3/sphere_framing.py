"""The sphere framed by its geodesic reference frame, and the frame's quaternion map.

Left: the unit sphere with the frame [e₁, e₂, N] (red, green, blue; N the outward normal) at
points of three latitudes: each frame is the smallest rotation taking ẑ to N.  Right: the
quaternions q = (cos θ/2, −sin θ/2 sin φ, sin θ/2 cos φ, 0) of those frames in the ball of
vector parts: q₃ ≡ 0, so the map fills the unit disc of the (q₁, q₂) plane, latitude θ going
to the circle of radius sin θ/2.  The north pole goes to the centre q = 1; the whole rim
(q₀ = 0) is the south pole, where the frame is singular (it depends on the direction φ from
which the pole is approached): the frames on the ring 15° from the south pole spin twice about
N as φ goes once round.  Seen from a little below the equator (no floor), so that the south pole
and the frames round it are in view.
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
LATITUDES = (3, 7, 11)  # theta = 45°, 105°, 165°: the last ring close round the singular south pole
EVERY_PHI = 2  # frames every 45° of azimuth
SPHERE_AT = np.array([-1.55, 0.0, 0.0])
DISC_AT = np.array([1.45, 0.0, 0.0])
DISC = 1.2  # drawn radius of the unit ball / disc
AZIMUTH, ELEVATION = -90.0, -22.0
VIEW = np.array([np.cos(np.radians(ELEVATION)) * np.cos(np.radians(AZIMUTH)),
                 np.cos(np.radians(ELEVATION)) * np.sin(np.radians(AZIMUTH)), np.sin(np.radians(ELEVATION))])
MIN_FACE_ON = 0.45  # a triad is drawn only where each arm projects to at least this share of its length


def face_on(frame) -> float:
    """The smallest projected share sqrt(1 − (d·arm)²) of a frame's three arms, d the view direction."""
    return float(np.sqrt(1.0 - (VIEW @ frame) ** 2).min())


SURFACE = palette.Material("plastic", palette.srgb_to_linear("#cfcdc6"), roughness=0.5)


def latitude_image(i):
    """The quaternion map of latitude theta_i over the full phi grid: (n_phi, 4)."""
    return GRID.q[i]


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0135 estimated;
# 0.0111 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part3/sphere_framing", title="Framing the sphere: geodesic reference frames and their quaternion map",
        samples={"final": 8})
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
            if face_on(GRID.frames[i, j]) >= MIN_FACE_ON and (GRID.points[i, j] @ VIEW) > -0.2:
                objects.append(triad(GRID.frames[i, j], origin=p, length=0.3, radius=0.013))
            objects.append(marker(ball_points(GRID.q[i, j:j + 1], DISC_AT, DISC)[0], radius=0.035,
                                  material="geodesic"))
        objects.append(great_circle((0, 0, 1), radius=DISC * np.sin(th[i] / 2), center=DISC_AT, tube_radius=0.012,
                                    material="geodesic"))
    objects += [
        marker(SPHERE_AT + (0, 0, -1.0), radius=0.05, material="angle"),
        disc(DISC_AT, normal=(0, 0, 1), radius=DISC, thickness=0.01, material="ghost"),
        great_circle((0, 0, 1), radius=DISC, center=DISC_AT, tube_radius=0.022, material="angle"),
        shell(DISC_AT, DISC),
        marker(DISC_AT, radius=0.05, material="north"),
    ]
    labels = [
        Label(r"$q = 1$: the north pole", at=DISC_AT, colour="north", size=0.85, offset=(0.0, 1.6)),
        Label(r"rim $q_0 = 0$: the south pole", at=DISC_AT + (0.0, -DISC, 0.0), colour="angle", size=0.85,
              offset=(0.0, -2.2)),
        Label(r"$q_1$", at=DISC_AT + (1.15 * DISC, 0.0, 0.0), colour="curve", size=0.75),
        Label(r"$q_2$", at=DISC_AT + (0.0, 1.15 * DISC, 0.0), colour="curve", size=0.75),
        Label("south pole", at=SPHERE_AT + (0.0, 0.0, -1.45), colour="angle", size=0.85),
    ]
    j = max((j for j in range(0, len(GRID.v) - 1, EVERY_PHI) if (GRID.points[7, j] @ VIEW) > 0),
            key=lambda j: face_on(GRID.frames[7, j]))  # the most face-on drawn frame at theta = 105°
    f = GRID.frames[7, j]
    p = SPHERE_AT + GRID.points[7, j]
    for col, (name, ink) in enumerate(((r"$\mathbf{e}_1$", "T"), (r"$\mathbf{e}_2$", "N"), (r"$\mathbf{N}$", "B"))):
        labels.append(Label(name, at=p + 0.45 * f[:, col], colour=ink, size=0.8))
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION), floor=False,
                 caption="q = normalize(1 + ẑ·N, ẑ × N):  q₃ ≡ 0, latitude θ ↦ circle of radius sin θ/2")
