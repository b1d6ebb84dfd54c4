"""Frenet frames flip where the curvature vanishes; parallel-transport frames do not.

One curve, tubed twice: with its Frenet frames (blue) and with parallel-transport (Bishop)
frames (green).  A light stripe runs along N on each tube, so the frames' twist shows.
Step 1: a plane S-curve (a sine wave): the Frenet normal jumps to the other side at the
inflection, the parallel-transport normal never moves.  Step 2: a space curve grown from a
curvature that changes sign and a constant torsion: the Frenet stripe twists at the torsion
rate and still jumps at the inflection; the parallel-transport stripe does neither.
"""

import numpy as np

from pipeline.algebra import curves, evolution
from pipeline.scene import Camera, Label, Stage, arrow, figure, frame_tube, frames, great_circle

from ._common import STRIPE, laid_out

STEPS = 2
RADIUS = 0.11
ARROWS = 9  # N arrows along each tube

# Step 1: a plane sine wave, inflection at t = pi in the middle.
WAVE = curves.sine_wave(A=1.0, k=1.0)
WAVE_T = np.linspace(0.55, 2 * np.pi - 0.55, 301)

# Step 2: a space curve from kappa(s) (changing sign at L/2) and a constant torsion.
LENGTH = 7.0
KAPPA0 = 1.0
TAU = 0.3
SPACE_S = np.linspace(0.0, LENGTH, 301)


def space_kappa(s):
    """Signed curvature of the step-2 curve: zero (an inflection) at s = L/2."""
    return -KAPPA0 * np.sin(np.pi * (np.asarray(s) - LENGTH / 2) / LENGTH)


def framings(step):
    """(points (n, 3), Frenet frames (n, 3, 3), parallel-transport frames (n, 3, 3), inflection index).

    The parallel-transport frames are turned (by one constant angle: still parallel transport) to
    agree with the Frenet frame at the inflection, as the Frenet frame arrives there."""
    if step == 0:
        pts = WAVE(WAVE_T)
        fr = frames.frenet_framing(WAVE, WAVE_T, on_zero_curvature="hold").frames
        pt = frames.parallel_transport_ode(WAVE, WAVE_T).frames
        kappa = WAVE.curvature(WAVE_T)
    else:
        ev = evolution.evolve(space_kappa, TAU, SPACE_S)
        pts = ev.points
        # The grown curve has x' = T and x'' = kappa N (signed): its Frenet frame comes from those.
        d1 = ev.frames[:, :, 0]
        d2 = space_kappa(SPACE_S)[:, None] * ev.frames[:, :, 1]
        fr = frames.frenet_frames(d1, d2, on_zero_curvature="hold")
        pt = frames.parallel_transport_framing(pts).frames
        kappa = np.abs(space_kappa(SPACE_S))
    i0 = int(np.argmin(kappa))
    n_f = fr[i0][:, 1]
    pt = frames.twist_frames(pt, np.arctan2(n_f @ pt[i0][:, 2], n_f @ pt[i0][:, 1]))
    return pts, fr, pt, i0


def arrow_samples(n):
    """Sample indices of the N arrows along a curve of n samples."""
    return np.linspace(8, n - 9, ARROWS).round().astype(int)


def normal_arrows(points, frames_, samples):
    """Short N arrows standing off the tube wall at a few samples."""
    return [arrow(points[i] + 0.8 * RADIUS * frames_[i][:, 1], points[i] + (RADIUS + 0.42) * frames_[i][:, 1],
                  radius=0.024, material="N") for i in samples]


def placed(step):
    """(Frenet tube points (behind), parallel-transport tube points (in front), Frenet frames,
    parallel-transport frames, inflection index): the curve laid out twice side by side."""
    pts, fr, pt, i0 = framings(step)
    pts, fr, pt = laid_out(pts, fr, pt)
    gap = np.array([0.0, np.ptp(pts[:, 1]) + 0.9, 0.0])
    return pts + gap / 2, pts - gap / 2, fr, pt, i0


@figure("part3/frenet_vs_parallel", title="Frenet frames flip at an inflection; parallel transport does not",
        steps=STEPS)
def frenet_vs_parallel(step):
    back, front, fr, pt, i0 = placed(step)
    pts = (back + front) / 2
    samples = arrow_samples(len(pts))
    ring = dict(radius=1.9 * RADIUS, tube_radius=0.022, material="angle")
    objects = [
        frame_tube(back, fr, radius=RADIUS, material="frenet", stripe=STRIPE),
        frame_tube(front, pt, radius=RADIUS, material="parallel", stripe=STRIPE),
        great_circle(fr[i0][:, 0], center=back[i0], **ring),
        great_circle(pt[i0][:, 0], center=front[i0], **ring),
        normal_arrows(back, fr, samples),
        normal_arrows(front, pt, samples),
    ]
    x0 = pts[len(pts) // 6, 0]
    labels = [
        Label("Frenet", at=(x0, back[:, 1].max() + 0.5, 0.0), colour="frenet"),
        Label("parallel transport", at=(x0, front[:, 1].min() - 0.55, 0.0), colour="parallel"),
        Label(r"$\kappa = 0$", at=back[i0] + (0.0, 0.75, 0.3), colour="angle", size=0.9),
    ]
    caption = ("a plane S-curve: at κ = 0 the Frenet N jumps across; transported N stays"
               if step == 0 else
               f"τ = {TAU}: Frenet turns about T at rate τ and flips at κ = 0; transport never turns")
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=64),
                 caption=caption)
