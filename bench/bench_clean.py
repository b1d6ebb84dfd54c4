"""Is every preset clean on every figure?  Each still's mean FLIP at its preset against a converged reference.

    make bench-clean [ARGS="--quality draft --figure 'part2/*'"]
    .venv/bin/python bench/bench_clean.py [--quality ci|draft|final]... [--figure GLOB]... [--size WxH]
                                          [--ref-spp 1024] [--jobs-of K/N]

Every still step is rendered as `pipeline build` renders it: `render_stage` at the preset, with the
figure's own budget where it has one (`@figure(samples=...)`, `FigureSpec.still_preset`), the build's seed
for that step (`executor.seed_of`), OIDN `high`, before the label overlay.  Its reference is the same
renderer at `--ref-spp` (default 1024, the issue's definition of converged) with OIDN and another seed,
cached under figures/.bench-cache/clean/ by the stage digest, the render code, the size and the reference
spp, so a rerun renders only what changed (and a crash loses at most the reference in flight).  At 960x540
a 256 spp reference scored a 16 spp tube image the same as the 1024 spp one (0.0151 both; README).  Scored
by mean FLIP (LDR, after the sRGB curve, `pipeline.compare.flip_linear`); clean is FLIP <= 0.02.

Printed per step: FLIP, the spp used, the integrator (`path` or `seethrough` for see-through shells)
and the render seconds; then per preset the worst step and how many are above 0.02, and each figure's
noisiest step among those checked.  FLIP is a property of the pixels and does not depend on the
machine's load; the seconds do.
"""

from __future__ import annotations

import argparse
import fnmatch
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CLEAN = 0.02
REF_SEED_OFFSET = 0x7EF5EED  # the reference's seed: independent of the build's


def reference(stage, preset, seed: int, ref_spp: int, cache: Path) -> tuple[np.ndarray, float | None]:
    """(converged linear RGB, seconds it took or None when cached)."""
    from pipeline.cache import RENDER_SOURCES, code_digest, combine, stage_digest
    from pipeline.render import render_stage

    ref_preset = preset.override(spp=ref_spp)  # every beauty pass at ref_spp, shells included
    r = ref_preset
    key = combine("clean-ref", stage_digest(stage), code_digest(RENDER_SOURCES), r.width, r.height, r.aov_spp,
                  r.max_depth, r.denoise, ref_spp)
    path = cache / f"{key}.npy"
    if path.is_file():
        return np.load(path), None
    t0 = time.perf_counter()
    img = render_stage(stage, ref_preset, seed=(seed + REF_SEED_OFFSET) % 2**31).color
    seconds = time.perf_counter() - t0
    tmp = path.with_suffix(".tmp.npy")
    np.save(tmp, img)
    os.replace(tmp, path)  # a reference is whole or absent
    return img, seconds


