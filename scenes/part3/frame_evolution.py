"""Frame evolution: a curve grown from its curvature κ(s) and torsion τ(s).

The quaternion Frenet equation q' = (1/2) q (0, τ, 0, κ) is integrated from the identity
frame, then x' = T = R(q) x̂.  Three recipes: constant κ and τ give a helix; a curvature
growing linearly with τ = 0 gives a plane Euler spiral (a clothoid); constant κ with a torsion
that changes sign gives a tendril perversion, a helix that reverses its handedness.  Each curve
is shown from the side (its flattest direction towards the camera), all three in one view.
Triads show the Frenet frame (T red, N green, B blue) at points where no axis points at the
camera; the labelled one is the most face-on.
"""

import numpy as np

from pipeline.algebra import evolution
from pipeline.scene import Camera, Label, Stage, figure, frame_tube, marker, triad

from ._common import STRIPE, laid_out

HELIX_KAPPA, HELIX_TAU = 1.0, 0.5
SPIRAL_RATE = 0.3  # κ(s) = SPIRAL_RATE s
TENDRIL_KAPPA, TENDRIL_TAU = 1.0, 0.75
TENDRIL_SWITCH = 7.0


def tendril_tau(s):
    """Torsion of the tendril: −τ₀ before the middle, +τ₀ after, switching smoothly."""
    return TENDRIL_TAU * np.tanh(1.5 * (np.asarray(s) - TENDRIL_SWITCH))


RECIPES = [
    # (kappa, tau, s, caption)
    (HELIX_KAPPA, HELIX_TAU, np.linspace(0.0, 16.0, 641),
     f"κ = {HELIX_KAPPA:g}, τ = {HELIX_TAU:g}: a helix, radius κ/(κ²+τ²) = "
     f"{HELIX_KAPPA / (HELIX_KAPPA**2 + HELIX_TAU**2):.2f}, pitch 2πτ/(κ²+τ²) = "
     f"{2 * np.pi * HELIX_TAU / (HELIX_KAPPA**2 + HELIX_TAU**2):.2f}"),
    (lambda s: SPIRAL_RATE * s, 0.0, np.linspace(-5.6, 5.6, 561),
     f"κ = {SPIRAL_RATE:g} s, τ = 0: a plane Euler spiral (clothoid); from s = 0, T turns by ∫κ ds = "
     f"{SPIRAL_RATE / 2:g} s²"),
    (TENDRIL_KAPPA, tendril_tau, np.linspace(0.0, 2 * TENDRIL_SWITCH, 801),
     f"κ = {TENDRIL_KAPPA:g}, τ = −{TENDRIL_TAU:g} then +{TENDRIL_TAU:g} (switching at s = {TENDRIL_SWITCH:g}):"
     " a helix that reverses its hand"),
]
STEPS = len(RECIPES)
RADIUS = 0.065
TRIAD = 1.0  # triad arm length
TRIADS = 4
MIN_FACE_ON = 0.6  # a triad is drawn only where each arm projects to at least this share of its length
AZIMUTH, ELEVATION = -90.0, 14.0
VIEW = np.array([np.cos(np.radians(ELEVATION)) * np.cos(np.radians(AZIMUTH)),
                 np.cos(np.radians(ELEVATION)) * np.sin(np.radians(AZIMUTH)), np.sin(np.radians(ELEVATION))])
# laid_out puts a curve's flattest direction along z; a turn about x by TILT[step] then points it
# at the camera (90° - ELEVATION: the helices seen from the side) or 42° away from it (the plane
# spiral: its B, the plane's normal, then projects to sin 42° = 67% of its length).
TILT = (90.0 - ELEVATION, 132.0 - ELEVATION, 90.0 - ELEVATION)


def side_on(step) -> np.ndarray:
    """The rotation (3, 3) about x by TILT[step] degrees."""
    c, s = np.cos(np.radians(TILT[step])), np.sin(np.radians(TILT[step]))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def grown(step) -> evolution.Evolution:
    """The step's curve and frames grown by evolution.evolve from the identity frame at the origin."""
    kappa, tau, s, _ = RECIPES[step]
    return evolution.evolve(kappa, tau, s)


