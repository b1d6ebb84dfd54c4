"""A tesseract turned in 4D by x ↦ p x q̄ and seen in 3D by a perspective projection from 4D.

The 16 vertices (±1, ±1, ±1, ±1) are quaternions; the 32 edges join vertices that differ in one
coordinate and are coloured by that coordinate's direction in 4D: 1 (x₀) purple, i red, j green,
k blue (the frame colours of i, j, k).  Each step applies the double rotation by α in the (1, i) plane
and β in the (j, k) plane, as the pair (p, q) = double_rotation_4d(α, β), so x ↦ p x q̄.

Projection: central projection from the point (D, 0, 0, 0) of the real axis onto 3-space,
x ↦ K x⃗ / (D − x₀) with D = 3.5 > |x| = 2, K = 2.5 (so the unrotated x₀ = 1 cube has half-width 1 and
the x₀ = −1 cube sits inside it).  Straight edges stay straight under a central projection, so each
edge is one straight tube; nearer-in-x₀ parts are drawn larger (tube and marker radii scale by K/(D − x₀)).
"""

import itertools

import numpy as np

from pipeline.algebra import rotation4d
from pipeline.palette import Material, srgb_to_linear
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, marker

STEPS = 6
ANGLES = np.radians(np.linspace(0.0, 90.0, STEPS))  # α per step
BETA_RATIO = 0.5  # β = α / 2
D, K = 3.5, 2.5
EDGE_MATERIALS = (Material("plastic", srgb_to_linear("#8e44ad")), "T", "N", "B")  # along 1, i, j, k
LEGEND = (("along 1", "#6c3483"), ("along i", "#a8200f"), ("along j", "#1d7a45"), ("along k", "#1f4f9e"))
VIEW_AZIMUTH, VIEW_ELEVATION = -65.0, 20.0
# The colour legend stands to the right of the tesseract, as the camera sees it.
LEGEND_AT = 3.0 * np.array([-np.sin(np.radians(VIEW_AZIMUTH)), np.cos(np.radians(VIEW_AZIMUTH)), 0.0]) + [0, 0, 0.6]


def tesseract():
    """(16, 4) vertices and (32, 3) edges as (start index, end index, 4D direction 0..3)."""
    verts = np.array(list(itertools.product((-1.0, 1.0), repeat=4)))
    edges = []
    for a, b in itertools.combinations(range(16), 2):
        diff = np.flatnonzero(verts[a] != verts[b])
        if len(diff) == 1:
            edges.append((a, b, int(diff[0])))
    return verts, np.array(edges)


def rotation(step):
    """The unit quaternion pair (p, q) of this step."""
    alpha = ANGLES[step]
    return rotation4d.double_rotation_4d(alpha, BETA_RATIO * alpha)


def rotated(step):
    """(16, 4) vertices after x ↦ p x q̄."""
    p, q = rotation(step)
    return rotation4d.rotate_4d(p, q, tesseract()[0])


def project(x):
    """4D points (..., 4) -> 3D: K x⃗ / (D − x₀); also the scale K / (D − x₀)."""
    x = np.asarray(x, dtype=float)
    scale = K / (D - x[..., 0])
    return x[..., 1:] * scale[..., None], scale


def shapes(step):
    x4 = rotated(step)
    _, edges = tesseract()
    pts, scale = project(x4)
    objects = []
    for a, b, k in edges:
        mid_scale = float(project((x4[a] + x4[b]) / 2)[1])
        objects.append(curve_tube(np.array([pts[a], pts[b]]), radius=0.022 * mid_scale,
                                  material=EDGE_MATERIALS[k], sides=16))
    objects += [marker(p, radius=0.045 * s) for p, s in zip(pts, scale, strict=True)]
    return objects


def legend():
    return [Label(text, at=LEGEND_AT - (0.0, 0.0, 0.4 * i), colour=colour, size=0.8)
            for i, (text, colour) in enumerate(LEGEND)]


def camera():
    """One camera for every step, fitted to the projected vertices of all steps and the legend."""
    pts = np.concatenate([project(rotated(k))[0] for k in range(STEPS)])
    view = Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION)
    whole = Stage(objects=[marker(p, radius=0.1) for p in pts], labels=legend(), camera=view).fit_points()
    return Camera.looking_at(target=(0, 0, 0), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION, frame=whole)


@figure("part4/rotation_4d", title="A tesseract turned in 4D by x ↦ p x q̄, seen in perspective", steps=STEPS)
def rotation_4d(step):
    alpha = np.degrees(ANGLES[step])
    return Stage(objects=shapes(step), labels=legend(), camera=camera(),
                 caption=f"α = {alpha:.0f}° in the (1, i) plane, β = {BETA_RATIO * alpha:.0f}° in (j, k);"
                         " seen as 2.5 x⃗/(3.5 − x₀)")
