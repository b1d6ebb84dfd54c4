"""Frames in 2D: the tangent and normal of a plane curve move continuously along it."""

import numpy as np

from pipeline.scene import Stage, complex2d, curve_tube, figure, marker

from ._plane import frame_arrows, lift, top_camera
from ._view import with_steady_camera


def kappa(t):
    """Curvature of the figure's curve: an S-bend."""
    return 1.1 * np.sin(0.9 * t)


T = np.linspace(0.0, 7.0, 401)
PATH = complex2d.integrate_frames(kappa, T)  # frames and points from the (a, b) ODE
SAMPLES = (60, 200, 340)  # where the frame is shown, one per step


def _stage(step):
    centre = PATH.points.mean(axis=0)
    objects = [curve_tube(lift(PATH.points - centre), radius=0.03, material="curve")]
    labels = []
    for k, i in enumerate(SAMPLES[: step + 1]):
        current = k == step
        shapes, labs = frame_arrows(PATH.points[i] - centre, PATH.frames[i], length=1.1, radius=0.04,
                                    style=None if current else "ghost", labels=current)
        objects += shapes + [marker(lift(PATH.points[i] - centre)[0], radius=0.06)]
        labels += labs
    s = T[SAMPLES[step]]
    return Stage(objects=objects, labels=labels, camera=top_camera(target=(0, 0, 0)),
                 caption=f"t = {s:.1f}:  T' = κN,  N' = −κT")



_steady = with_steady_camera(_stage, 3, top_camera(target=(0, 0, 0)))


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0129 estimated;
# 0.0110 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/frames_2d", title="Frames in 2D: T and N move continuously along the curve", steps=3,
        samples={"final": 8})
def frames_2d(step):
    return _steady(step)
