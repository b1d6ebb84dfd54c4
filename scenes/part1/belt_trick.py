"""The belt trick: rotations "want to be doubled" to get back where you started.

Two belts hang between fixed plates.  Their cross-section frames along the belt are
quaternion paths.  Left: a 2π twist, a path from 1 to −1, which no motion with fixed
ends undoes.  Right: a 4π twist, a closed loop on S³, shrunk step by step to the flat
belt along an explicit family of loops.
"""

import numpy as np

from pipeline.algebra import belt
from pipeline.scene import Camera, Label, Stage, disc, figure, quaternion, ribbon

STEPS = 6
HEIGHT = 2.4
SAMPLES = 161
U = np.linspace(0.0, 1.0, SAMPLES)
LEFT, RIGHT = np.array([-1.5, 0.0, 0.0]), np.array([1.5, 0.0, 0.0])
# Belt frame columns: T along the belt (z), then the belt's width (x), then its face normal (y).
BELT_AXES = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


def belt_paths(step):
    """The two belts' quaternion paths at this step: (2π path, 4π family member)."""
    s = step / (STEPS - 1)
    return belt.twist(U, turns=1.0), belt.shrinking_family(U, s)


def belt_shapes(base, q):
    frames = quaternion.to_matrix(q) @ BELT_AXES
    points = base + np.outer(U, [0.0, 0.0, HEIGHT]) + [0.0, 0.0, 0.25]
    return [
        ribbon(points, frames, axis=1, width=0.55, thickness=0.02, material="T", two_tone="B"),
        disc(base + [0, 0, 0.22], normal=(0, 0, 1), radius=0.45, thickness=0.05, material="ghost"),
        disc(base + [0, 0, 0.28 + HEIGHT], normal=(0, 0, 1), radius=0.45, thickness=0.05, material="ghost"),
    ]


@figure("part1/belt_trick", title="The belt trick: a 2π twist stays, a 4π twist undoes", steps=STEPS)
def belt_trick(step):
    q2, q4 = belt_paths(step)
    s = step / (STEPS - 1)
    top = HEIGHT + 0.62
    return Stage(
        objects=[belt_shapes(LEFT, q2), belt_shapes(RIGHT, q4)],
        labels=[
            Label("2π: from 1 to −1", at=LEFT + [0, 0, top]),
            Label("4π: a loop on S³", at=RIGHT + [0, 0, top]),
        ],
        camera=Camera.looking_at(target=(0, 0, 1.45), azimuth=-90, elevation=12),
        caption=f"s = {s:.1f}: plates fixed, the 4π loop shrinks to the flat belt; the 2π path cannot",
    )
