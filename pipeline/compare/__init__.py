"""Image regression: compare renders with committed references under a calibrated rule."""

from pipeline.compare.rule import RULE, TIGHT, Comparison, Rule, compare_images, flip_linear, load_png, rule_for

__all__ = ["RULE", "TIGHT", "Comparison", "Rule", "compare_images", "flip_linear", "load_png", "rule_for"]
