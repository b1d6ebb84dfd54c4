"""The belt trick: rotations "want to be doubled" to get back where they started.

Two equal belts hang between fixed plates, one twisted by 2π, one by 4π (``pipeline.algebra.belt``).
Both make the same motion: the slack near the right plate curls into a loop, the loop swings over the
plate from the front to the back, and shrinks again.  Twist turns into the loop's writhe and back: the
4π belt ends flat, the 2π belt ends twisted the other way.  Below each belt, its frames along the belt
as a path on S³ in the two balls (Part II's picture, north ball q0 ≥ 0, south ball q0 < 0): the 4π
path is a loop through q = 1 that comes off the south ball; the 2π path always ends at q = −1.
"""

from functools import cache

import numpy as np

from pipeline.algebra import belt as belts
from pipeline.scene import Camera, Label, Stage, curve_tube, figure, marker, plate, ribbon
from scenes.part2._ball import ball_outline, hemisphere, signed_pieces, sphere_points, steady_camera

STEPS = 6
TIMES = np.linspace(0.0, 1.0, STEPS)
SAMPLES = 1201
WIDTH, THICKNESS = 0.22, 0.03
PLATE = dict(width=0.36, height=0.36, thickness=0.14)
# Belt origins (the left plate), in the world; each belt's two balls (north above south) stand under
# its right plate, clear of the hanging part and of the loop.
ORIGINS = {1: np.array([-6.0, 0.0, 0.0]), 2: np.array([0.3, 0.0, 0.0])}
BALL_RADIUS = 0.74
PATH_RADIUS = 0.045
BALL_AT = (np.array([4.66, 0.0, -1.86]), np.array([4.66, 0.0, -3.64]))
TITLE_Z = 2.05  # the belt's name above it; its twist and writhe under that
CAPTIONS = (
    "s = 0: slack belts between fixed plates, twisted by 2π and by 4π",
    "s = 0.2: twist curls up into a loop next to the right plate",
    "s = 0.4: the loop swings over the right plate, front to back",
    "s = 0.6: the loop has passed over the plate",
    "s = 0.8: the loop shrinks and takes twist with it",
    "s = 1: the starting shape again: 4π twist gone, 2π twist reversed",
)


@cache
def belt_state(step, full_turns):
    """The belt with `full_turns` full twists at s = 0 (1: the 2π belt, 2: the 4π belt), at this step."""
    return belts.belt(TIMES[step], full_turns, SAMPLES)


def balls(full_turns):
    """World centres of this belt's (north, south) balls."""
    o = ORIGINS[full_turns]
    return tuple(o + c for c in BALL_AT)


def frame_path(b, full_turns):
    """The belt's frame path in its two balls: [(world points (m, 3), sign of q0)] pieces.

    Where the belt is straight and untwisted (the neck at the right plate) its frame stands still, so
    repeated points are dropped: a path is drawn where it moves.
    """
    north, south = balls(full_turns)
    out = []
    for x, s in signed_pieces(b.q):
        keep = np.concatenate([[True], np.linalg.norm(np.diff(x, axis=0), axis=1) > 1e-9])
        out.append(((north if s >= 0 else south) + BALL_RADIUS * x[keep], s))
    return out


def _split_at_corners(pts, max_turn=np.pi / 3):
    """Cut a polyline where consecutive segments turn by more than `max_turn` (the frame path has a
    corner where the belt's curvature and twist rate jump, at the start of the loop); the pieces
    share the corner point."""
    seg = np.diff(pts, axis=0)
    seg /= np.linalg.norm(seg, axis=1, keepdims=True)
    cuts = np.flatnonzero(np.sum(seg[1:] * seg[:-1], axis=1) < np.cos(max_turn)) + 1
    bounds = np.concatenate([[0], cuts, [len(pts) - 1]])
    return [pts[a : b + 1] for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]


