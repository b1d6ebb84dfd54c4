"""Animation: θ runs from 0 to 4π about n̂ and q(θ) = (cos θ/2, n̂ sin θ/2) travels through both balls.

The frame R(q(θ)) turns about n̂ on the left while its point sin(θ/2) n̂ leaves the centre of the
northern ball (q = 1), reaches its boundary at θ = π, crosses to the southern ball (q0 < 0) through
its centre q = −1 at θ = 2π, back to the boundary at 3π, and home to q = 1 at 4π: one turn of the
frame (2π) is half the journey.  The trail is four pieces, one per quarter [kπ, (k+1)π], each grown
with a fixed vertex count, so every frame has the same scene structure (docs/design.md §5).
Stills and scene helpers come from `rotation_line` (the still figure); nothing of it is changed here.
"""

import numpy as np

from pipeline.scene import (
    Label,
    Stage,
    arrow,
    curve_tube,
    figure,
    growing_segment,
    marker,
    motion_frame,
    quaternion,
    steady_arc,
    triad,
)

from ._ball import ball_outline, dashed, hemisphere, unit
from .rotation_line import AXIS, NORTH_C, PITCH, SOUTH_C, STILL_CAMERA, TRIAD_AT, TRIAD_LEN, centre

FRAMES = 120
TURNS = 4 * np.pi
# The quarters of the journey: [kπ, (k+1)π] and the sign of q0 on each (north, south, south, north).
QUARTERS = [(k * np.pi, (k + 1) * np.pi, 1.0 if k in (0, 3) else -1.0) for k in range(4)]


def theta_of(t: float) -> float:
    """θ = 4π t."""
    return TURNS * float(t)


def ball_point(theta: float, sign: float) -> np.ndarray:
    """Where q(θ) is drawn: the vector part n̂ sin(θ/2), in the ball of the sign of q0."""
    return centre(sign) + quaternion.from_axis_angle(AXIS, theta)[1:]


def trail(theta: float) -> list[tuple[np.ndarray, float]]:
    """The four quarter pieces of the trail at angle θ: [(points (48, 3), sign of q0)]."""
    out = []
    for lo, hi, s in QUARTERS:
        def curve(u, s=s):
            return centre(s) + quaternion.from_axis_angle(AXIS, u)[:, 1:]
        out.append((growing_segment(curve, lo, hi, theta), s))
    return out


def current_sign(theta: float) -> float:
    """The sign of q0 = cos(θ/2) (north ≥ 0), as the ball the point is drawn in."""
    return 1.0 if np.cos(theta / 2) >= 0 else -1.0


STILLS = (0.25, 0.75)  # the stills: θ = π (the first crossing) and 3π


# Sample budget: at draft its noisiest still is clean at 25 spp (mean FLIP 0.0187 estimated) and not at 16
# (0.0209): bench/bench_clean.py --estimate --find-budget --lower; README, Time to a clean slide.
@figure("part2/rotation_line_motion", title="θ from 0 to 4π: the frame turns, its point crosses both balls",
        steps=2, frames=FRAMES, fps=30,
        samples={"draft": 25})
def rotation_line_motion(step=None, *, t=None):
    return motion_frame(_stage, STILLS, step, t)


def _stage(t):
    theta = theta_of(t)
    q = quaternion.from_axis_angle(AXIS, theta)
    frame = quaternion.to_matrix(q)
    sign = current_sign(theta)
    objects = [ball_outline(NORTH_C, equator="north", tube_radius=0.012),
               ball_outline(SOUTH_C, equator="south", tube_radius=0.012)]
    for c in (NORTH_C, SOUTH_C):
        objects += [dashed(c - AXIS, c + AXIS, dashes=14, radius=0.013),
                    marker(c, radius=0.05, material="marker"),
                    marker(c + AXIS, radius=0.04, material="marker"), marker(c - AXIS, radius=0.04, material="marker")]
    for pts, s in trail(theta):
        objects.append(curve_tube(pts, radius=0.032, material=hemisphere(s), name="trail"))
    objects.append(marker(ball_point(theta, sign), radius=0.085, material=hemisphere(sign), name="current"))
    start = unit(np.cross(AXIS, [0.0, 1.0, 0.0]))
    arc_c = TRIAD_AT + 0.3 * AXIS
    objects += [
        triad(np.eye(3), origin=TRIAD_AT, length=TRIAD_LEN, style="ghost", radius=0.018),
        triad(frame, origin=TRIAD_AT, length=TRIAD_LEN, radius=0.028),
        arrow(TRIAD_AT - 0.9 * AXIS, TRIAD_AT + 1.45 * AXIS, radius=0.018, material="axis"),
        *steady_arc(AXIS, theta, radius=0.36, start=start, center=arc_c, pitch=PITCH),
    ]
    labels = [
        Label(r"$\hat{\mathbf{n}}$", at=TRIAD_AT + 1.62 * AXIS, colour="axis"),
        Label(r"$\hat{\mathbf{T}}$", at=TRIAD_AT + 1.15 * TRIAD_LEN * frame[:, 0], colour="T", size=0.8),
        Label(r"$\hat{\mathbf{N}}$", at=TRIAD_AT + 1.15 * TRIAD_LEN * frame[:, 1], colour="N", size=0.8),
        Label(r"$\hat{\mathbf{B}}$", at=TRIAD_AT + 1.15 * TRIAD_LEN * frame[:, 2], colour="B", size=0.8),
        Label(r"$q=1$", at=NORTH_C + (0.3, 0, -0.16), colour="north", size=0.75),
        Label(r"$q=-1$", at=SOUTH_C + (0.34, 0, -0.16), colour="south", size=0.75),
        Label(r"north: $q_0\geq 0$", at=NORTH_C + (0, 0, -1.35), colour="north", size=0.85),
        Label(r"south: $q_0<0$", at=SOUTH_C + (0, 0, -1.35), colour="south", size=0.85),
    ]
    where = "northern" if sign >= 0 else "southern"
    return Stage(objects=objects, labels=labels, camera=STILL_CAMERA,
                 caption=f"θ = {theta / np.pi:.2f}π: q = (cos θ/2, n̂ sin θ/2) is in the {where} ball")
