"""Animation: the mirrors' angle α sweeps 15° → 85° → 15°, and the double reflection turns x by 2α.

x ↦ −m x m ↦ (nm) x (mn): the rotor nm = cos α − B̂ sin α turns x by 2α about the mirrors' line
(`two_reflections`, the still, derives it).  As the second mirror swings, the image (nm) x (mn) swings
twice as fast.  Every frame has the same shapes with the same vertex counts (fixed-count arcs), and
one camera fitted to every α.
"""

import numpy as np

from pipeline.scene import Camera, Label, Stage, arrow, curve_tube, figure, motion_frame, steady_arc

from ._common import IMAGE, MIDWAY, MIRROR_M, MIRROR_N
from .two_reflections import (
    FIRST_PLANE,
    MIRROR_HEIGHT,
    MIRROR_WIDTH,
    NORMAL_AT,
    NORMAL_Z,
    X_ANGLE,
    X,
    Z,
    horizontal,
    images,
    mirror,
    mirrors,
)

FRAMES = 120
ALPHA_MIN, ALPHA_MAX = np.radians(15.0), np.radians(85.0)


def alpha_of(t: float) -> float:
    """α(t) = α_min + (α_max − α_min)(1 − cos 2πt)/2: out and back, smooth at the loop's seam."""
    return ALPHA_MIN + (ALPHA_MAX - ALPHA_MIN) * (1 - np.cos(2 * np.pi * float(t))) / 2


def arc(axis, angle, *, radius, start, tube_radius):
    """A fixed-vertex-count angle arc about `axis` (pipeline.geometry.motion.steady_arc)."""

    return steady_arc(axis, angle, radius=radius, start=start, center=(0.0, 0.0, 0.0), pitch=0.0,
                      tube_radius=tube_radius)


def scene(alpha):
    """(objects, labels) at mirror angle α: both mirrors, their normals, x, −m x m and (nm) x (mn)."""
    m, n = mirrors(alpha)
    once, twice, _ = images(alpha)
    back_m, back_n = -horizontal(FIRST_PLANE), -horizontal(FIRST_PLANE + alpha)
    foot_m, foot_n = NORMAL_AT * back_m + NORMAL_Z * Z, NORMAL_AT * back_n + NORMAL_Z * Z
    tag = MIRROR_WIDTH / 2 + 0.15
    objects = [
        mirror(FIRST_PLANE, MIRROR_M),
        mirror(FIRST_PLANE + alpha, MIRROR_N),
        arrow(foot_m, foot_m + 0.5 * m, radius=0.018, material="axis"),
        arrow(foot_n, foot_n + 0.5 * n, radius=0.018, material="axis"),
        *arc(Z, alpha, radius=0.45, start=back_m, tube_radius=0.01),
        arrow((0, 0, 0), X, radius=0.028, material="curve"),
        arrow((0, 0, 0), once, radius=0.028, material=MIDWAY),
        curve_tube(np.array([X, once]), radius=0.007, material="ghost"),
        arrow((0, 0, 0), twice, radius=0.03, material=IMAGE),
        # twice = once when the second mirror passes through −m x m (α = 35°): a 1 mm rise keeps the
        # chord a tube (the same mesh in every frame) there too
        curve_tube(np.array([once, twice + 1e-3 * Z]), radius=0.007, material="ghost"),
        *arc(Z, 2 * alpha, radius=0.55, start=X, tube_radius=0.012),
    ]
    mid = horizontal(FIRST_PLANE + np.pi + alpha / 2)
    labels = [
        Label(r"$\mathbf{m}$", at=foot_m + 0.66 * m, colour="axis"),
        Label(r"$\mathbf{n}$", at=foot_n + 0.66 * n, colour="axis"),
        Label(r"$\alpha$", at=0.3 * mid, colour="angle", size=0.9),
        Label(r"$\mathbf{x}$", at=1.15 * X, colour="vector"),
        Label("⊥ m", at=tag * back_m + 0.5 * MIRROR_HEIGHT * Z, colour="mirror", size=0.8),
        Label("⊥ n", at=tag * back_n + 0.5 * MIRROR_HEIGHT * Z, colour="mirror", size=0.8),
        Label(r"$-\mathbf{m}\mathbf{x}\mathbf{m}$", at=1.2 * once, colour="midway", size=0.9),
        Label(r"$(\mathbf{nm})\,\mathbf{x}\,(\mathbf{mn})$", at=1.22 * twice, colour="image", size=0.9),
        Label(r"$2\alpha$", at=0.72 * horizontal((X_ANGLE + FIRST_PLANE) / 2), colour="angle", size=0.9),
    ]
    return objects, labels


def turned_by(alpha) -> float:
    """The angle from x to (nm) x (mn), measured in the xy plane (right-handed about +z), in (−π, π]."""
    _, twice, _ = images(alpha)
    return float(np.arctan2(np.cross(X, twice) @ Z, X @ twice))


def _camera():
    view = Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=60)
    pts = np.concatenate([Stage(objects=o, labels=lab, camera=view).fit_points()
                          for o, lab in (scene(a) for a in np.linspace(ALPHA_MIN, ALPHA_MAX, 8))])
    return Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=60, frame=pts)


CAMERA = _camera()


STILLS = (0.5,)  # the still: α = 85°


@figure("part4/two_reflections_motion", title="Two reflections: as the mirrors open by α, x turns by 2α",
        steps=1, frames=FRAMES, fps=30)
def two_reflections_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    alpha = alpha_of(t)
    objects, labels = scene(alpha)
    deg = np.degrees(alpha)
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"α = {deg:.0f}°: (nm) x (mn) is x turned by 2α = {2 * deg:.0f}° about the mirrors' line")
