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
  guides prefiltered     OIDN's own albedo / normal filters on the guides first (bench/noise_variants.py)
  ... + clean_aux        the same, and OIDN told the guides are noise-free (Cycles' "Accurate" prefilter)
  see-through guides     albedo / normal blended through mask walls by opacity (bench/noise_variants.py)
  blue-noise 1st vertex  pixel and first-vertex samples from one Morton-ordered, Owen-scrambled Sobol
                         sequence over the image: screen-space blue-noise error (bench/noise_variants.py)
  2 x spp/2 averaged     progressive passes: two renders at half the samples (seeds 1, 2) averaged, then
                         denoised with the stock guides: what a budget found by adding passes would cost
  sky probes k           `seethrough` with k sky probes at the first surface (pipeline/render/integrator.py),
                         and "no probes, N spp": more samples instead; seconds of the beauty pass alone
  direct light only      max_depth 2, against a 1024 spp direct-light-only reference of its own: is the
                         noise in the first vertex?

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

    def denoise(color, albedo=None, normal=None, quality="high"):
        import pyoidn

        c = np.ascontiguousarray(np.maximum(color, 0.0), dtype=np.float32)
        a = np.ascontiguousarray(np.clip(albedo, 0.0, 1.0), dtype=np.float32)
        n = np.ascontiguousarray(np.clip(normal, -1.0, 1.0), dtype=np.float32)
        out = pyoidn.denoise(c, a, n, hdr=True, quality=quality, clean_aux=clean_aux)
        return np.maximum(np.asarray(out, dtype=np.float32), 0.0)

    scene_mod.sampler_dict, render_mod.denoise = sampler_dict, denoise
    try:
        t0 = time.perf_counter()
        res = render_mod.render_stage(stage, preset, seed=seed)
        return res.color, time.perf_counter() - t0
    finally:
        scene_mod.sampler_dict, render_mod.denoise = saved_sampler, saved_denoise


def where_the_error_is(stock, ref) -> str:
    """The stock image's mean FLIP split into the floor (hit, normal +z) and the rest, as shares of the mean."""
    import flip_evaluator

    from pipeline.palette import linear_to_srgb

    srgb = [np.asarray(linear_to_srgb(np.clip(x[..., :3], 0, 1)), np.float32) for x in (ref, stock.color)]
    flip_map = np.asarray(flip_evaluator.evaluate(*srgb, "LDR", applyMagma=False)[0]).reshape(stock.color.shape[:2])
    floor = (stock.depth[..., 0] > 0) & (stock.normal[..., 2] > 0.99)
    total = flip_map.size
    return (f"stock FLIP {flip_map.mean():.4f} = floor {flip_map[floor].sum() / total:.4f} ({floor.mean():.0%} of "
            f"pixels) + the rest {flip_map[~floor].sum() / total:.4f}")


def rendered_spp(n: int) -> int:
    """The count `multijitter` renders for n (an a x b grid, a = floor(sqrt(n)))."""
    a = int(np.floor(np.sqrt(n)))
    return a * int(np.ceil(n / a))


def sky_probe_rows(stage, scene, stock, ref, *, seed=1, probes=(0, 1, 2, 3), more=(1.25, 1.5, 2.0)):
    """`seethrough` with k sky probes at the stock render's spp, and k = 0 with more samples instead: rows of
    (name, FLIP, seconds of the beauty pass alone, warm, the faster of two), denoised with the stock guides."""
    import mitsuba as mi

    from pipeline.compare import flip_linear
    from pipeline.render import render as render_mod
    from pipeline.render.materials import is_masked

    preset = stock.preset
    albedo, normal = render_mod._oidn_guides(stock.albedo, stock.normal, stock.depth)
    walls = any(is_masked(s.look) for s in stage.shapes)
    runs = [(f"sky probes {k}", k, preset.spp) for k in probes]
    counts = sorted({rendered_spp(round(preset.spp * f)) for f in more} - {preset.spp})
    runs += [(f"no probes, {n} spp", 0, n) for n in counts]
    rows = []
    for name, k, spp in runs:
        integrator = mi.load_dict({"type": "seethrough", "max_depth": int(preset.max_depth), "sky_probes": k,
                                   "walls": walls})
        mi.render(scene, integrator=integrator, seed=seed, spp=spp)  # compile
        secs = []
        for _ in range(2):
            t0 = time.perf_counter()
            raw = np.array(mi.render(scene, integrator=integrator, seed=seed, spp=spp), dtype=np.float32)[..., :3]
            secs.append(time.perf_counter() - t0)
        rows.append((name, flip_linear(ref, render_mod.denoise(raw, albedo, normal)), min(secs)))
    return rows


def render_variant(scene, stock, variant, *, seed=1):
    """One of the noise_variants rows from the stock render (`render_stage` at the same preset and seed) and
    its scene: (denoised colour, seconds: the stock render's plus the variant's own work; the blue-noise
    row, which renders its own beauty pass, its own alone)."""
    import mitsuba as mi
    import noise_variants  # beside this script
    import pyoidn

    from pipeline.render import render as render_mod

    preset = stock.preset
    t0 = time.perf_counter()
    base = stock.timings["total"]
    albedo, normal = render_mod._oidn_guides(stock.albedo, stock.normal, stock.depth)
    raw = stock.raw_color
    if variant in ("prefilter", "prefilter+clean_aux"):
        albedo, normal = noise_variants.prefiltered_guides(albedo, normal)
        c = np.ascontiguousarray(np.maximum(raw, 0.0), dtype=np.float32)
        out = pyoidn.denoise(c, albedo, normal, hdr=True, quality="high", clean_aux=variant.endswith("clean_aux"))
        return np.maximum(np.asarray(out, dtype=np.float32), 0.0), base + time.perf_counter() - t0
    if variant == "see-through guides":
        g = np.array(mi.render(scene, integrator=mi.load_dict({"type": "seethrough_guides"}),
                               seed=seed + 0x5EED, spp=int(preset.aov_spp)), dtype=np.float32)
        albedo, normal = np.clip(g[..., 0:3], 0.0, 1.0), np.clip(g[..., 3:6], -1.0, 1.0)
    elif variant == "blue-noise":
        integrator = mi.load_dict({"type": "bluenoise_direct", "max_depth": int(preset.max_depth)})
        t0, base = time.perf_counter(), 0.0  # this variant's own beauty pass replaces the stock one
        raw = np.array(integrator.render(scene, seed=seed, spp=int(preset.spp)), dtype=np.float32)
    else:
        raise ValueError(f"unknown variant {variant!r}")
    return render_mod.denoise(raw, albedo, normal), base + time.perf_counter() - t0


def cached_reference(path, stage, preset, item: str, label: str):
    """The converged image of `stage` at `preset`, from `path` or rendered (and saved) now."""
    if path.is_file():
        return np.load(path)
    ref, secs = render(stage, preset)
    np.save(path, ref)
    print(f"{item:34s} {label:24s} {'':>7s} {secs:9.1f}", flush=True)
    return ref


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

    import noise_variants  # beside this script: the variants the product does not use

    from pipeline.compare import flip_linear
    from pipeline.config import paths
    from pipeline.figures import discover
    from pipeline.presets import get_preset
    from pipeline.render import render as render_mod
    from pipeline.render import render_stage
    from pipeline.render.scene import build_scene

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
        tag = f"{fig_id.replace('/', '_')}-{k + 1}-{W}x{H}-{args.ref_spp}"
        ref = cached_reference(cache / f"{tag}.npy", stage, base.override(spp=args.ref_spp), item, "reference")
        rows = [(s, dict(sampler=s), base.override(spp=args.spp)) for s in SAMPLERS]
        rows += [("guides 16 spp", {}, base.override(spp=args.spp, aov_spp=16)),
                 ("guides 16 + clean_aux", dict(clean_aux=True), base.override(spp=args.spp, aov_spp=16)),
                 ("no denoise", {}, base.override(spp=args.spp, denoise=False))]
        for name, kw, preset in rows:
            img, secs = render(stage, preset, **kw)
            print(f"{item:34s} {name:24s} {flip_linear(ref, img):7.4f} {secs:9.2f}", flush=True)
        stock = render_stage(stage, base.override(spp=args.spp), seed=1)  # what the rows below start from
        noise_variants.register()
        scene, _ = build_scene(stage, stock.preset)
        print(f"{'':34s} {where_the_error_is(stock, ref)}", flush=True)
        for name, variant in (("guides prefiltered", "prefilter"), ("guides pre. + clean_aux", "prefilter+clean_aux"),
                              ("see-through guides", "see-through guides"), ("blue-noise 1st vertex", "blue-noise")):
            img, secs = render_variant(scene, stock, variant)
            print(f"{item:34s} {name:24s} {flip_linear(ref, img):7.4f} {secs:9.2f}", flush=True)
        try:  # progressive passes: two half renders averaged (when multijitter keeps half the count)
            half = base.override(spp=args.spp // 2) if args.spp % 2 == 0 else None
        except ValueError:
            half = None
        if half is not None:
            t0 = time.perf_counter()
            halves = [render_stage(stage, half, seed=s).raw_color for s in (1, 2)]
            img = render_mod.denoise((halves[0] + halves[1]) / 2,
                                     *render_mod._oidn_guides(stock.albedo, stock.normal, stock.depth))
            print(f"{item:34s} {f'2 x {args.spp // 2} spp averaged':24s} {flip_linear(ref, img):7.4f} "
                  f"{time.perf_counter() - t0:9.2f}", flush=True)
        for name, flip, secs in sky_probe_rows(stage, scene, stock, ref):
            print(f"{item:34s} {name:24s} {flip:7.4f} {secs:9.2f}  (beauty pass alone)", flush=True)
        direct = base.override(max_depth=2)
        ref = cached_reference(cache / f"{tag}-direct.npy", stage, direct.override(spp=args.ref_spp), item,
                               "reference, direct only")
        img, secs = render(stage, direct.override(spp=args.spp))
        print(f"{item:34s} {'direct light only':24s} {flip_linear(ref, img):7.4f} {secs:9.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