def placed(step):
    """(points (n, 3), frames (n, 3, 3)): the grown curve laid out and turned side-on (a rigid motion)."""
    ev = grown(step)
    pts, fr = laid_out(ev.points, ev.frames)
    turn = side_on(step)
    return pts @ turn.T, turn @ fr


def face_on(frames_) -> np.ndarray:
    """(n,) the smallest projected share sqrt(1 − (d·axis)²) of the three arms of each frame, d the
    view direction: how far the triad there is from pointing an arm at the camera."""
    along = np.abs(np.einsum("j,njk->nk", VIEW, frames_))
    return np.sqrt(1.0 - along**2).min(axis=1)


def triad_samples(frames_) -> np.ndarray:
    """TRIADS sample indices spread along the curve (away from the ends), each moved to the
    nearest sample within its stretch whose triad is face-on (every arm >= MIN_FACE_ON)."""
    n = len(frames_)
    score = face_on(frames_)
    edges = np.linspace(0.06 * n, 0.94 * n, TRIADS + 1).round().astype(int)
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        mid = (a + b) // 2
        ok = np.flatnonzero(score[a:b] >= MIN_FACE_ON) + a
        out.append(int(ok[np.argmin(np.abs(ok - mid))]) if len(ok) else int(a + np.argmax(score[a:b])))
    return np.array(out)


def origin_index(step) -> int:
    """The sample where s = 0 (the start of the helix and the tendril; the clothoid's inflection)."""
    return int(np.argmin(np.abs(RECIPES[step][2])))


def camera() -> Camera:
    """One camera for all three steps, fitted to all three curves (and their triads)."""
    pts = []
    for step in range(STEPS):
        p, _ = placed(step)
        pts += [p, p + (0, 0, TRIAD + 0.3), p - (0, 0, TRIAD + 0.3)]
    return Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION, frame=np.concatenate(pts))


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0145 estimated;
# 0.0119 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part3/frame_evolution", title="Frame evolution: curves grown from their curvature and torsion",
        steps=STEPS,
        samples={"final": 8})
def frame_evolution(step):
    pts, fr = placed(step)
    shown = triad_samples(fr)
    i0 = origin_index(step)
    objects = [frame_tube(pts, fr, radius=RADIUS, material="frenet", stripe=STRIPE), marker(pts[i0], radius=0.09)]
    for i in shown:
        objects.append(triad(fr[i], origin=pts[i], length=TRIAD, radius=0.024))
    j = shown[int(np.argmax(face_on(fr[shown])))]
    labels = [
        Label(r"$s = 0$", at=pts[i0] - (0.0, 0.0, 0.3), colour="curve", size=0.8, offset=(-1.4, -0.3)),
        Label(r"$\hat{\mathbf{T}}$", at=pts[j] + 1.18 * TRIAD * fr[j][:, 0], colour="T", size=0.85),
        Label(r"$\hat{\mathbf{N}}$", at=pts[j] + 1.18 * TRIAD * fr[j][:, 1], colour="N", size=0.85),
        Label(r"$\hat{\mathbf{B}}$", at=pts[j] + 1.18 * TRIAD * fr[j][:, 2], colour="B", size=0.85),
    ]
    if step == 2:  # the two hands, each named on its own half
        s = RECIPES[2][2]
        switch = int(np.argmin(np.abs(s - TENDRIL_SWITCH)))
        left, right = pts[np.argmin(pts[:, 0])], pts[np.argmax(pts[:, 0])]
        objects.append(marker(pts[switch], radius=0.07, material="angle"))
        labels += [
            Label(r"$\tau < 0$: left-handed", at=left, colour="curve", size=0.8, offset=(-4.5, 0.0)),
            Label(r"$\tau > 0$: right-handed", at=right, colour="curve", size=0.8, offset=(4.7, 0.0)),
            Label(r"$\tau = 0$", at=pts[switch], colour="angle", size=0.8, offset=(0.0, -1.3)),
        ]
    return Stage(objects=objects, labels=labels, camera=camera(), caption=RECIPES[step][3])
