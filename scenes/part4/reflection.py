"""Reflection in Clifford algebra: the mirror ⊥ n sends x to −n x n.

In Cl(3,0) a unit vector n squares to 1, and the sandwich −n x n reverses the part of x along n
and keeps the part in the mirror: x − 2(x·n) n, the Householder reflection.
"""

import numpy as np

from pipeline.algebra import clifford
from pipeline.scene import Camera, Label, Stage, arrow, curve_tube, disc, figure, marker

from ._common import IMAGE, MIRROR_M, coords, unit, vec

NORMAL = unit([1.0, -0.6, 0.15])  # the mirror's unit normal n
X = np.array([0.65, -0.3, 1.15])  # the vector reflected
MIRROR_RADIUS = 1.05


def reflected():
    """−n x n computed in Cl(3,0) (clifford.reflect), as coordinates."""
    return coords(clifford.reflect(vec(X), vec(NORMAL)))


@figure("part4/reflection", title="Reflection: the mirror ⊥ n sends x to −n x n")
def reflection():
    r = reflected()
    foot = X - (X @ NORMAL) * NORMAL  # where the segment x → −nxn crosses the mirror
    centre = 0.55 * foot  # the plate is drawn around the vectors; the mirror is its whole plane
    return Stage(
        objects=[
            disc(centre, normal=NORMAL, radius=MIRROR_RADIUS, thickness=0.015, material=MIRROR_M),
            arrow((0, 0, 0), 0.75 * NORMAL, radius=0.024, material="axis"),
            arrow((0, 0, 0), X, radius=0.03, material="curve"),
            arrow((0, 0, 0), r, radius=0.03, material=IMAGE),
            curve_tube(np.array([X, r]), radius=0.01, material="ghost"),
            marker(foot, radius=0.035),
        ],
        labels=[
            Label(r"$\mathbf{x}$", at=X + 0.16 * unit(X), colour="vector"),
            Label(r"$\mathbf{n}$", at=0.92 * NORMAL, colour="axis"),
            Label(r"$-\mathbf{n}\mathbf{x}\mathbf{n}$", at=r + 0.22 * unit(r), colour="image"),
            Label("mirror ⊥ n", at=centre - 0.8 * MIRROR_RADIUS * unit(foot), colour="mirror", size=0.8),
        ],
        camera=Camera.looking_at(target=(0.0, 0, 0.3), azimuth=-95, elevation=12),
        caption="−n x n = x − 2(x·n) n: the part along n flips, the part in the mirror stays",
    )
