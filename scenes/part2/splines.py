"""Splines on S³: the same key frames interpolated five ways, one method per step.

Left, the ball: the keys as points, the spline's quaternion path through (or near) them, with beads at equal
steps of the parameter (their spacing is the speed).  Right, a ribbon of the interpolated frames: it flies
along its own tangent T (the frame's first column), its width along N and its blue face towards B, so the
ribbon's path and twist are the frames themselves; the key frames stand at t = 0, 1, 2, ... along it.
"""

import numpy as np

from pipeline.algebra import splines
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, marker, quaternion, ribbon

from ._ball import ball_outline, ball_points, hemisphere_colours, sphere_points, steady_camera, unit

# The keys, chosen by their points in the ball (vector parts, q0 > 0): the identity, then four frames
# spread round the ball (rotations of 107°, 137°, 106° and 99°).
KEY_POINTS = np.array([[0.0, 0.0, 0.0], [0.62, -0.25, 0.45], [0.05, 0.3, 0.88], [-0.62, 0.3, 0.4],
                       [-0.45, -0.35, -0.5]])
KEYS = np.column_stack([np.sqrt(1 - np.sum(KEY_POINTS**2, axis=1)), KEY_POINTS])
SAMPLES = 48  # per segment
BEAD_EVERY = 8  # a bead every 1/6 of a segment
METHODS = [
    ("piecewise slerp", splines.piecewise_slerp, True, "great-circle arcs, C⁰: corners at the keys"),
    ("squad", splines.squad, True, "Shoemake's spherical quadrangles, C¹ through every key"),
    ("Bézier / De Casteljau", splines.bezier_spline, True, "cubic segments, De Casteljau with slerp, C¹"),
    ("Kim–Kim–Shin", splines.kim_kim_shin, False, "cumulative B-spline, C², passes near the inner keys"),
    ("lerp + normalize", splines.lerp_normalize, True, "the slerp arcs at uneven speed: beads bunch at the keys"),
]
BALL_C = np.array([-2.3, 0.0, 0.3])
R = 1.3
STEP_LENGTH = 2.0  # ribbon length per segment
RIBBON_START = np.array([0.0, -0.4, -0.6])


def spline(step):
    """The step's method applied to KEYS: a Spline (q (m, 4), t (m,), key_index (k,))."""
    return METHODS[step][1](KEYS, SAMPLES)


def flight(q, t):
    """Points of the ribbon: x(t) = x(0) + STEP_LENGTH ∫ T(s) ds with T = R(q) x̂ (trapezoid rule), (m, 3)."""
    tangent = quaternion.to_matrix(q)[:, :, 0]
    seg = 0.5 * (tangent[1:] + tangent[:-1]) * np.diff(t)[:, None]
    return RIBBON_START + STEP_LENGTH * np.concatenate([[np.zeros(3)], np.cumsum(seg, axis=0)])


def _segments(sp):
    """(first, last) sample indices of each segment between consecutive keys."""
    return list(zip(sp.key_index[:-1], sp.key_index[1:], strict=True))


def _all_points():
    pts = [sphere_points(BALL_C, R * 1.1), [BALL_C + (0, 0, -R - 0.5)]]
    for k in range(len(METHODS)):
        sp = spline(k)
        x = flight(sp.q, sp.t)
        pts += [x, x + 0.5, x - 0.5]
    return np.concatenate(pts)


CAMERA = steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=-100, elevation=24), _all_points())


@figure("part2/splines", title="Splines on S³: one set of keys, five interpolations", steps=len(METHODS))
def spline_figure(step):
    name, _, interpolates, note = METHODS[step]
    sp = spline(step)
    x, sign = ball_points(sp.q, BALL_C, R)
    keys_x, keys_sign = ball_points(KEYS, BALL_C, R)
    objects = [ball_outline(BALL_C, R), marker(BALL_C, radius=0.03)]
    if step > 0:  # piecewise slerp as a faint reference
        ref = ball_points(splines.piecewise_slerp(KEYS, SAMPLES).q, BALL_C, R)[0]
        objects += [curve_tube(ref[a:b + 1], radius=0.012, material="ghost") for a, b in _segments(sp)]
    # One tube per segment: the C⁰ schemes turn sharply at the keys (the key markers cover the joints).
    objects += [curve_tube(x[a:b + 1], radius=0.035, material="north", colours=hemisphere_colours(sign[a:b + 1]),
                           name="spline") for a, b in _segments(sp)]
    for i in range(0, len(x), BEAD_EVERY):
        if i not in sp.key_index:
            objects.append(marker(x[i], radius=0.05, material="marker", name="bead"))
    for p in keys_x:
        objects.append(marker(p, radius=0.075, material="marker", name="key"))
    path = flight(sp.q, sp.t)
    frames_ = quaternion.to_matrix(sp.q)
    objects.append(ribbon(path, frames_, axis=1, width=0.4, thickness=0.03, material="curve", two_tone="B",
                          name="ribbon"))
    for i in sp.key_index:  # the ribbon at t = 0, 1, 2, ...: the key frames, where the method interpolates
        objects.append(marker(path[i], radius=0.075, material="marker" if interpolates else "ghost",
                              name="ribbon_key"))
    labels = [Label(rf"$q_{k}$", at=p + 0.22 * unit(p - BALL_C + 1e-9), colour="ink", size=0.75)
              for k, p in enumerate(keys_x)]
    ends = path[sp.key_index[[0, -1]]]
    labels += [
               Label(r"$t=0$", at=ends[0] + (0, 0, -0.3), colour="grey", size=0.75),
               Label(rf"$t={len(KEYS) - 1}$", at=ends[1] + (0, 0, 0.3), colour="grey", size=0.75),
               Label(r"ribbon: $\hat{\mathbf{T}}$ along, $\hat{\mathbf{N}}$ across, blue face $\hat{\mathbf{B}}$",
                     at=RIBBON_START + (1.0, 0, -0.75), colour="grey", size=0.7)]
    return Stage(objects=objects, labels=labels, camera=CAMERA, caption=f"{name}: {note}")