def steps_of(selectors: list[tuple[str, int | None]]) -> list[tuple[str, int]]:
    """(figure id, 0-based step) of every still matching a (glob, 1-based step or None) selector; all without."""
    from pipeline.figures import discover

    reg = discover(lazy=True)
    out = [(fid, k) for fid in sorted(reg.figures) for k in range(reg.figures[fid].steps)
           if not selectors or any(fnmatch.fnmatchcase(fid, g) and step in (None, k + 1) for g, step in selectors)]
    if not out:
        raise SystemExit(f"bench_clean: no still matches {[g + (f'#{s}' if s else '') for g, s in selectors]}; "
                         "try e.g. --figure 'part2/*' (python -m pipeline list shows the ids)")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quality", action="append", help="preset to check; repeatable (default: ci)")
    p.add_argument("--figure", action="append", help="figure id glob, e.g. 'part2/*' or "
                   "'part3/frenet_vs_parallel'; FIG#STEP for one step; repeatable (default: every still)")
    p.add_argument("--size", help="WxH instead of the preset's size (e.g. 480x270, the peer bench's)")
    p.add_argument("--spp", type=int, help="try another budget: every selected still at this many spp")
    p.add_argument("--ref-spp", type=int, default=1024, help="reference samples per pixel (default 1024)")
    p.add_argument("--jobs-of", metavar="K/N", help="only every N-th step starting at the K-th (1-based): "
                   "split a long run over sessions or machines; the cache joins them")
    args = p.parse_args(argv)

    from pipeline.compare import flip_linear
    from pipeline.config import paths
    from pipeline.executor import seed_of
    from pipeline.figures import discover
    from pipeline.presets import get_preset
    from pipeline.render import render_stage
    from pipeline.render.scene import path_integrator

    presets = []
    for q in args.quality or ["ci"]:
        try:
            presets.append(get_preset(q))
        except ValueError as e:
            p.error(f"--quality: {e}")
    if args.size:
        m = re.fullmatch(r"(\d+)x(\d+)", args.size)
        if not m:
            p.error(f"--size must be WxH, e.g. 480x270, got {args.size!r}")
        presets = [pr.override(width=int(m[1]), height=int(m[2])) for pr in presets]
    if args.spp is not None:
        try:
            presets = [pr.override(spp=args.spp) for pr in presets]
        except ValueError as e:
            p.error(f"--spp: {e}")
    try:
        presets[0].override(spp=args.ref_spp)
    except ValueError as e:
        p.error(f"--ref-spp: {e}")
    selectors = []
    for item in args.figure or []:
        fig, hash_, step = item.partition("#")
        if hash_ and (not step.isdigit() or int(step) < 1):
            p.error(f"--figure {item!r}: the step after '#' is a whole number from 1")
        selectors.append((fig, int(step) if hash_ else None))
    todo = steps_of(selectors)
    if args.jobs_of:
        m = re.fullmatch(r"(\d+)/(\d+)", args.jobs_of)
        if not m or not 1 <= int(m[1]) <= int(m[2]):
            p.error(f"--jobs-of must be K/N with 1 <= K <= N, got {args.jobs_of!r}")
        todo = todo[int(m[1]) - 1::int(m[2])]

    reg = discover(lazy=True)
    print(f"load average {os.getloadavg()[0]:.1f}; {len(todo)} still(s); reference {args.ref_spp} spp + OIDN; "
          f"clean = FLIP <= {CLEAN}", flush=True)
    results = {}
    for preset in presets:
        cache = paths().figures / ".bench-cache" / "clean"
        cache.mkdir(parents=True, exist_ok=True)
        print(f"\n{preset.key} ({preset.width}x{preset.height})")
        print(f"{'figure#step':44s} {'kind':>10s} {'spp':>4s} {'FLIP':>7s} {'render s':>9s}  ref")
        rows = []
        t_run = time.perf_counter()
        for i, (fid, k) in enumerate(todo):
            spec = reg.figures[fid]
            stage = spec.stage(k)
            seed = seed_of(fid, k)
            res = render_stage(stage, spec.still_preset(preset), seed=seed)
            ref, ref_s = reference(stage, preset, seed, args.ref_spp, cache)
            f = flip_linear(ref, res.color)
            kind = path_integrator(preset, stage)["type"]
            spp = res.preset.spp
            rows.append((f"{fid}#{k + 1}", kind, spp, f, res.timings["total"]))
            mark = "  NOT CLEAN" if f > CLEAN else ""
            left = (time.perf_counter() - t_run) / (i + 1) * (len(todo) - i - 1)
            print(f"{fid + '#' + str(k + 1):44s} {kind:>10s} {spp:4d} {f:7.4f} {res.timings['total']:9.1f}  "
                  f"{'cached' if ref_s is None else f'{ref_s:.0f} s'}{mark}   [{i + 1}/{len(todo)}, "
                  f"~{left / 60:.0f} min left]", flush=True)
        results[preset.key] = rows
    print("\nsummary (mean FLIP against the converged reference; clean <= 0.02)")
    print(f"{'preset':24s} {'stills':>6s} {'not clean':>9s} {'median':>7s} {'worst':>7s}  worst still")
    for key, rows in results.items():
        fl = np.array([r[3] for r in rows])
        w = max(rows, key=lambda r: r[3])
        print(f"{key:24s} {len(rows):6d} {int(np.sum(fl > CLEAN)):9d} {np.median(fl):7.4f} {w[3]:7.4f}  {w[0]}")
    for key, rows in results.items():
        per_figure = {}
        for row in rows:  # each figure's noisiest step
            fid = row[0].rpartition("#")[0]
            if fid not in per_figure or row[3] > per_figure[fid][3]:
                per_figure[fid] = row
        print(f"\n{key}: each figure's noisiest step checked ({len(per_figure)} figure(s))")
        for fid, row in sorted(per_figure.items(), key=lambda kv: -kv[1][3]):
            mark = "  NOT CLEAN" if row[3] > CLEAN else ""
            print(f"{fid:36s} #{row[0].rpartition('#')[2]:<3s} {row[2]:4d} spp {row[3]:7.4f}{mark}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
