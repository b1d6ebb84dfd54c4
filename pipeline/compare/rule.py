"""The image-diff rules: FLIP plus a two-part per-pixel test, in two tiers.

- `TIGHT`, for a render of the same Mitsuba variant as the references: same variant, seed and preset
  give bit-identical pixels (measured: Dr.Jit thread counts 1 and 2, separate processes, 16 images
  incl. glass shells: every pixel equal), so any visible change fails.
- `RULE` (loose), for another variant (the scalar fallback renders other noise): calibrated on the noise
  between two seeds; the regression report warns that it is in use.

An image passes when all of these hold (thresholds in `RULE`, measured in
bench/calibrate_diff.py and written in the README):
- mean FLIP error (NVIDIA's perceptual metric) <= flip_mean;
- the 99.9th percentile of the FLIP map <= flip_p999 (a small object removed or moved
  is a local error that a mean dilutes);
- the share of pixels whose largest channel difference exceeds `pixel_tol` (of 255)
  is <= `share`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Rule:
    flip_mean: float
    flip_p999: float
    pixel_tol: int
    share: float

    def check(self, m: dict) -> list[str]:
        """Reasons the metrics fail the rule (empty when they pass)."""
        out = []
        if m["flip_mean"] > self.flip_mean:
            out.append(f"mean FLIP {m['flip_mean']:.4f} > {self.flip_mean}")
        if m["flip_p999"] > self.flip_p999:
            out.append(f"FLIP p99.9 {m['flip_p999']:.3f} > {self.flip_p999}")
        if m["share"] > self.share:
            out.append(f"{100 * m['share']:.2f}% of pixels differ by > {self.pixel_tol}/255 "
                       f"(limit {100 * self.share:.2f}%)")
        return out


# Calibrated with bench/calibrate_diff.py: every figure and step at the ci preset rendered with two
# seeds (74 images).  Worst noise floor: mean FLIP 0.041, FLIP p99.9 0.278, 1.58% of pixels over
# 24/255.  Planted changes (tests/compare/test_rule.py) reach FLIP p99.9 0.76-0.87.  Thresholds sit
# 1.6-1.9x above the noise floor and below every planted change.
RULE = Rule(flip_mean=0.07, flip_p999=0.45, pixel_tol=24, share=0.03)

# Same variant as the references.  Same-seed variation measured 0 (see the module docstring); the
# thresholds admit a few antialiased text pixels.  Planted changes that the loose rule passes fail
# here (tests/compare/test_rule.py): the key light 10 degrees lower (mean FLIP 0.023-0.041) and the
# T red 8% darker (0.03-0.18% of pixels off by > 4/255, FLIP p99.9 0.045-0.10).
TIGHT = Rule(flip_mean=0.001, flip_p999=0.02, pixel_tol=4, share=0.0001)


def rule_for(variant: str, reference_variant: str | None) -> tuple[Rule, str | None]:
    """The rule for renders of `variant` against references of `reference_variant`, and a warning
    when the loose rule has to be used."""
    if reference_variant is not None and variant == reference_variant:
        return TIGHT, None
    return RULE, (f"renders use {variant} but the references were made with {reference_variant or 'an unknown variant'}"
                  ": comparing with the loose rule calibrated on the noise between seeds")


@dataclass
class Comparison:
    metrics: dict
    reasons: list[str]
    flip_map: np.ndarray = field(repr=False)
    diff: np.ndarray = field(repr=False)

    @property
    def passed(self) -> bool:
        return not self.reasons


def load_png(path) -> np.ndarray:
    """An image as (H, W, 3) uint8."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def metrics(ref: np.ndarray, new: np.ndarray, pixel_tol: int) -> tuple[dict, np.ndarray]:
    import flip_evaluator

    if ref.shape != new.shape:
        raise ValueError(f"image sizes differ: reference {ref.shape[1]}x{ref.shape[0]}, "
                         f"new {new.shape[1]}x{new.shape[0]}")
    flip_map, mean, _ = flip_evaluator.evaluate(
        ref.astype(np.float32) / 255.0, new.astype(np.float32) / 255.0, "LDR", applyMagma=False
    )
    flip_map = np.asarray(flip_map, dtype=np.float32).reshape(ref.shape[:2])
    absdiff = np.abs(ref.astype(np.int16) - new.astype(np.int16)).max(axis=-1)
    m = {
        "flip_mean": float(mean),
        "flip_p999": float(np.quantile(flip_map, 0.999)),
        "share": float(np.mean(absdiff > pixel_tol)),
        "max_abs": int(absdiff.max()),
    }
    return m, flip_map


def flip_linear(ref: np.ndarray, test: np.ndarray) -> float:
    """Mean FLIP (LDR) of two linear-RGB renders, (H, W, 3+) float, after clipping to [0, 1] and the sRGB
    curve: how far `test` is from `ref` as a slide shows it (the benches' "clean" is <= 0.02)."""
    import flip_evaluator

    from pipeline.palette import linear_to_srgb

    if ref.shape[:2] != test.shape[:2]:
        raise ValueError(f"image sizes differ: reference {ref.shape[1]}x{ref.shape[0]}, "
                         f"test {test.shape[1]}x{test.shape[0]}")
    r = np.asarray(linear_to_srgb(np.clip(ref[..., :3], 0, 1)), np.float32)
    t = np.asarray(linear_to_srgb(np.clip(test[..., :3], 0, 1)), np.float32)
    return float(flip_evaluator.evaluate(r, t, "LDR")[1])


def compare_images(ref: np.ndarray, new: np.ndarray, rule: Rule = RULE) -> Comparison:
    """Compare two sRGB uint8 images under `rule`."""
    m, flip_map = metrics(ref, new, rule.pixel_tol)
    diff = np.abs(ref.astype(np.int16) - new.astype(np.int16)).astype(np.uint8)
    return Comparison(m, rule.check(m), flip_map, diff)
