"""Animation bench: seconds per frame with an empty and a warm kernel cache, against the warm render of
the same frame and against a naive loop of stills; temporal stability.

    python bench/bench_anim.py [--presets ci,draft] [--frames 4] [--naive 2] [--skip-stability]

For each figure (a glass-shell animation and an opaque-tube one) and preset, two runs, each in a fresh
process: first with an empty Dr.Jit kernel cache (DRJIT_CACHE_DIR pointed at a new folder), then with
the cache that run filled (warm).  In each, frames 0, 1, ..., n-1 are rendered in order (the first
pays the kernel compiles, or loads them from the cache; the later ones should reuse them: one scene
structure in every frame), then frame n-1 once more (its warm time).  "later" is the median of frames
1..n-1 (this VM's single timings scatter by +-30%), and every frame's seconds are printed too.  Frames are rendered as
`pipeline build` renders them (render_image at the preset's `frame_spp` and `frame_denoise`), without the PNG write.

"Naive" is a loop of stills: each frame a fresh process (`--naive` of them, warm kernel cache) that
imports the pipeline, builds the scene and renders it, timed as the whole process.  The 120-frame
draft time is extrapolated from the warm-cache run (first + 119 x median later) and says so.

Temporal stability, on part4/two_reflections_motion (fixed camera): frames k and k+1 rendered with
the animation's one seed; "still" pixels are those whose guides (albedo, normal, depth) are equal in
both frames, eroded by 3 px.  Reported, as mean |difference| in 8-bit sRGB over those pixels:
  same seed, k vs k+1   (what the video shows in still regions)
  seeds a, b, frame k   (the same-frame noise floor)
  seeds a, b, k vs k+1  (a naive per-frame seed, for contrast)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SHELL = "part2/rotation_line_motion"  # glass shells (the balls): seethrough
TUBE = "part3/frame_evolution_motion"  # opaque tubes and arrows: path
STABLE = "part4/two_reflections_motion"  # fixed camera, mirrors that turn, large still regions


def per_frame(fig_id: str, preset_name: str, n: int) -> dict:
    """In this process: seconds of frames 0..n-1 in order, then frame n-1 again (warm)."""
    from pipeline.executor import animation_seed
    from pipeline.figures import discover
    from pipeline.presets import get_preset
    from pipeline.render import render_image

    spec, preset = discover().figures[fig_id], get_preset(preset_name)
    seed = animation_seed(spec.id)

    def one(k):
        stage = spec.frame_stage(k)
        t0 = time.perf_counter()
        render_image(stage, preset.for_frames(), seed, spec.title, denoise_quality=preset.frame_denoise)
        return time.perf_counter() - t0

    times = [one(k) for k in range(n)]
    return {"times": times, "warm": one(n - 1)}


def _child(args: list[str], cache: str | None) -> tuple[str, float]:
    env = dict(os.environ)
    if cache is not None:
        env["DRJIT_CACHE_DIR"] = cache
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, __file__, *args], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip().splitlines()[-1], time.perf_counter() - t0


def cold_and_warm(fig_id: str, preset_name: str, n: int) -> dict:
    """The per-frame run in a fresh process with an empty kernel cache, then again with it filled."""
    with tempfile.TemporaryDirectory(prefix="bench-anim-drjit-") as cache:
        empty, _ = _child(["--child", fig_id, preset_name, str(n)], cache)
        warm, _ = _child(["--child", fig_id, preset_name, str(n)], cache)
    return {"empty": json.loads(empty), "warm": json.loads(warm)}


def naive(fig_id: str, preset_name: str, n: int) -> list[float]:
    """Whole-process seconds of n one-frame processes (a loop of stills), on the warm default cache."""
    return [_child(["--child", fig_id, preset_name, "1", "--frame", str(k)], None)[1] for k in range(n)]


def _srgb8(x):
    from pipeline.render import to_srgb

    return to_srgb(x).astype(np.float64)


def stability(spec, preset, k):
    from scipy.ndimage import binary_erosion

    from pipeline.executor import animation_seed
    from pipeline.render import render_stage

    a, b = animation_seed(spec.id), (animation_seed(spec.id) + 104729) % 2**31
    s0, s1 = spec.frame_stage(k), spec.frame_stage(k + 1)
    r = {(f, s): render_stage(st, preset.for_frames(), seed=s, denoise_quality=preset.frame_denoise)
         for f, st in ((0, s0), (1, s1)) for s in (a, b)}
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


def child_main(argv):
    p = argparse.ArgumentParser()
    p.add_argument("fig"), p.add_argument("preset"), p.add_argument("n", type=int)
    p.add_argument("--frame", type=int, default=None, help="one frame (a naive still)")
    a = p.parse_args(argv)
    if a.frame is None:
        print(json.dumps(per_frame(a.fig, a.preset, a.n)))
        return
    from pipeline.executor import animation_seed
    from pipeline.figures import discover
    from pipeline.presets import get_preset
    from pipeline.render import render_image

    spec, preset = discover().figures[a.fig], get_preset(a.preset)
    render_image(spec.frame_stage(a.frame), preset.for_frames(), animation_seed(spec.id), spec.title,
                 denoise_quality=preset.frame_denoise)
    print("{}")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        return child_main(argv[1:])
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--presets", default="ci,draft")
    p.add_argument("--frames", type=int, default=4, help="frames rendered in order per figure and preset")
    p.add_argument("--naive", type=int, default=2, help="one-frame processes per figure and preset")
    p.add_argument("--figures", default=f"{SHELL},{TUBE}")
    p.add_argument("--skip-stability", action="store_true")
    args = p.parse_args(argv)
    if args.frames < 2:
        p.error("--frames must be at least 2 (a first frame and a later one)")
    from pipeline.presets import get_preset
    from pipeline.render import select_variant

    presets = [get_preset(name).name for name in args.presets.split(",")]
    print(f"variant {select_variant()}; load average {os.getloadavg()[0]:.1f}; {args.frames} frames per run, "
          f"then the last again (warm); naive: {args.naive} one-frame processes")
    head = (f"{'figure':30s} {'preset':6s} {'kernels':7s} {'first s':>8s} {'later s/frame':>14s} "
            f"{'warm s':>7s} {'later/warm':>10s} {'naive s/frame':>14s}  [each frame s]")
    print(head)
    draft = {}
    for fig_id in args.figures.split(","):
        for name in presets:
            runs = cold_and_warm(fig_id, name, args.frames)
            nv = float(np.mean(naive(fig_id, name, args.naive))) if args.naive else float("nan")
            for cache in ("empty", "warm"):
                r = runs[cache]
                later = float(np.median(r["times"][1:]))
                print(f"{fig_id:30s} {name:6s} {cache:7s} {r['times'][0]:8.2f} {later:14.2f} {r['warm']:7.2f} "
                      f"{later / r['warm']:10.2f} {nv if cache == 'warm' else float('nan'):14.2f}  "
                      f"[{' '.join(f'{x:.2f}' for x in r['times'])}]", flush=True)
            if name == "draft":
                draft[fig_id] = (runs["warm"]["times"][0], float(np.median(runs["warm"]["times"][1:])))
    for fig_id, (first, later) in draft.items():
        print(f"{fig_id}: 120 draft frames, extrapolated (first + 119 x median later, warm cache): "
              f"{(first + 119 * later) / 60:.1f} min")
    if not args.skip_stability:
        from pipeline.figures import discover

        spec = discover().figures[STABLE]
        preset = get_preset("ci")
        st = stability(spec, preset, spec.frames // 4)
        print(f"temporal stability, {STABLE} frames {spec.frames // 4}->{spec.frames // 4 + 1} at ci, "
              f"{preset.frame_spp} spp, OIDN "
              f"{preset.frame_denoise} ({100 * st['still_share']:.0f}% of pixels still), mean |Δ| in 8-bit sRGB "
              "over still pixels:")
        print(f"  same seed, frame k vs k+1: {st['same_seed_k_k1']:.3f}")
        print(f"  noise floor, frame k, seed a vs seed b: {st['noise_floor_k']:.3f}")
        print(f"  naive per-frame seeds, k vs k+1: {st['naive_k_k1']:.3f}")


if __name__ == "__main__":
    main()
