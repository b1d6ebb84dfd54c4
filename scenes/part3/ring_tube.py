"""The sliding-ring tube: every point's ring of frames, drawn as one surface in the ball, and the
framings as curves on it: choose one point on every ring; the shortest choice wins.

Left: an open curve (a third of a turn of the helix a = 0.8, b = 0.35) tubed with the step's framing
(stripe along N), its prescribed start and end frames as triads.  Right: in the ball of vector
parts, the ring of each point, q_PT(s)(cos φ/2, sin φ/2, 0, 0) for 0 ≤ φ < 4π
(``frames.tangent_fibre``: every unit quaternion whose frame has first column T(s)), for all s: a
band, translucent and coloured by hemisphere (q0 ≥ 0 orange, q0 < 0 cyan), its first and last rings
in magenta.  A framing picks one point on every ring: a curve on the band.  Step 1: parallel
transport (teal, φ = 0) from the start frame q_a is the shortest curve across the band but reaches
the last ring at q_PT(L), not at the prescribed end q_b.  Steps 2 and 3: the two shortest framings
that do end at the end frame (violet, φ = δ K(s)/K_tot, ``open_framing.open_framing``), one at +q_b
and one at −q_b (the same frame, the other class of paths in SO(3)), the shorter first; the
transport stays as a thin teal line.
"""

import functools

import numpy as np

from pipeline.algebra import curves, open_framing, quaternion
from pipeline.geometry.ball import hemisphere_colours
from pipeline.scene import (
    Camera,
    Label,
    Stage,
    curve_tube,
    figure,
    frame_tube,
    frames,
    great_circle,
    grid_surface,
    marker,
    palette,
    triad,
)

from ._common import STRIPE, ball_points, ball_shell

STEPS = 3
HELIX = curves.helix(a=0.8, b=0.35, turns=0.3)
SAMPLES = 121
END_TURN = np.radians(100.0)  # the prescribed end frame: the transported one turned by this about T(L)
PHI = np.linspace(0.0, 4 * np.pi, 160, endpoint=False)  # round each ring (4π: the ring on S³)
EVERY = 4  # a ring of the band every 4th sample
CURVE_AT = np.array([-2.5, 0.0, -0.1])
CURVE_SCALE = 2.1
MIDDLE = SAMPLES // 2  # the sample whose ring (and circle of frames on the curve) is marked midway
BALL_AT = np.array([1.2, 0.0, 0.0])
BALL = 1.8
RADIUS = 0.07
BAND = palette.Material("plastic", palette.srgb_to_linear("#d8d4cc"), roughness=0.5, opacity=0.45)
VIEW = dict(target=(0.0, 0.0, 0.0), azimuth=-80.0, elevation=22.0)


def points() -> np.ndarray:
    """The curve's samples (SAMPLES, 3), unscaled."""
    return HELIX(HELIX.parameters(SAMPLES))


@functools.cache
def end_frames():
    """(start frame, end frame) (3, 3) each: the start frame is parallel transport's; the end frame
    the transported one turned by END_TURN about the end tangent."""
    pt = frames.discrete_parallel_transport(points())
    c, s = np.cos(END_TURN), np.sin(END_TURN)
    return pt[0], pt[-1] @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@functools.cache
def framing() -> open_framing.OpenFraming:
    """Parallel transport from the start frame and the two shortest framings to the end frame."""
    return open_framing.open_framing(points(), *end_frames())


def end_q() -> np.ndarray:
    """q_b (4,): the end frame's quaternion on the sheet of the shorter class's end."""
    c = framing().classes[0]
    return c.sign * c.q[-1]


@functools.cache
def band() -> np.ndarray:
    """The band on S³ (rings, len(PHI), 4): row k the ring over every EVERY-th sample (the last one
    included), through the transported frame q_PT(s_k)."""
    q = framing().parallel_q
    idx = np.unique(np.append(np.arange(0, SAMPLES, EVERY), SAMPLES - 1))
    return frames.tangent_fibre(q[idx], PHI)


def shown(step):
    """(material, q (SAMPLES, 4)) of the step's framing."""
    o = framing()
    if step == 0:
        return "parallel", o.parallel_q
    return "optimal", o.classes[step - 1].q


def in_ball(q) -> np.ndarray:
    q = np.asarray(q)
    return ball_points(q.reshape(-1, 4), BALL_AT, BALL).reshape(q.shape[:-1] + (3,))


def curve_points() -> np.ndarray:
    """The curve as drawn (SAMPLES, 3): scaled, centred at CURVE_AT."""
    p = points()
    return CURVE_AT + CURVE_SCALE * (p - (p.min(axis=0) + p.max(axis=0)) / 2)


