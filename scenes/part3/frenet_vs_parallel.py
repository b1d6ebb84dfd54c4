"""Frenet frames flip where the curvature vanishes; parallel-transport frames do not.

One curve, tubed twice: with its Frenet frames (brown, behind) and with parallel-transport
(Bishop) frames (teal, in front), both starting from the same frame at the left end.  A light
stripe runs along N on each tube, and green arrows show N at a few samples.  On the Frenet tube a
slate arrow repeats the transported N at each sample, so the angle between the two normals can be
read off.  Seen from above, with the transported N (and its stripe) on top of the tube.
Step 1: a plane S-curve (a sine wave): the Frenet normal jumps to the other side at the
inflection, the transported normal never moves.  Step 2: a space curve grown from a curvature
that changes sign and a constant torsion τ: the Frenet normal turns away from the transported one
about T, the angle growing as τs (its stripe slides off the top of the tube to the side; a
translucent magenta fin, the fan from the transported to the Frenet N at every point before κ = 0,
widens along the curve), and still jumps by a half turn at the inflection.
"""

import numpy as np

from pipeline.algebra import curves, evolution
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    arrow,
    figure,
    frame_tube,
    frames,
    great_circle,
    grid_surface,
    palette,
)

from ._common import STRIPE, laid_out

STEPS = 2
RADIUS = 0.14
ARROWS = 8  # N arrows along each tube
ARROW = 0.65  # their length beyond the tube wall

# Step 1: a plane sine wave, inflection at t = pi in the middle.
WAVE = curves.sine_wave(A=1.0, k=1.0)
WAVE_T = np.linspace(0.55, 2 * np.pi - 0.55, 301)

# Step 2: a space curve from kappa(s) (changing sign at L/2) and a constant torsion.
LENGTH = 7.0
KAPPA0 = 1.0
TAU = 0.5
SPACE_S = np.linspace(0.0, LENGTH, 301)


def space_kappa(s):
    """Signed curvature of the step-2 curve: zero (an inflection) at s = L/2."""
    return -KAPPA0 * np.sin(np.pi * (np.asarray(s) - LENGTH / 2) / LENGTH)


def framings(step):
    """(points (n, 3), Frenet frames (n, 3, 3), parallel-transport frames (n, 3, 3), inflection index).

    The parallel-transport frames are turned (by one constant angle: still parallel transport) to
    agree with the Frenet frame at the start, s = 0."""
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
    n_f = fr[0][:, 1]
    pt = frames.twist_frames(pt, np.arctan2(n_f @ pt[0][:, 2], n_f @ pt[0][:, 1]))
    return pts, fr, pt, i0


def relative_angle(fr, pt):
    """The angle (n,) about T from the transported N to the Frenet N, in [0, 2π)."""
    return np.arctan2(np.sum(fr[:, :, 1] * pt[:, :, 2], axis=1), np.sum(fr[:, :, 1] * pt[:, :, 1], axis=1)) % (
        2 * np.pi)


FIN = palette.Material("plastic", palette.ANGLE, roughness=0.4, opacity=0.45)
FIN_RADIUS = RADIUS + 0.55 * ARROW


def turn_fin(points, fr, pt, i0, fan=9):
    """The angle about T from the transported N to the Frenet N, drawn along the curve up to κ = 0:
    at each sample the fan of directions between them, FIN_RADIUS out from the tube's axis.  Seen
    from above it is a translucent fin whose width (FIN_RADIUS sin τs) grows along the curve."""
    rel = relative_angle(fr[:i0], pt[:i0])
    rel = np.where(rel > np.pi, rel - 2 * np.pi, rel)
    a = rel[:, None] * np.linspace(0.0, 1.0, fan)[None, :]
    n, b = pt[:i0, :, 1], pt[:i0, :, 2]
    d = np.cos(a)[..., None] * n[:, None, :] + np.sin(a)[..., None] * b[:, None, :]
    return grid_surface(points[:i0, None, :] + FIN_RADIUS * d, material=FIN, name="frenet turn")


