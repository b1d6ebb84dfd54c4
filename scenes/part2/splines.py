"""Splines on S³: one set of key frames, five interpolants, compared in one view.

Step 1, shape: the five curves in one quaternion ball (all keys have q0 > 0, so the northern ball is the
whole picture), each in its own colour, with a magnified copy of the neighbourhood of the sharpest key q₁:
piecewise slerp turns a corner there, squad and the Bézier/De Casteljau spline pass through it smoothly
(C¹), the Kim–Kim–Shin B-spline (C²) passes beside it.  Lerp + normalize runs on the slerp arcs.
Step 2, speed: each curve unrolled onto a straight rail by its arc length on S³, with a bead at every
1/8 of a segment of the parameter: even spacing is constant speed.  Slerp and lerp reach the keys at the
same places (the same arcs) but lerp's beads bunch at the keys and spread in the middle; slerp's spacing
jumps at the keys; the C¹ and C² curves change speed smoothly.
"""

import numpy as np

from pipeline.algebra import splines
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, great_circle, marker

from ._ball import ball_outline, ball_points, dashed, sphere_points, steady_camera, unit

# The keys, chosen by their points in the ball (vector parts, q0 > 0): the identity, then four frames
# spread round the ball (rotations of 107°, 137°, 106° and 99°).
KEY_POINTS = np.array([[0.0, 0.0, 0.0], [0.62, -0.25, 0.45], [0.05, 0.3, 0.88], [-0.62, 0.3, 0.4],
                       [-0.45, -0.35, -0.5]])
KEYS = np.column_stack([np.sqrt(1 - np.sum(KEY_POINTS**2, axis=1)), KEY_POINTS])
SAMPLES = 48  # per segment
BEAD_EVERY = 6  # step 2: a bead every 1/8 of a segment
# (name, scheme, interpolates the keys, material, label colour)
METHODS = [
    ("piecewise slerp", splines.piecewise_slerp, True, "curve", "curve"),
    ("squad", splines.squad, True, "angle", "angle"),
    ("Bézier / De Casteljau", splines.bezier_spline, True, "axis", "axis"),
    ("Kim–Kim–Shin B-spline", splines.kim_kim_shin, False, "optimal", "optimal"),
    ("lerp + normalize", splines.lerp_normalize, True, "N", "N"),
]
NOTES = ["C⁰: corners", "C¹", "C¹", "C², misses the key", "on the slerp arcs"]
BALL_C = np.array([-2.2, 0.0, 0.0])
R = 1.45
ZOOM_KEY = 1  # the key magnified in step 1 (the sharpest turn of the slerp chain)
ZOOM_R = 0.27  # radius of the magnified neighbourhood, in unit-ball units
ZOOM = 3.6  # magnification
ZOOM_C = np.array([1.2, 0.0, 0.35])
ELEVATION = 18.0
VIEW = np.array([0.0, -np.cos(np.radians(ELEVATION)), np.sin(np.radians(ELEVATION))])  # towards the camera
RIGHT = np.array([1.0, 0.0, 0.0])
UP = np.cross(VIEW, RIGHT)  # image up
LEGEND_AT = ZOOM_C + np.array([R * ZOOM * ZOOM_R + 1.5, 0.0, 0.7])
RAIL_AT = np.array([-0.1, 0.0, 1.05])  # step 2: left end of the top rail
RAIL_LENGTH = 3.7  # drawn length of the longest curve
RAIL_GAP = 0.52


def spline(k):
    """Method k applied to KEYS: a Spline (q (m, 4), t (m,), key_index (k,))."""
    return METHODS[k][1](KEYS, SAMPLES)


def arc_length(q):
    """Cumulative arc length on S³ of a sampled curve, s_i = Σ_{j<i} angle(q_j, q_{j+1}), (m,)."""
    c = np.clip(np.abs(np.sum(q[1:] * q[:-1], axis=1)), -1.0, 1.0)
    return np.concatenate([[0.0], np.cumsum(np.arccos(c))])


def zoom_pieces(x):
    """The parts of ball points x (m, 3) (unit ball, before placing) within ZOOM_R of the zoomed key,
    magnified about it and placed at ZOOM_C: [points (p, 3)]."""
    key = KEY_POINTS[ZOOM_KEY]
    inside = np.linalg.norm(x - key, axis=1) <= ZOOM_R
    runs, start = [], None
    for i, flag in enumerate(np.append(inside, False)):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            if i - start >= 2:
                runs.append(ZOOM_C + R * ZOOM * (x[start:i] - key))
            start = None
    return runs


def rail_positions(k):
    """Step 2: the rail of method k: bead parameters t (n,), their positions along the rail (n,) and the
    key positions (k,), in drawn units (arc length × RAIL_LENGTH / the longest curve's length)."""
    lengths = [arc_length(spline(j).q)[-1] for j in range(len(METHODS))]
    sp = spline(k)
    s = arc_length(sp.q) * RAIL_LENGTH / max(lengths)
    idx = np.arange(0, len(sp.q), BEAD_EVERY)
    return sp.t[idx], s[idx], s[sp.key_index]


