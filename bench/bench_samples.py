"""Where the samples go: FLIP to convergence of one figure step for each sampler and guide setting.

    python bench/bench_samples.py [--figure 'part3/frenet_vs_parallel#1'] [--size 480x270] [--spp 16]

For each figure step: a converged reference (1024 spp, OIDN-denoised, the stock multijitter sampler,
cached under figures/.bench-cache/samples/), then the same step at `--spp` with each variant below,
and the mean FLIP (LDR, after the sRGB curve) of each against the reference, with its render seconds:

  multijitter            the stock setting (pipeline/render/scene.py sampler_dict), 4-spp guides
  independent / stratified / ldsampler   Mitsuba's other samplers, 4-spp guides
  guides 16 spp          multijitter, albedo/normal/depth guides at 16 spp (less guide noise)
  guides 16 + clean_aux  the same, and OIDN told the guides are noise-free
  no denoise             multijitter, raw

FLIP is a property of the pixels, so it does not depend on the machine's load; the seconds do (the
load average is printed).  The comparison with Cycles is `make bench-peer`.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

DEFAULT_FIGURES = ("part3/frenet_vs_parallel#1", "part2/rotation_line#1")
SAMPLERS = ("multijitter", "independent", "stratified", "ldsampler")


def render(stage, preset, *, sampler="multijitter", clean_aux=False, seed=1):
    """render_stage with the beauty pass's sampler and OIDN's clean_aux swapped for this call only."""
    from pipeline.render import render as render_mod
    from pipeline.render import scene as scene_mod

    saved_sampler, saved_denoise = scene_mod.sampler_dict, render_mod.denoise

    def sampler_dict(spp):
        return {"type": sampler, "sample_count": int(spp)}

    def denoise(color, albedo=None, normal=None):
        import pyoidn

        c = np.ascontiguousarray(np.maximum(color, 0.0), dtype=np.float32)
        a = np.ascontiguousarray(np.clip(albedo, 0.0, 1.0), dtype=np.float32)
        n = np.ascontiguousarray(np.clip(normal, -1.0, 1.0), dtype=np.float32)
        out = pyoidn.denoise(c, a, n, hdr=True, quality="high", clean_aux=clean_aux)
        return np.maximum(np.asarray(out, dtype=np.float32), 0.0)

    scene_mod.sampler_dict, render_mod.denoise = sampler_dict, denoise
    try:
        t0 = time.perf_counter()
        res = render_mod.render_stage(stage, preset, seed=seed)
        return res.color, time.perf_counter() - t0
    finally:
        scene_mod.sampler_dict, render_mod.denoise = saved_sampler, saved_denoise


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--figure", action="append", help="FIG#STEP (1-based step); repeatable")
    p.add_argument("--size", default="480x270", help="WxH (default 480x270)")
    p.add_argument("--spp", type=int, default=16, help="samples per pixel of the compared renders (default 16)")
    p.add_argument("--ref-spp", type=int, default=1024)
    args = p.parse_args(argv)
    try:
        W, H = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        p.error(f"--size must be WxH, e.g. 480x270, got {args.size!r}")

    from pipeline.compare import flip_linear
    from pipeline.config import paths
    from pipeline.figures import discover
    from pipeline.presets import get_preset

    reg = discover()
    cache = paths().figures / ".bench-cache" / "samples"
    cache.mkdir(parents=True, exist_ok=True)
    base = get_preset("draft").override(width=W, height=H)
    print(f"{W}x{H}, {args.spp} spp vs {args.ref_spp} spp + OIDN; load average {os.getloadavg()[0]:.1f}")
    print(f"{'figure':34s} {'variant':24s} {'FLIP':>7s} {'render s':>9s}")
    for item in args.figure or DEFAULT_FIGURES:
        fig_id, _, step = item.partition("#")
        if fig_id not in reg.figures:
            p.error(f"unknown figure {fig_id!r}")
        k = int(step or 1) - 1
        stage = reg.figures[fig_id].stage(k)
        ref_path = cache / f"{fig_id.replace('/', '_')}-{k + 1}-{W}x{H}-{args.ref_spp}.npy"
        if ref_path.is_file():
            ref = np.load(ref_path)
        else:
            ref, secs = render(stage, base.override(spp=args.ref_spp))
            np.save(ref_path, ref)
            print(f"{item:34s} {'reference':24s} {'':>7s} {secs:9.1f}", flush=True)
        rows = [(s, dict(sampler=s), base.override(spp=args.spp)) for s in SAMPLERS]
        rows += [("guides 16 spp", {}, base.override(spp=args.spp, aov_spp=16)),
                 ("guides 16 + clean_aux", dict(clean_aux=True), base.override(spp=args.spp, aov_spp=16)),
                 ("no denoise", {}, base.override(spp=args.spp, denoise=False))]
        for name, kw, preset in rows:
            img, secs = render(stage, preset, **kw)
            print(f"{item:34s} {name:24s} {flip_linear(ref, img):7.4f} {secs:9.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
