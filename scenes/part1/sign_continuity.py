"""Choosing the sign of q by local consistency (the tutorial's "Inversion": any R gives q up to a sign).

A smooth sequence of frames turns from 50° to 310° about a slowly moving axis.  Read back from the matrices
(`quaternion.from_matrix`, which always returns q0 ≥ 0) the quaternions stay in the northern ball and jump
from the boundary to the opposite boundary point where the turn passes 180°: a jump from q to nearly −q,
although the frames barely move.  `quaternion.make_continuous` flips the sign wherever a neighbour would
point away (q_i · q_(i−1) < 0): the path crosses the boundary sphere (q0 = 0) into the southern ball and
goes on smoothly.  The balls: the spherical projection of S³, q drawn at its vector part (docs/design.md §4).
"""

import numpy as np

from pipeline.geometry.ball import ball_outline, ball_points, signed_pieces
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, marker, quaternion, triad

from ._view import dashed, with_steady_camera

SAMPLES = 96  # even, so that no sample falls on the half turn itself
SHOWN = np.arange(4, SAMPLES, 12)  # the frames drawn in the strip, and their beads
R = 1.05  # drawn radius of the unit ball
NORTH_C, SOUTH_C = np.array([-1.3, 0.0, 0.0]), np.array([1.3, 0.0, 0.0])
STRIP_Z = 1.85
CAMERA = Camera.looking_at(target=(0.0, 0.0, 0.5), azimuth=-90, elevation=14)


def frames():
    """The frame sequence (SAMPLES, 3, 3): θ from 50° to 310° about an axis that drifts smoothly."""
    t = np.linspace(0.0, 1.0, SAMPLES)
    theta = np.radians(50.0 + 260.0 * t)
    axis = np.stack([np.cos(1.2 * t), 0.6 * np.sin(1.2 * t), np.full_like(t, 0.8)], axis=1)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    return quaternion.to_matrix(quaternion.from_axis_angle(axis, theta))


def naive():
    """q read back from each matrix on its own: q0 >= 0 always."""
    return quaternion.from_matrix(frames())


def continuous():
    """The same rotations with signs chosen so that neighbours agree (q_i · q_(i−1) >= 0)."""
    return quaternion.make_continuous(naive())


def jump_index(q):
    """Index i where q_(i+1) is nearer −q_i than q_i (the sign jump), or None."""
    d = np.einsum("ij,ij->i", q[1:], q[:-1])
    idx = np.flatnonzero(d < 0)
    return int(idx[0]) if len(idx) else None


def _balls():
    return [ball_outline(NORTH_C, R, equator="north"), ball_outline(SOUTH_C, R, equator="south")]


def _centre(sign):
    return NORTH_C if sign >= 0 else SOUTH_C


def _stage(step):
    objects = _balls()
    labels = [Label(r"$q_0\geq 0$", at=NORTH_C + (0, 0, -R - 0.22), colour="north"),
              Label(r"$q_0<0$", at=SOUTH_C + (0, 0, -R - 0.22), colour="south")]
    xs = np.linspace(-2.8, 2.8, len(SHOWN))
    for x, m in zip(xs, frames()[SHOWN], strict=True):
        objects.append(triad(m, origin=(x, 0.0, STRIP_Z), length=0.42, radius=0.02))
    if step == 0:
        q = naive()
        j = jump_index(q)
        x, sign = ball_points(q, radius=R)
        for a, b in ((0, j + 1), (j + 1, SAMPLES)):
            objects.append(curve_tube(NORTH_C + x[a:b], radius=0.04, material="north"))
        objects += dashed(NORTH_C + x[j], NORTH_C + x[j + 1], radius=0.02, material="T", dashes=11)
        labels.append(Label("jump: q → −q", at=NORTH_C + (-0.2, 0.0, R + 0.3), colour="T"))
        caption = "from_matrix alone: q0 ≥ 0 always, so at the half turn q jumps across the ball to −q"
    else:
        q = continuous()
        for pts, sign in signed_pieces(q):
            objects.append(curve_tube(_centre(sign) + R * pts, radius=0.04,
                                      material="north" if sign >= 0 else "south"))
        caption = "make_continuous keeps q_i · q_(i−1) ≥ 0: the path crosses q0 = 0 into the other ball"
        x, sign = ball_points(q, radius=R)
    for i in SHOWN:
        objects.append(marker(_centre(sign[i]) + x[i], radius=0.06, material="marker"))
    labels += [Label(r"$q_{\mathrm{start}}$", at=_centre(sign[0]) + x[0] + (0.0, 0.0, -0.2), size=0.8),
               Label(r"$q_{\mathrm{end}}$", at=_centre(sign[-1]) + x[-1] + (0.0, 0.0, -0.3), size=0.8),
               Label("the frames, 50° → 310°", at=(0.0, 0.0, STRIP_Z + 0.65), size=0.8)]
    return Stage(objects=objects, labels=labels, camera=CAMERA, caption=caption)


_steady = with_steady_camera(_stage, 2, CAMERA)


# No sample budget: at draft its noisiest still is clean at the preset's 16 spp (mean FLIP 0.0198 estimated;
# bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide).
@figure("part1/sign_continuity", title="Choose the sign of q by continuity", steps=2)
def sign_continuity(step):
    return _steady(step)
