"""Reflection in Clifford algebra: the mirror ⊥ n sends x to −n x n.

In Cl(3,0) a unit vector n squares to 1, and the sandwich −n x n reverses the part of x along n
and keeps the part in the mirror: x = (x·n) n + (x − (x·n) n) goes to −(x·n) n + (x − (x·n) n),
x − 2(x·n) n, the Householder reflection.  The figure draws that split: the part in the mirror from 0
to the foot of x on the mirror, and the part along n from the foot to x and, flipped, to −n x n.
The normal leans towards the camera so the mirror is seen well open.
"""

import numpy as np

from pipeline.algebra import clifford
from pipeline.scene import Camera, Label, Stage, arrow, disc, figure

from ._common import IMAGE, MIRROR_M, coords, unit, vec

VIEW_AZIMUTH, VIEW_ELEVATION = -90.0, 14.0
_AZ, _EL = np.radians(VIEW_AZIMUTH), np.radians(VIEW_ELEVATION)
_TOWARDS = np.array([np.cos(_EL) * np.cos(_AZ), np.cos(_EL) * np.sin(_AZ), np.sin(_EL)])
_RIGHT = unit(np.cross(-_TOWARDS, [0.0, 0.0, 1.0]))
_UP = np.cross(_RIGHT, -_TOWARDS)
NORMAL = unit(0.84 * _RIGHT + 0.5 * _TOWARDS + 0.1 * _UP)  # the mirror's unit normal n
IN_MIRROR = unit(_UP - (_UP @ NORMAL) * NORMAL - 0.25 * np.cross(NORMAL, _UP))  # a direction in the mirror
ALONG, ACROSS = 1.5, 0.55  # x = ALONG n + ACROSS IN_MIRROR
X = ALONG * NORMAL + ACROSS * IN_MIRROR  # the vector reflected
MIRROR_RADIUS = 0.62


def reflected():
    """−n x n computed in Cl(3,0) (clifford.reflect), as coordinates."""
    return coords(clifford.reflect(vec(X), vec(NORMAL)))


def split():
    """(part along n, part in the mirror) of x: ((x·n) n, x − (x·n) n)."""
    along = (X @ NORMAL) * NORMAL
    return along, X - along


@figure("part4/reflection", title="Reflection: the mirror ⊥ n sends x to −n x n", samples={"draft": 25})
def reflection():
    r = reflected()
    along, foot = split()
    centre = 0.5 * foot  # the plate is drawn around the vectors; the mirror is its whole plane
    side = np.cross(NORMAL, unit(foot))  # in the mirror, across the foot
    return Stage(
        objects=[
            disc(centre, normal=NORMAL, radius=MIRROR_RADIUS, thickness=0.015, material=MIRROR_M),
            arrow((0, 0, 0), 0.75 * NORMAL, radius=0.024, material="axis"),
            arrow((0, 0, 0), X, radius=0.03, material="curve"),
            arrow((0, 0, 0), r, radius=0.03, material=IMAGE),
            arrow((0, 0, 0), foot, radius=0.018, material="marker"),
            arrow(foot, X, radius=0.016, material="axis"),
            arrow(foot, r, radius=0.016, material="axis"),
        ],
        labels=[
            Label(r"$\mathbf{x}$", at=X + 0.18 * _RIGHT, colour="vector"),
            Label(r"$\mathbf{n}$", at=0.92 * NORMAL, colour="axis"),
            Label(r"$-\mathbf{n}\mathbf{x}\mathbf{n}$", at=r - 0.3 * _RIGHT, colour="image"),
            Label(r"$(\mathbf{x}\cdot\mathbf{n})\,\mathbf{n}$", at=foot + 0.5 * along + 0.17 * _UP,
                  colour="axis", size=0.85),
            Label(r"$-(\mathbf{x}\cdot\mathbf{n})\,\mathbf{n}$", at=foot - 0.5 * along + 0.17 * _UP,
                  colour="axis", size=0.85),
            Label(r"$\mathbf{x} - (\mathbf{x}\cdot\mathbf{n})\,\mathbf{n}$", at=0.45 * foot + 0.4 * _RIGHT,
                  colour="ink", size=0.85),
            Label("mirror ⊥ n", at=centre - 0.95 * MIRROR_RADIUS * unit(foot) + 0.3 * side, colour="mirror",
                  size=0.85),
        ],
        camera=Camera.looking_at(target=(0.0, 0, 0.3), azimuth=VIEW_AZIMUTH, elevation=VIEW_ELEVATION),
        caption="−n x n = x − 2(x·n) n: the part along n flips, the part in the mirror stays",
    )
