"""Frame evolution: a curve grown from its curvature κ(s) and torsion τ(s).

The quaternion Frenet equation q' = (1/2) q (0, τ, 0, κ) is integrated from the identity
frame, then x' = T = R(q) x̂.  Three recipes: constant κ and τ give a helix; a curvature
growing linearly with τ = 0 gives a plane Euler spiral (a clothoid); constant κ with a torsion
that changes sign gives a tendril perversion, a helix that reverses its handedness.  Triads
show the Frenet frame (T red, N green, B blue) at a few points.
"""

import numpy as np

from pipeline.algebra import evolution
from pipeline.scene import Camera, Label, Stage, figure, frame_tube, marker, triad

from ._common import STRIPE, laid_out

HELIX_KAPPA, HELIX_TAU = 1.0, 0.35
SPIRAL_RATE = 0.55  # κ(s) = SPIRAL_RATE s
TENDRIL_KAPPA, TENDRIL_TAU = 1.2, 0.6
TENDRIL_SWITCH = 6.5


def tendril_tau(s):
    """Torsion of the tendril: −τ₀ before the middle, +τ₀ after, switching smoothly."""
    return TENDRIL_TAU * np.tanh(1.5 * (np.asarray(s) - TENDRIL_SWITCH))


RECIPES = [
    # (kappa, tau, s, caption, camera azimuth and elevation)
    (HELIX_KAPPA, HELIX_TAU, np.linspace(0.0, 13.0, 521),
     f"κ = {HELIX_KAPPA:g}, τ = {HELIX_TAU:g}: a helix, radius κ/(κ²+τ²) = "
     f"{HELIX_KAPPA / (HELIX_KAPPA**2 + HELIX_TAU**2):.2f}, pitch 2πτ/(κ²+τ²) = "
     f"{2 * np.pi * HELIX_TAU / (HELIX_KAPPA**2 + HELIX_TAU**2):.2f}", (-62, 22)),
    (lambda s: SPIRAL_RATE * s, 0.0, np.linspace(-4.2, 4.2, 521),
     f"κ = {SPIRAL_RATE:g} s, τ = 0: a plane Euler spiral (clothoid); T turns by ∫κ ds = {SPIRAL_RATE / 2:g} s²",
     (-90, 35)),
    (TENDRIL_KAPPA, tendril_tau, np.linspace(0.0, 2 * TENDRIL_SWITCH, 641),
     f"κ = {TENDRIL_KAPPA:g}, τ = ±{TENDRIL_TAU:g} (sign change at s = {TENDRIL_SWITCH:g}): "
     "a helix that reverses its hand", (-90, 18)),
]
STEPS = len(RECIPES)
TRIADS = 5


def grown(step) -> evolution.Evolution:
    """The step's curve and frames grown by evolution.evolve from the identity frame at the origin."""
    kappa, tau, s, _, _ = RECIPES[step]
    return evolution.evolve(kappa, tau, s)


def triad_samples(n):
    """Sample indices of the triads along a curve of n samples (not at the ends)."""
    return np.linspace(0, n - 1, TRIADS + 2).round().astype(int)[1:-1]


@figure("part3/frame_evolution", title="Frame evolution: curves grown from their curvature and torsion",
        steps=STEPS)
def frame_evolution(step):
    ev = grown(step)
    pts, fr = laid_out(ev.points, ev.frames)
    shown = triad_samples(len(pts))
    objects = [frame_tube(pts, fr, radius=0.06, material="frenet", stripe=STRIPE), marker(pts[0], radius=0.1)]
    for i in shown:
        objects.append(triad(fr[i], origin=pts[i], length=0.6, radius=0.022))
    j = shown[-1]
    labels = [
        Label(r"$s_0$", at=pts[0] + (0.0, 0.0, 0.35), colour="curve", size=0.85),
        Label(r"$\hat{\mathbf{T}}$", at=pts[j] + 0.78 * fr[j][:, 0], colour="T", size=0.85),
        Label(r"$\hat{\mathbf{N}}$", at=pts[j] + 0.78 * fr[j][:, 1], colour="N", size=0.85),
        Label(r"$\hat{\mathbf{B}}$", at=pts[j] + 0.78 * fr[j][:, 2], colour="B", size=0.85),
    ]
    return Stage(objects=objects, labels=labels,
                 camera=Camera.looking_at(target=(0, 0, 0), azimuth=RECIPES[step][4][0], elevation=RECIPES[step][4][1]),
                 caption=RECIPES[step][3])