def scene(step):
    o = framing()
    material, q = shown(step)
    pts = curve_points()
    fa, fb = end_frames()
    rings = band()
    cols = hemisphere_colours(rings.reshape(-1, 4)).reshape(rings.shape[:2] + (3,))
    objects = [
        frame_tube(pts, quaternion.to_matrix(q), radius=RADIUS, material=material, stripe=STRIPE),
        triad(fa, origin=pts[0], length=0.6, radius=0.024),
        triad(fb, origin=pts[-1], length=0.6, radius=0.024),
        great_circle(quaternion.to_matrix(q[MIDDLE])[:, 0], radius=0.3, center=pts[MIDDLE], tube_radius=0.014,
                     material="angle"),
        ball_shell(BALL_AT, BALL),
        grid_surface(in_ball(rings), material=BAND, colours=0.6 * cols + 0.4, wrap_v=True, name="band"),
        curve_tube(in_ball(rings[0]), radius=0.012, closed=True, material="angle", name="first ring"),
        curve_tube(in_ball(rings[-1]), radius=0.012, closed=True, material="angle", name="last ring"),
        curve_tube(in_ball(frames.tangent_fibre(q[MIDDLE], PHI)), radius=0.01, closed=True, material="angle",
                   name="middle ring"),
        curve_tube(in_ball(q), radius=0.03, material=material, name="framing"),
        marker(in_ball(q[MIDDLE]), radius=0.04, material="marker"),
        marker(in_ball(q[0]), radius=0.055, material="marker"),
        marker(in_ball(end_q()), radius=0.055, material="marker"),
        marker(in_ball(-end_q()), radius=0.055, material="marker"),
    ]
    if step > 0:
        objects.append(curve_tube(in_ball(o.parallel_q), radius=0.012, material="parallel", name="transport"))
        objects.append(marker(in_ball(o.parallel_q[-1]), radius=0.04, material="parallel"))
    else:
        objects.append(marker(in_ball(o.parallel_q[-1]), radius=0.055, material="parallel"))
    labels = [
        Label(r"$q_a$", at=in_ball(q[0]), size=0.8, offset=(-1.3, 0.5)),
        Label(r"$q_b$", at=in_ball(end_q()), size=0.8, offset=(1.2, 0.5)),
        Label(r"$-q_b$", at=in_ball(-end_q()), size=0.8, offset=(0.2, -1.4)),
        Label("start", at=pts[0], size=0.7, offset=(0.0, -1.2)),
        Label("end", at=pts[-1], size=0.7, offset=(1.2, 0.9)),
    ]
    if step == 0:
        labels.append(Label(r"$q_{PT}(L)$", at=in_ball(o.parallel_q[-1]), colour="parallel", size=0.8,
                            offset=(1.6, -0.4)))
        caption = (f"transport: length K_tot/2 = {o.K_total / 2:.2f}, the shortest, but {np.degrees(o.D):.0f}° "
                   "off the end frame")
    else:
        c = o.classes[step - 1]
        caption = (f"φ = δ K(s)/K_tot, δ = {np.degrees(c.delta):.0f}°: ends at {'+' if c.sign > 0 else '−'}q_b, "
                   f"length {c.length:.2f} (transport {o.K_total / 2:.2f})")
    return objects, labels, caption


@functools.cache
def camera() -> Camera:
    """One view for all steps: the curve with its triads and the whole ball."""
    ring = np.linspace(0, 2 * np.pi, 60)
    ball = np.concatenate([BALL_AT + BALL * np.stack([np.cos(ring), np.sin(ring), 0 * ring], 1),
                           BALL_AT + BALL * np.stack([0 * ring, np.cos(ring), np.sin(ring)], 1),
                           BALL_AT + BALL * np.stack([np.cos(ring), 0 * ring, np.sin(ring)], 1)])
    fa, fb = end_frames()
    p = curve_points()
    ends = np.concatenate([p[0] + 0.7 * fa.T, p[-1] + 0.7 * fb.T])
    return Camera.looking_at(**VIEW, frame=np.vstack([p, ends, ball]))


# Sample budget: at 16 spp its noisiest still scored mean FLIP 0.0306 at ci, above the bar of 0.02
# (bench/bench_clean.py; README, Time to a clean slide).
@figure("part3/ring_tube", title="The sliding-ring tube: one point on every ring, the shortest wins", steps=STEPS,
        samples={"draft": 64, "final": 36})
def ring_tube(step):
    objects, labels, caption = scene(step)
    return Stage(objects=objects, labels=labels, camera=camera(), caption=caption)
