"""The Hopf fibration: the fibres of h(q) = R(q) x̂, stereographically projected from −1.

The fibre over a point p of S² is the great circle of all frames whose tangent is p, q_p (cos α/2, sin α/2 x̂);
stereographic projection x = q/(1 + q0) turns great circles into circles.  Any two fibres link once; the
fibres over a circle of latitude about x̂ fill a torus, and the tori over different latitudes nest.  Each
fibre has its base point's colour on the small S²: one hue per latitude (so each torus has its own hue),
the shade varying with longitude.  Step 1 spans one fibre by a translucent disc: the other fibre passes
through it once, which is what linking once means.

Drawn turned so the tori's common axis (the x axis) is vertical, with −x̂ up: world = M · (projected point),
and the base S² turned the same way.
"""

import colorsys

import numpy as np

from pipeline.algebra import hopf, projections
from pipeline.geometry.surfaces import torus
from pipeline.scene import Camera, Label, Stage, curve_tube, disc, figure, marker, palette, sphere, sphere_curve

from ._ball import sphere_points, steady_camera

M = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])  # x̂ -> −ẑ, ŷ -> x̂, ẑ -> −ŷ (a rotation)
SAMPLES = 240
LATITUDES = (-1.05, -0.5, 0.08)  # latitudes about x̂ of the base circles (radians)
COUNTS = (6, 8, 12)
# Step 1's two base points: on the outermost latitude (so their fibres are as large as the view allows),
# 120° apart in longitude on the side of the drawn S² that faces the camera.
PAIR_LONGITUDES = np.radians([10.0, 130.0])
HALF_OUTER = True  # step 3 draws half of the outer torus's fibres, so the inner tori show
BASE_AT = np.array([3.9, 0.0, 0.9])  # the small S² of base points
BASE_R = 0.75
STEPS = 3
BASE_MAT = palette.Material("plastic", palette.srgb_to_linear("#ece9e2"), roughness=0.5)


HUES = (0.6, 0.36, 0.04)  # one hue family per latitude (blue inner, green middle, red outer torus)
PAIR_HUES = (0.13, 0.78)  # step 1: gold and violet


def colour_of(p, hue):
    """Linear RGB of a base point p (3,) on S² in the hue family `hue`: lightness from its longitude about x̂,
    so the fibres of one torus share a hue and neighbours still differ."""
    p = np.asarray(p, float) / np.linalg.norm(p)
    lon = np.arctan2(p[2], p[1]) % (2 * np.pi)
    r, g, b = colorsys.hls_to_rgb(hue, 0.32 + 0.3 * (0.5 + 0.5 * np.cos(lon)), 0.8)
    return tuple(palette.srgb_decode(c) for c in (r, g, b))


def pair_points():
    """Step 1's two base points (2, 3)."""
    lat = LATITUDES[-1]
    return np.column_stack([np.full(2, np.sin(lat)), np.cos(lat) * np.cos(PAIR_LONGITUDES),
                            np.cos(lat) * np.sin(PAIR_LONGITUDES)])


def circle_of(x):
    """Centre (3,), unit normal (3,) and radius of a planar circle sampled (unevenly, as a projected fibre
    is) at x (n, 3): the plane by SVD, then the least-squares circle |p|² = 2 c·p + k in that plane (exact
    for points on a circle)."""
    mean = x.mean(axis=0)
    _, _, vt = np.linalg.svd(x - mean)
    e1, e2, normal = vt
    uv = np.column_stack([(x - mean) @ e1, (x - mean) @ e2])
    a = np.column_stack([2 * uv, np.ones(len(uv))])
    (cu, cv, k), *_ = np.linalg.lstsq(a, np.sum(uv**2, axis=1), rcond=None)
    return mean + cu * e1 + cv * e2, normal, float(np.sqrt(k + cu * cu + cv * cv))


def piercings(disc_curve, curve):
    """Points where the closed polyline `curve` (n, 3) passes through the flat disc bounded by the circle
    `disc_curve` (m, 3): (k, 3).  One point for two circles that link once."""
    c, n, r = circle_of(disc_curve)
    d = (curve - c) @ n
    nxt = np.roll(np.arange(len(curve)), -1)
    out = []
    for i in np.flatnonzero(np.sign(d) != np.sign(d[nxt])):
        j = nxt[i]
        p = curve[i] + d[i] / (d[i] - d[j]) * (curve[j] - curve[i])
        if np.linalg.norm(p - c) < r:
            out.append(p)
    return np.array(out).reshape(-1, 3)


