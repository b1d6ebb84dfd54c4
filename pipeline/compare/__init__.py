"""Image regression: compare renders with committed references under a calibrated rule."""

from pipeline.compare.rule import RULE, Comparison, Rule, compare_images, load_png

__all__ = ["RULE", "Comparison", "Rule", "compare_images", "load_png"]
