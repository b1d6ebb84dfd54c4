"""Frame evolution in 2D: the curve follows κ(t); its half-angle point (a, b) moves at half the rate.

Both angles are drawn: at the frame, the arc θ from the starting tangent (grey) to T̂ now; on S¹ the arc
from the starting point to (a, b) now, which is θ/2.  One camera for all steps.
"""

import numpy as np

from pipeline.scene import (
    Label,
    Stage,
    angle_arc,
    arc_midpoint,
    arrow,
    complex2d,
    curve_tube,
    figure,
    great_circle,
    marker,
)

from ._plane import frame_arrows, lift, top_camera
from ._view import with_steady_camera

STEPS = 4
T = np.linspace(0.0, 7.5, 601)


def kappa(t):
    return 0.55 + 0.45 * np.sin(t)


PATH = complex2d.integrate_frames(kappa, T)
SHOWN = np.linspace(120, 600, STEPS).astype(int)
CURVE_AT = np.array([-1.6, 0.0])
CIRCLE_AT = np.array([2.2, 0.0])
Z = np.array([0.0, 0.0, 1.0])


def layout():
    """Curve points placed in the left half (centred), and the circle centre on the right."""
    lo, hi = PATH.points.min(axis=0), PATH.points.max(axis=0)
    scale = 2.4 / np.max(hi - lo)
    return (PATH.points - (lo + hi) / 2) * scale + CURVE_AT, scale


def turned(step):
    """(θ the frame has turned since t = 0, the angle (a, b) has moved on S¹), both unwrapped, radians."""
    i = SHOWN[step]
    frame = np.unwrap(np.arctan2(PATH.frames[: i + 1, 1, 0], PATH.frames[: i + 1, 0, 0]))
    half = np.unwrap(np.arctan2(PATH.ab[: i + 1, 1], PATH.ab[: i + 1, 0]))
    return frame[-1] - frame[0], half[-1] - half[0]


def _stage(step):
    pts, _ = layout()
    i = SHOWN[step]
    theta, half = turned(step)
    o = lift(pts[i])[0]
    t0 = lift(PATH.frames[0][:, 0], 0.0)[0]
    shapes, labels = frame_arrows(pts[i], PATH.frames[i], length=0.75, radius=0.032)
    c = lift(CIRCLE_AT)[0]
    ab0 = lift(PATH.ab[0], 0.0)[0]
    trail = lift(CIRCLE_AT + PATH.ab[: i + 1])
    objects = shapes + [
        curve_tube(lift(pts), radius=0.018, material="ghost"),
        curve_tube(lift(pts[: i + 1]), radius=0.03, material="curve"),
        marker(o, radius=0.055),
        arrow(o, o + 0.6 * t0, radius=0.014, material="ghost"),  # the tangent at t = 0, carried here
        angle_arc(Z, theta, radius=0.42, start=t0, center=o, tube_radius=0.013),
        great_circle((0, 0, 1), radius=1.0, center=c, tube_radius=0.012, material="ghost"),
        curve_tube(np.array([c, c + ab0]), radius=0.01, material="ghost"),
        curve_tube(np.array([c, trail[-1]]), radius=0.012, material="north"),
        angle_arc(Z, half, radius=0.5, start=ab0, center=c, tube_radius=0.013),
        curve_tube(trail, radius=0.03, material="north"),
        marker(trail[-1], radius=0.07, material="north"),
    ]
    labels += [
        Label(r"$(a,\,b)$", at=trail[-1] + 0.3 * (trail[-1] - c)),
        Label(rf"$\theta={np.degrees(theta):.0f}^\circ$", colour="angle", size=0.85,
              at=arc_midpoint(Z, theta, radius=0.42, start=t0, center=o, outset=0.3)),
        Label(rf"$\theta/2={np.degrees(half):.0f}^\circ$", colour="angle", size=0.85,
              at=c + (0.42, -0.2, 0.0)),  # under the arc's start, clear of the trail
    ]
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0.3, 0, 0)),
                 caption=f"t = {T[i]:.1f}: the frame has turned θ = {np.degrees(theta):.0f}°, "
                         f"(a, b) only θ/2 = {np.degrees(half):.0f}°")


_steady = with_steady_camera(_stage, STEPS, top_camera(target=(0.3, 0, 0)))


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0162 estimated;
# 0.0138 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/frame_evolution_2d", title="Frame evolution: (a, b)' = (κ/2)(−b, a)", steps=STEPS,
        samples={"final": 8})
def frame_evolution_2d(step):
    return _steady(step)
