"""Animation bench: seconds per frame (first vs later frames vs the warm render of the same frame) and
temporal stability (frame-to-frame change in still regions vs the same-frame noise floor).

    python bench/bench_anim.py [--presets ci,draft] [--frames 4] [--skip-stability]

Per figure and preset, in one process: frames 0, 1, ..., n-1 rendered in order (the first pays the
kernel compiles, the later ones should reuse them: one scene structure in every frame), then frame
n-1 rendered once more (its warm time).  The 120-frame draft wall time is extrapolated from the first
and later draft frames (first + 119 x mean later), and said to be an extrapolation.

Temporal stability, on part4/two_reflections_motion (fixed camera): frames k and k+1 rendered with
the animation's one seed; "still" pixels are those whose guides (albedo, normal, depth) are equal in
both frames, eroded by 3 px.  Reported, as mean |difference| in 8-bit sRGB over those pixels:
  same seed, k vs k+1   (what the video shows in still regions)
  seeds a, b, frame k   (the same-frame noise floor)
  seeds a, b, k vs k+1  (a naive per-frame seed, for contrast)
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pipeline.executor import animation_seed  # noqa: E402
from pipeline.figures import discover  # noqa: E402
from pipeline.presets import get_preset  # noqa: E402

SHELL = "part2/rotation_line_motion"  # glass shells (the balls): volpath-like cost
TUBE = "part4/two_reflections_motion"  # tubes, arrows and plates, no shell


def per_frame(spec, preset, n):
    from pipeline.render import render_image

    seed = animation_seed(spec.id)
    times = []
    for k in range(n):
        stage = spec.frame_stage(k)
        t0 = time.perf_counter()
        render_image(stage, preset, seed, spec.title)
        times.append(time.perf_counter() - t0)
    stage = spec.frame_stage(n - 1)
    t0 = time.perf_counter()
    render_image(stage, preset, seed, spec.title)
    warm = time.perf_counter() - t0
    return times, warm


def _srgb8(x):
    from pipeline.render import to_srgb

    return to_srgb(x).astype(np.float64)


def stability(spec, preset, k):
    from scipy.ndimage import binary_erosion

    from pipeline.render import render_stage

    a, b = animation_seed(spec.id), (animation_seed(spec.id) + 104729) % 2**31
    s0, s1 = spec.frame_stage(k), spec.frame_stage(k + 1)
    r = {(f, s): render_stage(st, preset, seed=s) for f, st in ((0, s0), (1, s1)) for s in (a, b)}
    g0, g1 = r[(0, a)], r[(1, a)]
    same = (np.all(np.abs(g0.albedo - g1.albedo) < 1e-3, axis=-1)
            & np.all(np.abs(g0.normal - g1.normal) < 1e-3, axis=-1)
            & (np.abs(g0.depth[..., 0] - g1.depth[..., 0]) < 1e-4))
    still = binary_erosion(same, iterations=3)
    img = {key: _srgb8(v.color) for key, v in r.items()}

    def mad(x, y):
        return float(np.abs(x - y)[still].mean())

    return {"still_share": float(still.mean()), "same_seed_k_k1": mad(img[(0, a)], img[(1, a)]),
            "noise_floor_k": mad(img[(0, a)], img[(0, b)]), "naive_k_k1": mad(img[(0, a)], img[(1, b)])}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--presets", default="ci,draft")
    p.add_argument("--frames", type=int, default=4, help="frames rendered in order per figure and preset")
    p.add_argument("--skip-stability", action="store_true")
    args = p.parse_args(argv)
    reg = discover()
    from pipeline.render import select_variant

    print(f"variant {select_variant()}; {args.frames} frames per figure and preset, then the last one again (warm)")
    print(f"{'figure':32s} {'preset':6s} {'first s':>8s} {'later s/frame':>14s} {'warm s':>7s} {'later/warm':>10s}")
    draft_rows = {}
    for fig_id in (SHELL, TUBE):
        spec = reg.figures[fig_id]
        for name in args.presets.split(","):
            preset = get_preset(name)
            times, warm = per_frame(spec, preset, args.frames)
            later = float(np.mean(times[1:])) if len(times) > 1 else float("nan")
            print(f"{fig_id:32s} {name:6s} {times[0]:8.2f} {later:14.2f} {warm:7.2f} {later / warm:10.2f}", flush=True)
            if name == "draft":
                draft_rows[fig_id] = (times[0], later)
    for fig_id, (first, later) in draft_rows.items():
        print(f"{fig_id}: 120 draft frames, extrapolated (first + 119 x later): {(first + 119 * later) / 60:.1f} min")
    if not args.skip_stability:
        spec = reg.figures[TUBE]
        st = stability(spec, get_preset("ci"), spec.frames // 4)
        print(f"temporal stability, {TUBE} frames {spec.frames // 4}->{spec.frames // 4 + 1} at ci "
              f"({100 * st['still_share']:.0f}% of pixels still), mean |Δ| in 8-bit sRGB over still pixels:")
        print(f"  same seed, frame k vs k+1: {st['same_seed_k_k1']:.3f}")
        print(f"  noise floor, frame k, seed a vs seed b: {st['noise_floor_k']:.3f}")
        print(f"  naive per-frame seeds, k vs k+1: {st['naive_k_k1']:.3f}")


if __name__ == "__main__":
    main()
