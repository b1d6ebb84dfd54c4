"""Render benchmark (not a test): time and image quality per sample count, and a final-size run.

    .venv/bin/python bench/bench_render.py [--scene tube|shell] [--quick] [--no-final]

1. A converged reference of a representative figure (helix tube with hemisphere colours, a
   T/N/B triad, a glass ball; or a translucent shell with an axis inside) at 480x270,
   REF_SPP spp, denoised; cached under .cache/bench/.
2. The curve spp -> seconds and FLIP (LDR, after the deck's tonemap) against it, raw and
   denoised, for powers of four.
3. The per-stage seconds (convert, load, render, aov, denoise, write) of a `final`
   1920x1080 render at the preset's spp, and the render+denoise share of the total.

The scenes are built with trimesh directly (tests/render/render_helpers.py), independent of
pipeline.geometry.  Timings on a shared 2-core machine are noisy: run it twice.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "render"))

from render_helpers import shell_scene, tube_scene  # noqa: E402

import pipeline.render as pr  # noqa: E402  (sets DRJIT_LIBLLVM_PATH before mitsuba loads)

REF_SPP = 1024
SIZE = (480, 270)
CURVE = (1, 4, 16, 64, 256)


def flip(reference_rgb8: np.ndarray, test_rgb8: np.ndarray) -> float:
    import flip_evaluator

    ref = reference_rgb8.astype(np.float32) / 255.0
    test = test_rgb8.astype(np.float32) / 255.0
    _, mean, _ = flip_evaluator.evaluate(ref, test, "LDR")
    return float(mean)


def scene_hash(stage, size) -> str:
    """What the reference depends on: meshes, looks, placed camera, studio, size, variant."""
    import hashlib

    import pipeline.render.scene as studio

    h = hashlib.sha256()
    for shape in stage.shapes:
        for arr in (shape.mesh.vertices, shape.mesh.faces, shape.vertex_normals(), shape.colours):
            if arr is not None:
                h.update(np.ascontiguousarray(arr).tobytes())
        h.update(repr(shape.look).encode())
    h.update(repr(stage.placed_camera(size[0] / size[1])).encode())
    consts = {k: v for k, v in vars(studio).items() if k.isupper() and isinstance(v, (int, float))}
    h.update(repr((sorted(consts.items()), stage.floor, size, pr.variant_info()["variant"])).encode())
    return h.hexdigest()[:12]


def reference(stage, name: str, size=SIZE) -> np.ndarray:
    tag = f"ref_{name}_{size[0]}x{size[1]}_{REF_SPP}_{scene_hash(stage, size)}"
    cache = ROOT / ".cache" / "bench" / f"{tag}.exr"
    if cache.exists():
        return pr.read_exr(cache)["color"]
    preset = pr.get_preset("ci").override(width=size[0], height=size[1], spp=REF_SPP, aov_spp=64, max_depth=16)
    t = time.perf_counter()
    res = pr.render_stage(stage, preset, seed=12345)
    print(f"reference {name}: {REF_SPP} spp at {size[0]}x{size[1]} in {time.perf_counter() - t:.1f} s")
    pr.write_exr(cache, res)
    return res.color


def curve(stage, name: str, spps, size=SIZE) -> list[dict]:
    ref8 = pr.to_srgb(reference(stage, name, size))
    rows = []
    for spp in spps:
        preset = pr.get_preset("ci").override(width=size[0], height=size[1], spp=spp)
        pr.render_stage(stage, preset, seed=1)  # warm the kernel cache for this configuration
        res = pr.render_stage(stage, preset, seed=2)
        t = res.timings
        row = {
            "spp": spp,
            "render_s": t["render"],
            "aov_s": t["aov"],
            "denoise_s": t["denoise"],
            "flip_raw": flip(ref8, pr.to_srgb(res.raw_color)),
            "flip_denoised": flip(ref8, pr.to_srgb(res.color)),
        }
        rows.append(row)
        print(f"  spp {spp:5d}: render {row['render_s']:6.2f} s  aov {row['aov_s']:.2f} s  denoise "
              f"{row['denoise_s']:.2f} s   FLIP raw {row['flip_raw']:.4f}  denoised {row['flip_denoised']:.4f}",
              flush=True)
        sample = Path(tempfile.gettempdir()) / "render_samples" / f"bench_{name}_{size[0]}x{size[1]}_{spp}.png"
        pr.write_png(sample, pr.to_srgb(res.color))
    return rows


def final_run(stage, name: str, preset_name: str = "final") -> dict:
    preset = pr.get_preset(preset_name)
    # Warm up as a batch would be: kernels at this resolution, matplotlib's fonts.
    warm = pr.render_stage(stage, preset.override(spp=1), seed=0)
    pr.draw_overlay(pr.to_srgb(warm.color), stage, warm.camera, title="warm-up")
    t0 = time.perf_counter()
    res = pr.render_stage(stage, preset, seed=0)
    t1 = time.perf_counter()
    out = Path(tempfile.gettempdir()) / "render_samples"
    rgb8 = pr.draw_overlay(pr.to_srgb(res.color), stage, res.camera, title=f"bench: {name}")
    pr.write_exr(out / f"bench_{name}_{preset_name}.exr", res)
    pr.write_png(out / f"bench_{name}_{preset_name}.png", rgb8)
    t2 = time.perf_counter()
    timings = dict(res.timings)
    timings["write"] = t2 - t1
    total = (t1 - t0) + timings["write"]
    share = (timings["render"] + timings["denoise"]) / total
    print(f"{preset_name} {preset.width}x{preset.height} at {preset.spp} spp ({res.variant}, "
          f"{pr.variant_info()['threads']} threads):")
    for k in ("convert", "load", "render", "aov", "denoise", "write"):
        print(f"  {k:8s} {timings[k]:7.2f} s")
    print(f"  total    {total:7.2f} s   render+denoise share {100 * share:.0f}%")
    return {"total": total, "share": share, **timings}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", choices=("tube", "shell"), default="tube")
    ap.add_argument("--figure", action="append", default=[], metavar="ID[#STEP]",
                    help="benchmark a registered figure (step 1-based) instead of --scene; repeatable")
    ap.add_argument("--quick", action="store_true", help="curve up to 64 spp only")
    ap.add_argument("--no-curve", action="store_true")
    ap.add_argument("--no-final", action="store_true")
    ap.add_argument("--final-preset", default="final")
    ap.add_argument("--size", default=f"{SIZE[0]}x{SIZE[1]}", help="curve/reference size, WxH")
    ap.add_argument("--spp", default=",".join(map(str, CURVE)), help="comma-separated curve spp")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.lower().split("x"))
    pr.select_variant()
    print("variant:", pr.variant_info())
    if args.figure:
        from pipeline.figures import discover

        reg = discover()
        stages = []
        for item in args.figure:
            fig_id, _, step = item.partition("#")
            stages.append((item, reg.figures[fig_id].stage(int(step or 1) - 1)))
    else:
        stages = [(args.scene, tube_scene() if args.scene == "tube" else shell_scene())]
    for name, stage in stages:
        # labels are drawn after rendering and do not change the pixels compared
        if not args.no_curve:
            print(f"curve at {size[0]}x{size[1]} vs {REF_SPP} spp denoised reference ({name}):")
            spps = [int(v) for v in args.spp.split(",")]
            curve(stage, name.replace("/", "_").replace("#", "_"), [s for s in spps if not args.quick or s <= 64],
                  size)
        if not args.no_final:
            final_run(stage, name.replace("/", "_").replace("#", "_"), args.final_preset)


if __name__ == "__main__":
    main()