def arrow_samples(n):
    """Sample indices of the N arrows along a curve of n samples."""
    return np.linspace(8, n - 9, ARROWS).round().astype(int)


def normal_arrows(points, frames_, samples, material="N", radius=0.024):
    """Short N arrows standing off the tube wall at a few samples."""
    return [arrow(points[i] + 0.8 * RADIUS * frames_[i][:, 1], points[i] + (RADIUS + ARROW) * frames_[i][:, 1],
                  radius=radius, material=material) for i in samples]


def placed(step):
    """(Frenet tube points (behind), parallel-transport tube points (in front), Frenet frames,
    parallel-transport frames, inflection index): the curve laid out twice side by side, the
    transported N leaning up, towards the camera, on the whole."""
    pts, fr, pt, i0 = framings(step)
    pts, fr, pt = laid_out(pts, fr, pt)
    gap = np.array([0.0, np.ptp(pts[:, 1]) + 1.1, 0.0])
    return pts + gap / 2, pts - gap / 2, fr, pt, i0


def camera():
    """One view for both steps, fitted to both, from above: the transported N and its stripe on
    top of the tube, so that the Frenet N turning away from it shows as its stripe sliding off
    the top of the tube and its arrow leaning over."""
    view = dict(target=(0, 0, 0), azimuth=-90, elevation=58)
    pts = []
    for step in range(STEPS):
        back, front, *_ = placed(step)
        pts += [back, front, back + (0.0, 0.9, 0.0), front - (0.0, 0.9, 0.0), back + (0, 0, 0.9), front + (0, 0, 0.9)]
    return Camera.looking_at(**view, frame=np.concatenate(pts))


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0186 estimated;
# 0.0151 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part3/frenet_vs_parallel", title="Frenet frames flip at an inflection; parallel transport does not",
        steps=STEPS,
        samples={"final": 8})
def frenet_vs_parallel(step):
    back, front, fr, pt, i0 = placed(step)
    samples = arrow_samples(len(back))
    ring = dict(radius=1.9 * RADIUS, tube_radius=0.022, material="angle")
    objects = [
        frame_tube(back, fr, radius=RADIUS, material="frenet", stripe=STRIPE),
        frame_tube(front, pt, radius=RADIUS, material="parallel", stripe=STRIPE),
        great_circle(fr[i0][:, 0], center=back[i0], **ring),
        great_circle(pt[i0][:, 0], center=front[i0], **ring),
        normal_arrows(back, fr, samples),
        normal_arrows(front, pt, samples),
        normal_arrows(back, pt, samples, material="curve", radius=0.014),  # the transported N, for comparison
    ]
    x0 = back[len(back) // 5, 0]
    labels = [
        Label("Frenet", at=(x0, back[:, 1].max() + 0.55, 0.0), colour="frenet"),
        Label("parallel transport", at=(x0, front[:, 1].min() - 0.6, 0.0), colour="parallel"),
        Label(r"$\kappa = 0$", at=back[i0] + (0.0, 0.0, 0.5), colour="angle", size=0.85, offset=(0.0, 0.6)),
        Label(r"$\kappa = 0$", at=front[i0] + (0.0, 0.0, 0.5), colour="angle", size=0.85, offset=(0.0, 0.6)),
    ]
    if step == 1:  # the angle from the transported N to the Frenet N, read off at samples before κ = 0
        rel = np.degrees(relative_angle(fr, pt))
        objects.append(turn_fin(back, fr, pt, i0))
        for i in [i for i in samples if i < i0]:
            tip = back[i] + (RADIUS + ARROW) * fr[i][:, 1]
            labels.append(Label(f"{rel[i]:.0f}°", at=tip, colour="angle", size=0.7, offset=(0.0, -0.9)))

    caption = ("a plane S-curve: at κ = 0 the Frenet N jumps across; the transported N (slate) stays"
               if step == 0 else
               f"τ = {TAU}: Frenet N turns from the transported N (slate) by τs, flips at κ = 0")
    return Stage(objects=objects, labels=labels, camera=camera(), caption=caption)
