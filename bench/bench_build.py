"""Build benchmark: a no-op `make figures` (everything cached) and a `final` slide's time split.

Prints, never asserts.  Targets (issue: render/build): no-op build <= 2 s; a final 1920x1080
slide of part1/euler_axis <= 60 s with render + denoise >= 90 % of its total.

    .venv/bin/python bench/bench_build.py [--skip-final]
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def noop_build(quality: str) -> float:
    cmd = [sys.executable, "-m", "pipeline", "build", "-q", quality, "--no-progress"]
    subprocess.run(cmd, cwd=ROOT, check=False, capture_output=True)  # warm: render what is stale
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        best = min(best, time.perf_counter() - t0)
    last = (r.stderr.strip().splitlines() or [""])[-2:]
    print(f"  {' '.join(last)}")
    return best


def final_split(fig_id: str = "part1/euler_axis") -> None:
    """A `final` slide's time split, as in a batch build: step 1 warms the process (imports, fonts,
    kernel compiles for this resolution), step 2 is measured; both are printed."""
    from pipeline.executor import Builder
    from pipeline.figures import discover
    from pipeline.presets import get_preset

    spec = discover().figures[fig_id]
    with tempfile.TemporaryDirectory() as tmp:
        b = Builder(get_preset("final"), root=Path(tmp))
        for step, what in ((0, "cold process"), (1, "warm, as in a batch")):
            t0 = time.perf_counter()
            outcome = b._one(spec, step, b.source_key(spec))
            total = time.perf_counter() - t0
            t = outcome.timings
            core = t.get("render", 0) + t.get("aov", 0) + t.get("denoise", 0)
            print(f"final 1920x1080 {fig_id} step {step + 1} ({what}): {total:.1f}s total (target <= 60 s)")
            for k in ("geometry", "convert", "load", "render", "aov", "denoise", "write"):
                print(f"  {k:10s} {t.get(k, 0.0):7.2f}s  {100 * t.get(k, 0.0) / total:5.1f}%")
            print(f"  render + aov + denoise = {100 * core / total:.1f}% of the total (target >= 90%)")


if __name__ == "__main__":
    for q in ("ci",):
        print(f"no-op `python -m pipeline build -q {q}` (all figures cached): {noop_build(q):.2f}s (target <= 2 s)")
    if "--skip-final" not in sys.argv:
        final_split()
