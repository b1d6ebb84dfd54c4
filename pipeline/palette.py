"""The deck's palette and material vocabulary, in one place (docs/design.md §3).

Pure data with no dependencies, so every layer (geometry, render, scenes) names
colours the same way.  Colours are *linear* RGB in [0, 1] (Mitsuba's working
space); the sRGB curve is applied only when a PNG is written.

Meaning is fixed across the deck:
    T red, N green, B blue: the first, second and third columns of a frame R(q)
    (on a surface, [e1 e2 N], so the surface normal is the blue third column);
    northern hemisphere (q0 >= 0) warm orange, southern (q0 < 0) cool cyan;
    rotation axis gold, angles magenta;
    framings of a curve: Frenet brown, parallel transport teal, geodesic
    reference rose, optimal violet -- each at CIEDE2000 >= 20 from every axis,
    hemisphere, axis and angle colour and from each other, so a framing's tube
    never reads as an axis, a hemisphere or another framing
    (tests/test_palette.py checks it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

RGB = tuple[float, float, float]


def srgb_decode(c: float) -> float:
    """One sRGB-encoded channel in [0, 1] -> linear (the IEC 61966-2-1 curve)."""
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def linear_to_srgb(x):
    """Linear values (any shape, numpy) -> sRGB-encoded values in [0, 1], clipped first."""
    import numpy as np

    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def srgb_to_linear(hex_colour: str) -> RGB:
    """'#rrggbb' (sRGB, as designers pick colours) -> linear RGB triple."""
    h = hex_colour.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"colour must be '#rrggbb', got {hex_colour!r}")
    r, g, b = (srgb_decode(int(h[i : i + 2], 16) / 255.0) for i in range(0, 6, 2))
    return (r, g, b)


def to_hex(linear) -> str:
    """Linear RGB triple -> '#rrggbb' (sRGB), the inverse of `srgb_to_linear` up to rounding."""
    return "#" + "".join(f"{round(float(c) * 255):02x}" for c in linear_to_srgb(linear))


# Label text: darker sRGB shades of the colours above, readable on the light studio backdrop.
# `Label(colour=...)` takes these names (or an explicit '#rrggbb').
TEXT: dict[str, str] = {
    "T": "#a8200f", "N": "#1d7a45", "B": "#1f4f9e",
    "axis": "#856600", "angle": "#9c1046",
    "north": "#a85200", "south": "#00728f",
    "frenet": "#5e4028", "parallel": "#00594e", "geodesic": "#b23c8c", "optimal": "#7422b8",
    "ink": "#1a1a1a", "grey": "#555555", "curve": "#3a3a44",
    "vector": "#3a3a48", "image": "#5e2a80", "midway": "#8a5aa3", "mirror": "#3c6496",
}


def text_colour(colour: str) -> str:
    """A label colour: a `TEXT` name ("T", "north", ...) or '#rrggbb' -> '#rrggbb'."""
    if colour in TEXT:
        return TEXT[colour]
    h = str(colour)
    if len(h) == 7 and h[0] == "#" and all(c in "0123456789abcdefABCDEF" for c in h[1:]):
        return h
    raise ValueError(f"label colour must be a palette text name ({', '.join(TEXT)}) or '#rrggbb', got {colour!r}")


# Frame axes.
T = srgb_to_linear("#d7301f")  # tangent: red
N = srgb_to_linear("#2ca25f")  # normal: green
B = srgb_to_linear("#2b6cd4")  # binormal: blue

# Hemispheres of S^3.
NORTH = srgb_to_linear("#f28e2b")  # q0 >= 0: warm orange
SOUTH = srgb_to_linear("#4aa3c8")  # q0 < 0: cool cyan-blue

# Framings of a curve.
FRENET = srgb_to_linear("#7a4a10")  # brown
PARALLEL = srgb_to_linear("#00695c")  # teal
GEODESIC = srgb_to_linear("#f47aa8")  # rose
OPTIMAL = srgb_to_linear("#8f2bd9")  # violet

# Neutrals and accents.
AXIS = srgb_to_linear("#e8b62c")  # rotation axis n-hat: gold
ANGLE = srgb_to_linear("#c2185b")  # angle arcs theta: magenta
CURVE = srgb_to_linear("#5a5a66")  # a plain curve: slate
GHOST = srgb_to_linear("#9a9a9a")  # reference / identity objects
MARKER = srgb_to_linear("#202020")  # points
FLOOR = srgb_to_linear("#f2f0ec")  # warm white studio floor
GLASS_TINT = srgb_to_linear("#dfeaf5")  # spheres and balls


@dataclass(frozen=True)
class Material:
    """How a surface looks, independent of any renderer.

    kind:
        "plastic" - rough plastic, the default for tubes, arrows, markers;
        "matte"   - diffuse;
        "glass"   - a solid dielectric ball (needs deep paths);
        "shell"   - a thin translucent shell (spheres drawn around things);
        "metal"   - rough conductor.
    colour: linear RGB.  opacity < 1 makes the surface partly see-through
    (used for ghosts and shells).
    """

    kind: str = "plastic"
    colour: RGB = CURVE
    roughness: float = 0.25
    opacity: float = 1.0

    KINDS = ("plastic", "matte", "glass", "shell", "metal")

    def __post_init__(self):
        if self.kind not in self.KINDS:
            raise ValueError(f"unknown material kind {self.kind!r}; expected one of {self.KINDS}")
        if len(self.colour) != 3 or not all(0.0 <= c <= 1.0 for c in self.colour):
            raise ValueError(f"colour must be 3 linear RGB values in [0, 1], got {self.colour!r}")
        if not 0.0 < self.opacity <= 1.0:
            raise ValueError(f"opacity must be in (0, 1], got {self.opacity}")

    def with_colour(self, colour: RGB) -> Material:
        return replace(self, colour=tuple(colour))


MATERIALS: dict[str, Material] = {
    "T": Material("plastic", T),
    "N": Material("plastic", N),
    "B": Material("plastic", B),
    "north": Material("plastic", NORTH),
    "south": Material("plastic", SOUTH),
    "frenet": Material("plastic", FRENET),
    "parallel": Material("plastic", PARALLEL),
    "geodesic": Material("plastic", GEODESIC),
    "optimal": Material("plastic", OPTIMAL),
    "axis": Material("plastic", AXIS, roughness=0.2),
    "angle": Material("plastic", ANGLE),
    "curve": Material("plastic", CURVE),
    "marker": Material("plastic", MARKER, roughness=0.3),
    "ghost": Material("plastic", GHOST, roughness=0.4, opacity=0.35),
    "glass": Material("glass", GLASS_TINT, roughness=0.0),
    "shell": Material("shell", GLASS_TINT, roughness=0.1, opacity=0.18),
    "matte": Material("matte", FLOOR),
}


def material(spec: str | Material) -> Material:
    """Resolve a palette name or pass a Material through; unknown names list the known ones."""
    if isinstance(spec, Material):
        return spec
    try:
        return MATERIALS[spec]
    except KeyError:
        raise ValueError(
            f"unknown material {spec!r}; known names: {', '.join(sorted(MATERIALS))}"
        ) from None
