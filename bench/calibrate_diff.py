"""Calibrate the image-diff rule on the noise floor: every figure and step at the ci preset,
rendered with its standard seed and with another seed, compared under the metrics of
pipeline.compare.rule.  Prints per-image numbers, the worst of each, and whether the current
RULE has a margin above them.  (A benchmark-style script, not a test: it takes minutes.)

    .venv/bin/python bench/calibrate_diff.py [patterns...]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pipeline.compare.rule import RULE, metrics  # noqa: E402
from pipeline.executor import seed_of
from pipeline.figures import discover  # noqa: E402
from pipeline.presets import get_preset  # noqa: E402
from pipeline.render import render_image  # noqa: E402

SEED_OFFSET = 104729


def main(patterns: list[str]) -> int:
    reg = discover()
    preset = get_preset("ci")
    rows = []
    t0 = time.perf_counter()
    for spec in reg.select(patterns or None):
        for step in range(spec.steps):
            stage = spec.stage(step)
            a, _, _ = render_image(stage, preset, seed_of(spec.id, step), spec.image_title(step))
            b, _, _ = render_image(stage, preset, seed_of(spec.id, step) + SEED_OFFSET, spec.image_title(step))
            m, _ = metrics(a, b, RULE.pixel_tol)
            rows.append((f"{spec.id} step {step + 1}", m))
            print(f"{rows[-1][0]:44s} FLIP mean {m['flip_mean']:.4f}  p99.9 {m['flip_p999']:.3f}  "
                  f"share>{RULE.pixel_tol} {100 * m['share']:.3f}%  max {m['max_abs']}", flush=True)
    worst = {k: max(m[k] for _, m in rows) for k in ("flip_mean", "flip_p999", "share", "max_abs")}
    print(f"\n{len(rows)} images in {time.perf_counter() - t0:.0f}s")
    print(f"noise floor (worst over images): FLIP mean {worst['flip_mean']:.4f}, p99.9 {worst['flip_p999']:.3f}, "
          f"share {100 * worst['share']:.3f}%, max |diff| {worst['max_abs']}")
    print(f"rule: FLIP mean <= {RULE.flip_mean}, p99.9 <= {RULE.flip_p999}, share <= {100 * RULE.share:.3f}%")
    margins = {"flip_mean": RULE.flip_mean / max(worst["flip_mean"], 1e-9),
               "flip_p999": RULE.flip_p999 / max(worst["flip_p999"], 1e-9),
               "share": RULE.share / max(worst["share"], 1e-9)}
    print("margins (rule / worst noise): " + ", ".join(f"{k} {v:.1f}x" for k, v in margins.items()))
    return 0 if all(v > 1.0 for v in margins.values()) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
