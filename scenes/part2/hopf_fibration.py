"""The Hopf fibration: the fibres of h(q) = R(q) x̂, stereographically projected from −1.

The fibre over a point p of S² is the great circle of all frames whose tangent is p, q_p (cos α/2, sin α/2 x̂);
stereographic projection x = q/(1 + q0) turns great circles into circles.  Any two fibres link once; the
fibres over a circle of latitude about x̂ fill a torus, and the tori over different latitudes nest.  Each
fibre has its base point's colour on the small S² (hue: longitude, shade: latitude).

Drawn turned so the tori's common axis (the x axis) is vertical, with −x̂ up: world = M · (projected point),
and the base S² turned the same way.
"""

import colorsys

import numpy as np

from pipeline.algebra import hopf, projections
from pipeline.geometry.surfaces import torus
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, marker, palette, sphere, sphere_curve

from ._ball import sphere_points, steady_camera

M = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])  # x̂ -> −ẑ, ŷ -> x̂, ẑ -> −ŷ (a rotation)
SAMPLES = 240
LATITUDES = (-1.05, -0.5, 0.08)  # latitudes about x̂ of the base circles (radians)
COUNTS = (6, 8, 12)
# Step 1's two base points, given by where they show on the drawn S² (facing the camera): p = Mᵀ w.
PAIR = np.array([[0.5, -0.8, 0.35], [-0.45, -0.65, 0.6]]) @ M
PAIR /= np.linalg.norm(PAIR, axis=1, keepdims=True)
HALF_OUTER = True  # step 3 draws half of the outer torus's fibres, so the inner tori show
BASE_AT = np.array([3.9, 0.0, 0.9])  # the small S² of base points
BASE_R = 0.75
STEPS = 3
BASE_MAT = palette.Material("plastic", palette.srgb_to_linear("#ece9e2"), roughness=0.5)


def colour_of(p):
    """Linear RGB of a base point p (3,) on S²: hue from its longitude about x̂, lightness from its latitude."""
    p = np.asarray(p, float) / np.linalg.norm(p)
    lon = np.arctan2(p[2], p[1]) % (2 * np.pi)
    lat = np.arcsin(np.clip(p[0], -1, 1))
    r, g, b = colorsys.hls_to_rgb(lon / (2 * np.pi), 0.5 + 0.22 * lat / (np.pi / 2), 0.75)
    return tuple(palette.srgb_decode(c) for c in (r, g, b))


def base_points(step):
    """The base points whose fibres are drawn at this step, (k, 3), and the latitude index of each (k,)."""
    if step == 0:
        return PAIR, np.array([-1, -1])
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


@figure("part2/hopf_fibration", title="The Hopf fibration: circles of frames over S², linked", steps=STEPS)
def hopf_fibration(step):
    p, which = base_points(step)
    _, x = fibres(step)
    objects = [sphere(BASE_AT, BASE_R, material=BASE_MAT),
               sphere_curve(BASE_AT + BASE_R * latitude_points(0.0) @ M.T, radius=BASE_R, center=BASE_AT,
                            tube_radius=0.008, closed=True, material="ghost")]
    for pk, xk in zip(p, x, strict=True):
        colour = colour_of(pk)
        mat = palette.Material("plastic", colour)
        objects.append(curve_tube(xk @ M.T, radius=0.035, closed=True, material=mat, name="fibre"))
        objects.append(marker(BASE_AT + BASE_R * 1.01 * (M @ pk), radius=0.06, material=mat, name="base"))
    labels = [Label(r"$S^2$", at=BASE_AT + (0.0, 0, BASE_R + 0.3)),
              Label(r"$h(q)=R(q)\,\hat{\mathbf{x}}$", at=BASE_AT + (0.0, 0, -BASE_R - 0.3), size=0.8)]
    if step >= 1:
        for lat in (LATITUDES[1:2] if step == 1 else LATITUDES):
            objects.append(sphere_curve(BASE_AT + BASE_R * latitude_points(lat) @ M.T, radius=BASE_R,
                                        center=BASE_AT, tube_radius=0.014, closed=True, material="curve"))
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
        "two points of S², two fibres: great circles of S³ that project to linked circles",
        "the fibres over a circle of latitude fill a torus; each pair links once",
        "three latitudes: nested tori of fibres, all linked with each other and with the axis",
    ]
    return Stage(objects=objects, labels=labels, camera=CAMERA, caption=captions[step])