def belt_shapes(b, full_turns):
    """The ribbon (width along the frames' N column, faces two-toned) and the two fixed plates."""
    o = ORIGINS[full_turns]
    return [
        ribbon(o + b.points, b.frames, axis=1, width=WIDTH, thickness=THICKNESS, material="T", two_tone="B",
               name="belt"),
        plate(o, across=(0, 1, 0), up=(0, 0, 1), material="curve", name="plate", **PLATE),
        plate(o + [belts.SPAN, 0, 0], across=(0, 1, 0), up=(0, 0, 1), material="curve", name="plate", **PLATE),
    ]


def ball_shapes(b, full_turns):
    north, south = balls(full_turns)
    out = [ball_outline(north, BALL_RADIUS, equator="north", tube_radius=0.008),
           ball_outline(south, BALL_RADIUS, equator="south", tube_radius=0.008),
           marker(north, radius=0.04, material="marker"), marker(south, radius=0.04, material="marker")]
    for pts, sign in frame_path(b, full_turns):
        for piece in _split_at_corners(pts):
            out.append(curve_tube(piece, radius=PATH_RADIUS, material=hemisphere(sign), name="frame path"))
    end = north if b.q[-1, 0] > 0 else south
    out.append(marker(end, radius=0.09, material=hemisphere(b.q[-1, 0]), name="path end"))
    return out


@cache
def writhe(step):
    """Writhe of the belts' centre line (the same for both) closed by the fixed return path under
    the plates (``belts.closure``): twist + writhe is the linking number of the closed ribbon."""
    return belts.writhe(np.concatenate([belt_state(step, 2).points[::2], belts.closure()]))


@cache
def camera():
    """One view for every step: fitted to all steps' belts, the balls and the labels."""
    pts = [sphere_points(c, BALL_RADIUS) for k in ORIGINS for c in balls(k)]
    for k, o in ORIGINS.items():
        for step in range(STEPS):
            pts.append(o + belt_state(step, k).points[::4])
        north, south = balls(k)
        top = o + [belts.SPAN / 2, 0, TITLE_Z]
        pts.append(np.array([top - [1.9, 0, 0], top + [1.9, 0, 0], north + [BALL_RADIUS + 0.75, 0, 0],
                             south + [BALL_RADIUS + 0.8, 0, 0]]))
    return steady_camera(Camera.looking_at(target=(0, 0, -1.5), azimuth=-86, elevation=26, fov=30),
                         np.concatenate(pts))


def _number(x):
    """A signed number for a label: two decimals, a true minus sign, 0 for |x| < 0.005."""
    return "0" if abs(x) < 5e-3 else f"{x:.2f}".replace("-", "−")


# Sample budget: at final (1920x1080) its noisiest still is clean at 8 spp (mean FLIP 0.0195 estimated;
# 0.0157 at 16): bench/bench_clean.py --estimate --spp 8; README, Time to a clean slide.
@figure("part1/belt_trick", title="The belt trick: a 4π twist undoes, a 2π twist stays", steps=STEPS,
        samples={"final": 8})
def belt_trick(step):
    objects, labels = [], []
    wr = writhe(step)
    for k, name in ((1, "2π"), (2, "4π")):
        b = belt_state(step, k)
        objects += belt_shapes(b, k) + ball_shapes(b, k)
        o = ORIGINS[k]
        north, south = balls(k)
        total = int(round(b.turns + wr))
        top = o + [belts.SPAN / 2, 0, TITLE_Z]
        labels += [
            Label(f"{name} belt", at=top, size=0.95),
            Label(f"twist {_number(b.turns)} + writhe {_number(wr)} = {total}".replace("-", "−"), at=top - [0, 0, 0.45],
                  size=0.75),
            Label(r"$q=1$", at=north + [BALL_RADIUS + 0.45, 0, 0], colour="north", size=0.75),
            Label(r"$q=-1$", at=south + [BALL_RADIUS + 0.5, 0, 0], colour="south", size=0.75),
        ]
    return Stage(objects=objects, labels=labels, camera=camera(), caption=CAPTIONS[step])
