"""Animation: the Frenet frame travels along a helix, and the curve grows behind it from κ and τ.

The helix of `frame_evolution` (the still's first recipe, κ = 1, τ = 0.5).  At each t the arc length so
far is s = t·S (constant speed); the quaternion Frenet equation q' = ½ q (0, τ, 0, κ) and x' = T are
integrated from the identity frame at the origin up to s (pipeline.algebra.evolution.evolve), and the
piece [0, s] is drawn as a striped tube (the stripe is N) with the frame R(q(s)) at its end: the frame
turns at the constant rate (τ, 0, κ) in its own axes and the path it leaves is a helix.  The grown curve
is placed by the still's rigid motion (laid out and turned side-on), so the last frame is the still's
helix, but seen from further along its axis (azimuth −50°) so its coils read as loops.  One camera fits
every t and the tube keeps one vertex count (a piece STUB long at t = 0, under the start marker).
"""

import functools

import numpy as np

from pipeline.algebra import evolution
from pipeline.geometry.motion import STUB
from pipeline.scene import Camera, Label, Stage, figure, frame_tube, marker, motion_frame, triad

from ._common import STRIPE
from .frame_evolution import HELIX_KAPPA, HELIX_TAU, RADIUS, RECIPES, TRIAD, grown, placed

FRAMES = 120
RECIPE = 0  # the helix
KAPPA, TAU = HELIX_KAPPA, HELIX_TAU
AZIMUTH, ELEVATION = -50.0, 20.0  # along the helix's axis enough to see its coils as loops
S_END = float(RECIPES[RECIPE][2][-1])  # the whole arc length
SAMPLES = 401  # points of the grown piece in every frame


def arc_length(t: float) -> float:
    """s(t) = t·S: the frame moves at constant speed."""
    return S_END * float(t)


@functools.cache
def placement() -> tuple[np.ndarray, np.ndarray]:
    """The still's rigid motion x ↦ M x + o that lays the grown helix out side-on: (M (3, 3), o (3,)).

    Read off the still's own curve: it starts at the origin with the identity frame, so M is its placed
    first frame and o its placed first point.
    """
    ev = grown(RECIPE)
    pts, frames = placed(RECIPE)
    m = frames[0] @ ev.frames[0].T
    return m, pts[0] - m @ ev.points[0]


def grown_to(t: float) -> tuple[np.ndarray, np.ndarray]:
    """(points (SAMPLES, 3), frames (SAMPLES, 3, 3)) of the piece s ∈ [0, max(s(t), STUB)], placed."""
    s = np.linspace(0.0, max(arc_length(t), STUB), SAMPLES)
    ev = evolution.evolve(KAPPA, TAU, s)
    m, o = placement()
    return ev.points @ m.T + o, m @ ev.frames


def _parts(t: float):
    pts, fr = grown_to(t)
    objects = [
        *frame_tube(pts, fr, radius=RADIUS, material="frenet", stripe=STRIPE),
        marker(pts[0], radius=0.09, name="start"),
        marker(pts[-1], radius=0.1, material="marker", name="current"),
        *triad(fr[-1], origin=pts[-1], length=TRIAD, radius=0.03),
    ]
    labels = [
        Label(r"$s = 0$", at=pts[0] - (0.0, 0.0, 0.3), colour="curve", size=0.8, offset=(-1.4, -0.3)),
        Label(r"$\hat{\mathbf{T}}$", at=pts[-1] + 1.18 * TRIAD * fr[-1][:, 0], colour="T", size=0.85),
        Label(r"$\hat{\mathbf{N}}$", at=pts[-1] + 1.18 * TRIAD * fr[-1][:, 1], colour="N", size=0.85),
        Label(r"$\hat{\mathbf{B}}$", at=pts[-1] + 1.18 * TRIAD * fr[-1][:, 2], colour="B", size=0.85),
    ]
    return objects, labels


def _camera():
    view = Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION)
    pts = [placed(RECIPE)[0]]
    for t in np.linspace(0.0, 1.0, 41):
        objects, labels = _parts(t)
        pts.append(Stage(objects=objects, labels=labels, camera=view).fit_points())
    return Camera.looking_at(target=(0, 0, 0), azimuth=AZIMUTH, elevation=ELEVATION, frame=np.concatenate(pts))


CAMERA = _camera()

STILLS = (0.6,)  # the still: nearly two turns grown


@figure("part3/frame_evolution_motion", title="Frame evolution: the curve grows behind its Frenet frame",
        steps=1, frames=FRAMES, fps=30)
def frame_evolution_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    objects, labels = _parts(t)
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"s = {arc_length(t):4.1f}: x' = T grown with κ = {KAPPA:g}, τ = {TAU:g}: a helix")
