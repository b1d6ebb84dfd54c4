"""The palette keeps its meanings apart: CIEDE2000 distances between the colours that name things.

The colour difference is computed here, independently of the pipeline, from G. Sharma, W. Wu,
E. N. Dalal, "The CIEDE2000 color-difference formula: implementation notes, supplementary test
data, and mathematical observations", Color Res. Appl. 30 (2005) 21-30, and checked against the
paper's 34 published test pairs.
"""

import itertools

import numpy as np
import pytest

from pipeline import palette

# Sharma et al. 2005, Table 1: (L1, a1, b1, L2, a2, b2, ΔE00).
SHARMA_PAIRS = [
    (50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425),
    (50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615),
    (50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412),
    (50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669),
    (50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461),
    (50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065),
    (50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492),
    (50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977),
    (50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030),
    (50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000),
    (60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644),
    (63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630),
    (61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731),
    (35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645),
    (22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373),
    (36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146),
    (90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441),
    (90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381),
    (6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377),
    (2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082),
]

D65 = np.array([0.95047, 1.0, 1.08883])
SRGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                        [0.2126729, 0.7151522, 0.0721750],
                        [0.0193339, 0.1191920, 0.9503041]])


def lab_of_linear(rgb) -> np.ndarray:
    """Linear sRGB (..., 3) -> CIE L*a*b* (D65 white)."""
    xyz = np.asarray(rgb, float) @ SRGB_TO_XYZ.T / D65
    eps, kappa = 216 / 24389, 24389 / 27
    f = np.where(xyz > eps, np.cbrt(xyz), (kappa * xyz + 16) / 116)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], axis=-1)


def lab(hex_colour: str) -> np.ndarray:
    return lab_of_linear(palette.srgb_to_linear(hex_colour))


def delta_e2000(lab1, lab2) -> np.ndarray:
    """CIEDE2000 (kL = kC = kH = 1) between L*a*b* colours (..., 3), Sharma et al. 2005 eqs. (1)-(19)."""
    L1, a1, b1 = np.moveaxis(np.asarray(lab1, float), -1, 0)
    L2, a2, b2 = np.moveaxis(np.asarray(lab2, float), -1, 0)
    c_bar = (np.hypot(a1, b1) + np.hypot(a2, b2)) / 2
    g = 0.5 * (1 - np.sqrt(c_bar**7 / (c_bar**7 + 25.0**7)))
    a1p, a2p = (1 + g) * a1, (1 + g) * a2
    c1p, c2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360
    chroma0 = c1p * c2p == 0
    dh = h2p - h1p
    dh = np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh))
    dh = np.where(chroma0, 0.0, dh)
    dL, dC = L2 - L1, c2p - c1p
    dH = 2 * np.sqrt(c1p * c2p) * np.sin(np.radians(dh / 2))
    L_bar, c_bar_p = (L1 + L2) / 2, (c1p + c2p) / 2
    h_sum = h1p + h2p
    h_bar = np.where(np.abs(h1p - h2p) > 180, np.where(h_sum < 360, h_sum + 360, h_sum - 360), h_sum) / 2
    h_bar = np.where(chroma0, h_sum, h_bar)
    t = (1 - 0.17 * np.cos(np.radians(h_bar - 30)) + 0.24 * np.cos(np.radians(2 * h_bar))
         + 0.32 * np.cos(np.radians(3 * h_bar + 6)) - 0.20 * np.cos(np.radians(4 * h_bar - 63)))
    d_theta = 30 * np.exp(-(((h_bar - 275) / 25) ** 2))
    r_c = 2 * np.sqrt(c_bar_p**7 / (c_bar_p**7 + 25.0**7))
    s_l = 1 + 0.015 * (L_bar - 50) ** 2 / np.sqrt(20 + (L_bar - 50) ** 2)
    s_c = 1 + 0.045 * c_bar_p
    s_h = 1 + 0.015 * c_bar_p * t
    r_t = -np.sin(np.radians(2 * d_theta)) * r_c
    return np.sqrt((dL / s_l) ** 2 + (dC / s_c) ** 2 + (dH / s_h) ** 2 + r_t * (dC / s_c) * (dH / s_h))


def contrast_ratio(hex1: str, hex2: str) -> float:
    """WCAG 2 contrast ratio of two sRGB colours (relative luminance from linear RGB)."""
    y = sorted(float(np.dot(palette.srgb_to_linear(h), [0.2126, 0.7152, 0.0722])) for h in (hex1, hex2))
    return (y[1] + 0.05) / (y[0] + 0.05)


# ----------------------------------------------------------------------------------------------
# the oracle


def test_delta_e2000_reproduces_sharmas_test_pairs():
    data = np.array(SHARMA_PAIRS)
    got = delta_e2000(data[:, :3], data[:, 3:6])
    np.testing.assert_allclose(got, data[:, 6], atol=5e-5)
    np.testing.assert_allclose(delta_e2000(data[:, 3:6], data[:, :3]), got, atol=1e-12)  # symmetric


def test_lab_conversion_matches_known_srgb_primaries():
    # CIE L*a*b* (D65) of the sRGB primaries and white, as published by e.g. Lindbloom's calculator.
    np.testing.assert_allclose(lab("#ffffff"), [100.0, 0.0, 0.0], atol=2e-3)
    np.testing.assert_allclose(lab("#ff0000"), [53.24, 80.09, 67.20], atol=0.02)
    np.testing.assert_allclose(lab("#00ff00"), [87.73, -86.18, 83.18], atol=0.02)
    np.testing.assert_allclose(lab("#0000ff"), [32.30, 79.19, -107.86], atol=0.02)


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
    mine = lab_of_linear(FRAMINGS[framing])
    for name, colour in MEANINGS.items():
        if name != framing:
            de = float(delta_e2000(mine, lab_of_linear(colour)))
            assert de >= 20.0, f"{framing} vs {name}: ΔE2000 {de:.1f}"


@pytest.mark.parametrize("name", sorted(MEANINGS))
def test_meaning_colours_stand_out_from_the_studio_backdrop(name):
    """Tubes and arrows in these colours are clearly off the warm white floor and the glass tint."""
    mine = lab_of_linear(MEANINGS[name])
    for backdrop in (palette.FLOOR, palette.GLASS_TINT):
        assert float(delta_e2000(mine, lab_of_linear(backdrop))) >= 25.0


def test_text_shades_are_readable_and_keep_their_meanings_apart():
    """Label shades: WCAG contrast >= 4.5 on the floor (normal-size text, AA), at ΔE2000 >= 15 from
    every other meaning's label shade, and darker than their surface colour (a shade, not a new hue:
    within 30 ΔE2000 of it; darkening the light gold to a readable shade
    costs 28)."""
    floor = palette.to_hex(palette.FLOOR)
    for name, colour in MEANINGS.items():
        text = palette.TEXT[name]
        assert contrast_ratio(text, floor) >= 4.5, name
        assert lab(text)[0] < lab_of_linear(colour)[0], name
        assert float(delta_e2000(lab(text), lab_of_linear(colour))) <= 30.0, name
    for a, b in itertools.combinations(MEANINGS, 2):
        de = float(delta_e2000(lab(palette.TEXT[a]), lab(palette.TEXT[b])))
        assert de >= 15.0, f"label shades {a} and {b}: ΔE2000 {de:.1f}"