def base_points(step):
    """The base points whose fibres are drawn at this step, (k, 3), and the latitude index of each (k,)."""
    if step == 0:
        return pair_points(), np.array([-1, -2])
    lats = LATITUDES[1:2] if step == 1 else LATITUDES
    counts = COUNTS[1:2] if step == 1 else COUNTS
    pts, which = [], []
    for j, (lat, n) in enumerate(zip(lats, counts, strict=True)):
        phase = 0.5 * j  # stagger the rings so neighbouring tori do not line their fibres up
        phi = 2 * np.pi * (np.arange(n) + phase) / n
        if step == 2 and HALF_OUTER and j == len(lats) - 1:
            phi = phi[: n // 2]
            n = len(phi)
        pts.append(np.column_stack([np.full(n, np.sin(lat)), np.cos(lat) * np.cos(phi), np.cos(lat) * np.sin(phi)]))
        which += [j] * n
    return np.concatenate(pts), np.array(which)


def fibres(step):
    """The fibres over this step's base points: quaternions (k, SAMPLES, 4) and projected points (k, SAMPLES, 3)
    in R³ (before the display turn M)."""
    p, _ = base_points(step)
    q = hopf.fibre(p, SAMPLES)
    return q, projections.stereographic(q)


def torus_shape(latitude, material):
    """The torus of revolution (about x̂) that the fibres over a latitude fill, drawn turned by M."""
    f = hopf.torus_of_fibres(latitude, 4, SAMPLES)
    rho = np.hypot(f[..., 1], f[..., 2])
    major, minor = (rho.max() + rho.min()) / 2, (rho.max() - rho.min()) / 2
    return torus(major, minor * 0.985, center=(0, 0, 0), normal=M @ [1.0, 0, 0], material=material,
                 major_samples=160, minor_sides=64)


def latitude_points(lat, n=96):
    """The circle of latitude `lat` about x̂ on the unit S², (n, 3) (base coordinates)."""
    return hopf.latitude_circle(lat, n)


def _camera():
    outer = hopf.torus_of_fibres(LATITUDES[-1], 16, 64).reshape(-1, 3) @ M.T
    pts = np.concatenate([outer, sphere_points(BASE_AT, BASE_R * 1.3), [[0, 0, -2.9], [0, 0, 2.9]]])
    return steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=-70, elevation=40), pts)


CAMERA = _camera()


# Sample budget: at 16 spp its noisiest still scored mean FLIP 0.0317 at ci, above the bar of 0.02
# (bench/bench_clean.py; README, Time to a clean slide).
@figure("part2/hopf_fibration", title="The Hopf fibration: circles of frames over S², linked", steps=STEPS,
        samples={"draft": 64, "final": 64})
def hopf_fibration(step):
    p, which = base_points(step)
    _, x = fibres(step)
    objects = [sphere(BASE_AT, BASE_R, material=BASE_MAT),
               sphere_curve(BASE_AT + BASE_R * latitude_points(0.0) @ M.T, radius=BASE_R, center=BASE_AT,
                            tube_radius=0.008, closed=True, material="ghost")]
    for pk, xk, j in zip(p, x, which, strict=True):
        colour = colour_of(pk, PAIR_HUES[-1 - j] if step == 0 else HUES[j if step == 2 else 1])
        mat = palette.Material("plastic", colour)
        objects.append(curve_tube(xk @ M.T, radius=0.05 if step == 0 else 0.035, closed=True, material=mat,
                                  name="fibre"))
        objects.append(marker(BASE_AT + BASE_R * 1.01 * (M @ pk), radius=0.07, material=mat, name="base"))
    labels = [Label(r"$S^2$", at=BASE_AT + (0.0, 0, BASE_R + 0.3)),
              Label(r"$h(q)=R(q)\,\hat{\mathbf{x}}$", at=BASE_AT + (0.0, 0, -BASE_R - 0.3), size=0.8)]
    if step == 0:  # the disc one fibre bounds: the other fibre passes through it exactly once
        c, n, r = circle_of(x[0] @ M.T)
        objects.append(disc(c, n, r, thickness=0.008, material=palette.Material(
            "plastic", colour_of(p[0], PAIR_HUES[0]), roughness=0.5, opacity=0.3), name="spanning_disc"))
        for pt in piercings(x[0] @ M.T, x[1] @ M.T):
            objects.append(marker(pt, radius=0.085, material="marker", name="piercing"))
            labels.append(Label("passes through once", at=pt + (-0.5, 0.0, -0.85), colour="grey", size=0.75))
    if step >= 1:
        for j, lat in enumerate(LATITUDES[1:2] if step == 1 else LATITUDES):
            ring = palette.Material("plastic", colour_of((0, 1, 0), HUES[j if step == 2 else 1]))
            objects.append(sphere_curve(BASE_AT + BASE_R * latitude_points(lat) @ M.T, radius=BASE_R,
                                        center=BASE_AT, tube_radius=0.014, closed=True, material=ring))
    if step == 1:
        objects.append(torus_shape(LATITUDES[1], "shell"))
    if step == 2:
        # The fibre over −x̂ is the unit circle about the axis; the fibre over x̂ runs through −1: the axis.
        objects += [curve_tube(np.array([[0, 0, -2.8], [0, 0, 2.8]]), radius=0.025, material="curve", name="axis"),
                    curve_tube(np.array([[np.cos(a), np.sin(a), 0] for a in np.linspace(0, 2 * np.pi, 129)[:-1]]),
                               radius=0.02, closed=True, material="curve", name="core")]
        labels += [Label(r"fibre over $\hat{\mathbf{x}}$: through $\infty$", at=(0, 0, 3.1), colour="grey",
                         size=0.75)]
    captions = [
        "two fibres over two points of S²: one passes once through the other's disc",
        "the fibres over a circle of latitude fill a torus; each pair links once",
        "three latitudes: nested tori of fibres, all linked with each other and with the axis",
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA, caption=captions[step])