def rail_origin(k):
    return RAIL_AT - k * RAIL_GAP * UP


def _all_points():
    pts = [sphere_points(BALL_C, R * 1.05), [BALL_C + (0, 0, -R - 0.3)],
           sphere_points(ZOOM_C, R * ZOOM * ZOOM_R * 1.1), [LEGEND_AT + (1.3, 0, 0)]]
    for k in range(len(METHODS)):
        o = rail_origin(k)
        pts.append([o - 0.2 * RIGHT, o + (RAIL_LENGTH + 0.2) * RIGHT])
    return np.concatenate(pts)


CAMERA = steady_camera(Camera.looking_at(target=(0, 0, 0), azimuth=-90, elevation=ELEVATION), _all_points())


def _ball_step():
    objects = [ball_outline(BALL_C, R, equator="ghost"), marker(BALL_C, radius=0.03)]
    key = BALL_C + R * KEY_POINTS[ZOOM_KEY]
    zr = R * ZOOM * ZOOM_R
    objects += [great_circle(VIEW, radius=R * ZOOM_R, center=key, tube_radius=0.01, material="marker",
                             name="zoom_ring"),
                great_circle(VIEW, radius=zr, center=ZOOM_C, tube_radius=0.014, material="marker",
                             name="zoom_ring"),
                dashed(key + R * ZOOM_R * unit(ZOOM_C - key), ZOOM_C - zr * unit(ZOOM_C - key), dashes=10,
                       radius=0.008, material="marker")]
    order = [0, 3, 1, 2]  # lerp + normalize lies on the slerp arcs: drawn only where it differs (its speed)
    for k in order:
        _, _, _, mat, _ = METHODS[k]
        x = ball_points(spline(k).q)[0]
        objects.append(curve_tube(BALL_C + R * x, radius=0.022, material=mat, name=f"spline{k}"))
        for piece in zoom_pieces(x):
            objects.append(curve_tube(piece, radius=0.03, material=mat, name=f"zoom{k}"))
    for p in KEY_POINTS:
        objects.append(marker(BALL_C + R * p, radius=0.055, material="marker", name="key"))
    objects.append(marker(ZOOM_C, radius=0.09, material="marker", name="zoom_key"))
    labels = [Label(rf"$q_{k}$", at=BALL_C + R * p + 0.24 * unit(p + (0, -1e-3, 1e-3)), colour="ink", size=0.75)
              for k, p in enumerate(KEY_POINTS)]
    labels.append(Label(rf"$q_{ZOOM_KEY}$ ×{ZOOM:.0f}", at=ZOOM_C + (0.0, 0, zr + 0.25), size=0.8))
    for row, k in enumerate([0, 4, 1, 2, 3]):  # a legend to the right of the magnified view
        name, _, _, _, colour = METHODS[k]
        labels.append(Label(f"{name}: {NOTES[k]}", at=LEGEND_AT - (0, 0, 0.36 * row), colour=colour, size=0.68))
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption=f"one set of keys, five curves; magnified at q{ZOOM_KEY}: a corner, smooth passes, a miss")


def _speed_step():
    objects = [ball_outline(BALL_C, R, equator="ghost"), marker(BALL_C, radius=0.03)]
    for k in (0, 3, 1, 2):
        x = ball_points(spline(k).q)[0]
        objects.append(curve_tube(BALL_C + R * x, radius=0.016, material=METHODS[k][3], name=f"spline{k}"))
    for p in KEY_POINTS:
        objects.append(marker(BALL_C + R * p, radius=0.045, material="marker", name="key"))
    labels = [Label(rf"$q_{k}$", at=BALL_C + R * p + 0.24 * unit(p + (0, -1e-3, 1e-3)), colour="ink", size=0.75)
              for k, p in enumerate(KEY_POINTS)]
    for k, (name, _, _, mat, colour) in enumerate(METHODS):
        o = rail_origin(k)
        _, s, s_keys = rail_positions(k)
        objects.append(curve_tube(np.array([o, o + s[-1] * RIGHT]), radius=0.012, material="ghost",
                                  name="rail"))
        for si in s:
            objects.append(marker(o + si * RIGHT, radius=0.045, material=mat, name=f"bead{k}"))
        for si in s_keys:
            objects.append(marker(o + si * RIGHT, radius=0.07, material="marker", name=f"rail_key{k}"))
        labels.append(Label(name, at=o + 0.22 * UP + 0.55 * RIGHT, colour=colour, size=0.62))
    labels.append(Label("beads at equal steps of t, spaced by arc length on S³", at=RAIL_AT + 0.6 * UP
                        + 1.85 * RIGHT, colour="grey", size=0.7))
    return Stage(objects=objects, labels=labels, camera=CAMERA,
                 caption="speed: even beads move steadily; lerp's bunch at the keys, slerp's jump there")


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0184 estimated) and not at 16
# (0.0203): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part2/splines", title="Splines on S³: one set of keys, five interpolations", steps=2,
        samples={"draft": 25})
def spline_figure(step):
    return _ball_step() if step == 0 else _speed_step()

