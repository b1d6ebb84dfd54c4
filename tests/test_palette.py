"""The palette keeps its meanings apart: CIEDE2000 distances between the colours that name things.

The colour difference is the lint's CIEDE2000 (`pipeline.lint.delta_e2000`), which tests/lint checks
against the 34 published test pairs of G. Sharma, W. Wu, E. N. Dalal, Color Res. Appl. 30 (2005) 21-30.
"""

import itertools

import numpy as np
import pytest

from pipeline import palette
from pipeline.lint import delta_e2000, linear_rgb_to_lab  # checked against Sharma et al. in tests/lint


def lab(hex_colour: str) -> np.ndarray:
    return linear_rgb_to_lab(palette.srgb_to_linear(hex_colour))


def contrast_ratio(hex1: str, hex2: str) -> float:
    """WCAG 2 contrast ratio of two sRGB colours (relative luminance from linear RGB)."""
    y = sorted(float(np.dot(palette.srgb_to_linear(h), [0.2126, 0.7152, 0.0722])) for h in (hex1, hex2))
    return (y[1] + 0.05) / (y[0] + 0.05)



# ----------------------------------------------------------------------------------------------
# the palette

AXES = {"T": palette.T, "N": palette.N, "B": palette.B}
HEMISPHERES = {"north": palette.NORTH, "south": palette.SOUTH}
ACCENTS = {"axis": palette.AXIS, "angle": palette.ANGLE}
FRAMINGS = {"frenet": palette.FRENET, "parallel": palette.PARALLEL, "geodesic": palette.GEODESIC,
            "optimal": palette.OPTIMAL}
MEANINGS = {**AXES, **HEMISPHERES, **ACCENTS, **FRAMINGS}


@pytest.mark.parametrize("framing", sorted(FRAMINGS))
def test_framing_colours_differ_from_every_other_meaning(framing):
    """A framing's tube never reads as a frame axis, a hemisphere, the axis gold, the angle magenta
    or another framing: CIEDE2000 >= 20 from each."""
    mine = linear_rgb_to_lab(FRAMINGS[framing])
    for name, colour in MEANINGS.items():
        if name != framing:
            de = float(delta_e2000(mine, linear_rgb_to_lab(colour)))
            assert de >= 20.0, f"{framing} vs {name}: ΔE2000 {de:.1f}"


@pytest.mark.parametrize("name", sorted(MEANINGS))
def test_meaning_colours_stand_out_from_the_studio_backdrop(name):
    """Tubes and arrows in these colours are clearly off the warm white floor and the glass tint."""
    mine = linear_rgb_to_lab(MEANINGS[name])
    for backdrop in (palette.FLOOR, palette.GLASS_TINT):
        assert float(delta_e2000(mine, linear_rgb_to_lab(backdrop))) >= 25.0


def test_text_shades_are_readable_and_keep_their_meanings_apart():
    """Label shades: WCAG contrast >= 4.5 on the floor (normal-size text, AA), at ΔE2000 >= 15 from
    every other meaning's label shade, and darker than their surface colour (a shade, not a new hue:
    within 30 ΔE2000 of it; darkening the light gold to a readable shade
    costs 28)."""
    floor = palette.to_hex(palette.FLOOR)
    for name, colour in MEANINGS.items():
        text = palette.TEXT[name]
        assert contrast_ratio(text, floor) >= 4.5, name
        assert lab(text)[0] < linear_rgb_to_lab(colour)[0], name
        assert float(delta_e2000(lab(text), linear_rgb_to_lab(colour))) <= 30.0, name
    for a, b in itertools.combinations(MEANINGS, 2):
        de = float(delta_e2000(lab(palette.TEXT[a]), lab(palette.TEXT[b])))
        assert de >= 15.0, f"label shades {a} and {b}: ΔE2000 {de:.1f}"
