"""Frame evolution in 2D: the curve follows κ(t); its half-angle point (a, b) moves at half the rate."""

import numpy as np

from pipeline.scene import Label, Stage, complex2d, curve_tube, figure, great_circle, marker

from ._plane import frame_arrows, lift, top_camera

STEPS = 4
T = np.linspace(0.0, 7.5, 601)


def kappa(t):
    return 0.55 + 0.45 * np.sin(t)


PATH = complex2d.integrate_frames(kappa, T)
SHOWN = np.linspace(120, 600, STEPS).astype(int)
CURVE_AT = np.array([-1.6, 0.0])
CIRCLE_AT = np.array([2.2, 0.0])


def layout():
    """Curve points placed in the left half (centred), and the circle centre on the right."""
    lo, hi = PATH.points.min(axis=0), PATH.points.max(axis=0)
    scale = 2.4 / np.max(hi - lo)
    return (PATH.points - (lo + hi) / 2) * scale + CURVE_AT, scale


@figure("part1/frame_evolution_2d", title="Frame evolution: (a, b)' = (κ/2)(−b, a)", steps=STEPS)
def frame_evolution_2d(step):
    pts, _ = layout()
    i = SHOWN[step]
    shapes, labels = frame_arrows(pts[i], PATH.frames[i], length=0.75, radius=0.032)
    c = lift(CIRCLE_AT)[0]
    trail = lift(CIRCLE_AT + PATH.ab[: i + 1])
    objects = shapes + [
        curve_tube(lift(pts), radius=0.018, material="ghost"),
        curve_tube(lift(pts[: i + 1]), radius=0.03, material="curve"),
        marker(lift(pts[i])[0], radius=0.055),
        great_circle((0, 0, 1), radius=1.0, center=c, tube_radius=0.012, material="ghost"),
        curve_tube(trail, radius=0.03, material="north"),
        marker(trail[-1], radius=0.07, material="north"),
    ]
    labels.append(Label(r"$(a,\,b)$", at=trail[-1] + 0.3 * (trail[-1] - c)))
    turned = np.degrees(PATH.theta[i] - PATH.theta[0])
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0.3, 0, 0)),
                 caption=f"t = {T[i]:.1f}: the frame has turned {turned:.0f}°, (a, b) only {turned / 2:.0f}°")
