"""Animation: the belt trick in motion, both belts, with their frame paths on S³ growing and moving.

First (t < INTRO) the belts hang still at s = 0 while a bead runs along each from the left plate to
the right one and the frame path of the cross-sections it has passed grows in the two balls below
(north ball q0 ≥ 0 above, south ball q0 < 0 under it): the 4π belt's path runs 1 → −1 → 1, the 2π
belt's 1 → −1.  Then both belts make the motion of ``pipeline.algebra.belt`` (the still
``part1/belt_trick`` explains it): an inextensible ribbon whose centreline tangent is its frame's T,
plates fixed, a loop curling up by the right plate and swinging over it.  The whole path of each belt
is redrawn every frame: the 4π loop shrinks onto the short back-and-forth of the flat belt's sag near
q = 1; the 2π path keeps ending at q = −1 whatever the belt does.

One scene structure for every frame (docs/design.md §5): the ribbons keep 1201 samples, and each path
is a chain of 1201 overlapping beads (``bead_path``: no tube, so the cusps of the flat belt's retraced
path and the jumps between the balls need no cutting), coloured by hemisphere.
"""

import functools

import numpy as np

from pipeline.algebra import projections
from pipeline.geometry.motion import bead_path
from pipeline.scene import Label, Stage, figure, marker, motion_frame
from scenes.part2._ball import ball_outline, hemisphere_colours, steady_camera

from . import belt_trick as still
from .belt_trick import BALL_RADIUS, ORIGINS, PATH_RADIUS, SAMPLES, TITLE_Z, balls, belts

FRAMES = 120
INTRO = 0.2  # t in [0, INTRO]: the bead runs along the belts at s = 0; then s runs from 0 to 1
BEAD_EVERY = 1  # a path bead at every sample of the belt: 1201 beads, closer than their radius
BEAD_RADIUS, PARKED = 0.1, 0.05
BEAD = "optimal"  # violet: the bead on the belt and its frame's point in the ball (no other object is violet)
NAMES = {1: "2π", 2: "4π"}
STILLS = (0.1, 0.6)  # half way along the belt; the loop over the plate (s = 0.5)


def phase(t: float) -> tuple[float, float]:
    """(u, s) at animation time t: how far along the belt the bead is (eased), and the belt's time."""
    t = float(t)
    if not 0.0 <= t <= 1.0:
        raise ValueError(f"t must lie in [0, 1], got {t!r}")
    x = min(t / INTRO, 1.0)
    return 3 * x * x - 2 * x**3, max(0.0, (t - INTRO) / (1.0 - INTRO))


@functools.lru_cache(maxsize=8)
def belt_at(s: float, full_turns: int):
    """The belt (1201 samples, as the still) at belt time s."""
    return belts.belt(s, full_turns, SAMPLES)


def frame_path(b, u: float, full_turns: int) -> tuple[np.ndarray, np.ndarray]:
    """The drawn path: (bead centres (BEADS, 3), q0 signs (BEADS,)).  Bead i is the frame of sample
    BEAD_EVERY·i in the ball of its q0's sign; the beads the bead on the belt has not passed yet (fraction u)
    wait at the current point, under its marker."""
    north, south = balls(full_turns)
    q = b.q[::BEAD_EVERY].copy()
    ahead = b.u[::BEAD_EVERY] > u
    q[ahead] = current(b, u)
    x, sign = projections.ball(q)
    return np.where(sign[:, None] >= 0, north, south) + BALL_RADIUS * x, sign


def current(b, u: float) -> np.ndarray:
    """q at the bead on the belt (the fraction u of the belt; normalised linear between samples)."""
    f = u * (len(b.q) - 1)
    i = min(int(np.floor(f)), len(b.q) - 2)
    q = b.q[i] + (f - i) * (b.q[i + 1] - b.q[i])
    return q / np.linalg.norm(q)


def bead_radius(u: float) -> float:
    """The belt bead's radius: it shrinks over the last tenth of the belt to sink into the right plate
    (thickness 0.14), where it waits out the motion."""
    x = np.clip((u - 0.9) / 0.1, 0.0, 1.0)
    return BEAD_RADIUS - (BEAD_RADIUS - PARKED) * (3 * x * x - 2 * x**3)


def _writhe(b) -> float:
    """The centreline's writhe, closed by the fixed return path (as the still's `writhe`)."""
    return belts.writhe(np.concatenate([b.points[::2], belts.closure()]))


@functools.cache
def camera():
    """The still's view, fitted to its points and to the belts at every s of the motion."""
    cam = still.camera()
    extra = [o + belt_at(float(s), 2).points[::8] for o in ORIGINS.values() for s in np.linspace(0, 1, 21)]
    return steady_camera(cam, np.concatenate([np.asarray(cam.frame), *extra]))


@figure("part1/belt_trick_motion", title="The belt trick in motion: 4π undoes, 2π cannot", steps=len(STILLS),
        frames=FRAMES, fps=30)
def belt_trick_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _caption(t, s):
    if t <= INTRO:
        return "The frames along each belt trace a path on S³"
    if s < 0.3:
        return "Twist curls into a loop by the right plate"
    if s < 0.7:
        return "The loop swings over the plate, front to back"
    return "4π: flat again, its path retracts to q = 1; 2π: ends at −1"


def _stage(t):
    u, s = phase(t)
    objects, labels = [], []
    wr = None
    for k in (1, 2):
        b = belt_at(s, k)
        o = ORIGINS[k]
        north, south = balls(k)
        objects += still.belt_shapes(b, k)
        objects += [*ball_outline(north, BALL_RADIUS, equator="north", tube_radius=0.008),
                    *ball_outline(south, BALL_RADIUS, equator="south", tube_radius=0.008),
                    marker(north, radius=0.04, material="marker"), marker(south, radius=0.04, material="marker")]
        centres, sign = frame_path(b, u, k)
        objects.append(bead_path(centres, PATH_RADIUS, colours=hemisphere_colours(sign), name="frame path"))
        q = current(b, u)
        objects.append(marker((north if q[0] >= 0 else south) + BALL_RADIUS * q[1:], radius=0.09,
                              material=BEAD, name="path end"))
        objects.append(marker(o + _point(b, u), radius=bead_radius(u), material=BEAD,
                              name="bead"))
        wr = _writhe(b) if wr is None else wr  # the same centreline for both belts
        total = int(round(b.turns + wr))
        top = o + [belts.SPAN / 2, 0, TITLE_Z]
        labels += [
            Label(f"{NAMES[k]} belt", at=top, size=0.95),
            Label(f"twist {still._number(b.turns)} + writhe {still._number(wr)} = {total}".replace("-", "−"),
                  at=top - [0, 0, 0.45], size=0.75),
            Label(r"$q=1$", at=north + [BALL_RADIUS + 0.45, 0, 0], colour="north", size=0.75),
            Label(r"$q=-1$", at=south + [BALL_RADIUS + 0.5, 0, 0], colour="south", size=0.75),
        ]
    return Stage(objects=objects, labels=labels, camera=camera(), caption=_caption(t, s))


def _point(b, u):
    """The centreline point at the fraction u of the belt (linear between samples)."""
    f = u * (len(b.points) - 1)
    i = min(int(np.floor(f)), len(b.points) - 2)
    return b.points[i] + (f - i) * (b.points[i + 1] - b.points[i])
