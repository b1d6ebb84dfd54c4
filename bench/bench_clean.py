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

--estimate scores without a reference: each still is rendered a second time with another seed, and the
FLIP between the two denoised images, times EST_SCALE, stands in for the FLIP to the converged image.  It
costs one more render instead of a reference (at `final` 1920x1080 a 256 spp reference took 132-242 s, the
second render 10-75 s).  --check-estimate prints both beside each other (with references) so the scale
can be re-measured; the measurement behind EST_SCALE is in the README ("Estimating FLIP without a
reference").  Estimates are cached under figures/.bench-cache/estimate/ like references.

--find-budget: for a still that is not clean, the next counts of --ladder are tried (the same reference,
or a new estimate) until one is; with --lower, for a clean still the lower counts while it stays clean.
Each figure's budget is the largest its stills need, printed as the `@figure(samples=...)` entry to set.
Whole renders at each count, not passes added to one image (multijitter stratifies within a render:
docs/design.md, section 6).  Deterministic: every render's seed is fixed.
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
EST_SEED_OFFSET = 0x2E57  # the estimate's second render: another seed stream than the build's and the reference's
# FLIP(converged, a) / FLIP(a, b) for two renders a, b at the same spp with different seeds: the largest ratio
# measured (README, "Estimating FLIP without a reference"), so an estimate errs high.
EST_SCALE = 1.07
LADDER = (8, 16, 25, 36, 64, 144, 256)  # --find-budget's counts (all kept by multijitter)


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


def estimate(stage, preset, seed: int, cache: Path, first: np.ndarray | None = None) -> tuple[float, float | None]:
    """(FLIP between the build's render, `first` when given, and the same still at another seed, unscaled;
    seconds the renders took, or None when cached).  Only the number is cached: it is all a rerun needs."""
    import json

    from pipeline.cache import RENDER_SOURCES, code_digest, combine, stage_digest
    from pipeline.compare import flip_linear
    from pipeline.files import atomic_write_text
    from pipeline.render import render_stage

    r = preset
    key = combine("clean-est", stage_digest(stage), code_digest(RENDER_SOURCES), r.width, r.height, r.spp,
                  r.aov_spp, r.max_depth, r.denoise, seed, EST_SEED_OFFSET)
    path = cache / f"{key}.json"
    if path.is_file():
        return json.loads(path.read_text())["flip"], None
    t0 = time.perf_counter()
    if first is None:
        first = render_stage(stage, preset, seed=seed).color
    other = render_stage(stage, preset, seed=(seed + EST_SEED_OFFSET) % 2**31).color
    seconds = time.perf_counter() - t0
    f = flip_linear(first, other)
    atomic_write_text(path, json.dumps({"flip": f}))  # whole or absent, like a reference
    return f, seconds


def row_text(name: str, kind: str, spp: int, f: float, e: float | None, cost: str, secs: float | None) -> str:
    """One printed row: still, integrator, spp, FLIP (or estimate), [unscaled estimate, ratio], seconds, cost."""
    extra = f" {e:7.4f} {f / e:8.2f}" if e is not None else ""
    mark = "  NOT CLEAN" if f > CLEAN else ""
    return (f"{name:44s} {kind:>10s} {spp:4d} {f:7.4f}{extra} {'-' if secs is None else f'{secs:.1f}':>9s}  "
            f"{cost}{mark}")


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
    how = p.add_mutually_exclusive_group()
    how.add_argument("--estimate", action="store_true", help="no references: FLIP estimated from a second "
                     f"render at another seed (x{EST_SCALE}; see above)")
    how.add_argument("--check-estimate", action="store_true", help="with references, print the unscaled "
                     "estimate and FLIP / estimate beside each FLIP (to re-measure EST_SCALE)")
    p.add_argument("--find-budget", action="store_true", help="for a still that is not clean, try the next "
                   "counts of --ladder until one is; print each figure's budget")
    p.add_argument("--lower", action="store_true", help="with --find-budget, also try the lower counts of "
                   "--ladder for a still that is clean, so a figure's budget can fall")
    p.add_argument("--ladder", default=",".join(map(str, LADDER)),
                   help=f"--find-budget's sample counts (default {','.join(map(str, LADDER))})")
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
    try:
        ladder = sorted({int(x) for x in args.ladder.split(",")})
        for n in ladder:
            presets[0].override(spp=n)
    except ValueError as e:
        p.error(f"--ladder: comma-separated sample counts, e.g. 16,36,64: {e}")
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
    scored_by = ("a second render at another seed (estimate)" if args.estimate
                 else f"reference {args.ref_spp} spp + OIDN")
    print(f"load average {os.getloadavg()[0]:.1f}; {len(todo)} still(s); {scored_by}; clean = FLIP <= {CLEAN}",
          flush=True)
    ref_cache = paths().figures / ".bench-cache" / "clean"
    est_cache = paths().figures / ".bench-cache" / "estimate"
    for c in (ref_cache, est_cache):
        c.mkdir(parents=True, exist_ok=True)

    def score(stage, base, trial, seed) -> tuple[float, float | None, str, float | None]:
        """(FLIP or its estimate, the estimate beside a FLIP with --check-estimate, what the reference or
        estimate cost, the build render's seconds or None when nothing was rendered) of one still at `trial`."""
        if args.estimate:
            e, s = estimate(stage, trial, seed, est_cache)
            return EST_SCALE * e, None, "cached" if s is None else f"{s:.0f} s (2 renders)", None
        res = render_stage(stage, trial, seed=seed)
        ref, ref_s = reference(stage, base, seed, args.ref_spp, ref_cache)
        e = estimate(stage, trial, seed, est_cache, first=res.color)[0] if args.check_estimate else None
        return (flip_linear(ref, res.color), e, "cached" if ref_s is None else f"{ref_s:.0f} s",
                res.timings["total"])

    results, budgets = {}, {}
    for preset in presets:
        print(f"\n{preset.key} ({preset.width}x{preset.height})")
        extra = f" {'est':>7s} {'FLIP/est':>8s}" if args.check_estimate else ""
        print(f"{'figure#step':44s} {'kind':>10s} {'spp':>4s} {'FLIP':>7s}{extra} {'render s':>9s}  "
              f"{'estimate' if args.estimate else 'ref'}")
        rows, need = [], {}
        t_run = time.perf_counter()
        for i, (fid, k) in enumerate(todo):
            spec = reg.figures[fid]
            stage = spec.stage(k)
            seed = seed_of(fid, k)
            trial = spec.still_preset(preset)
            kind = path_integrator(preset, stage)["type"]
            name = f"{fid}#{k + 1}"
            f, e, cost, secs = score(stage, preset, trial, seed)
            rows.append((name, kind, trial.spp, f, secs, e))

            def show(spp, f, e, cost, secs, name=name, kind=kind, i=i, t_run=t_run):
                left = (time.perf_counter() - t_run) / (i + 1) * (len(todo) - i - 1)
                print(f"{row_text(name, kind, spp, f, e, cost, secs)}   [{i + 1}/{len(todo)}, "
                      f"~{left / 60:.0f} min left]", flush=True)

            show(trial.spp, f, e, cost, secs)
            needed = trial.spp  # None: not clean anywhere on the ladder
            if args.find_budget and f > CLEAN:
                needed = None
                for n in (n for n in ladder if n > trial.spp):  # up until clean
                    f, e, cost, secs = score(stage, preset, preset.override(spp=n), seed)
                    show(n, f, e, cost, secs)
                    if f <= CLEAN:
                        needed = n
                        break
            elif args.find_budget and args.lower:
                for n in sorted((n for n in ladder if n < trial.spp), reverse=True):  # down while clean
                    f, e, cost, secs = score(stage, preset, preset.override(spp=n), seed)
                    show(n, f, e, cost, secs)
                    if f > CLEAN:
                        break
                    needed = n
            # a figure's budget: the largest count its stills need; None once one is not clean on the ladder
            need[fid] = None if needed is None or need.get(fid, 0) is None else max(need.get(fid, 0), needed)
        results[preset.key] = rows
        budgets[preset.key] = (preset, need)
    print(f"\nsummary (mean FLIP {'estimated' if args.estimate else 'against the converged reference'}, at each "
          f"still's own budget; clean <= {CLEAN})")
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
    if args.check_estimate:
        print(f"\nFLIP / unscaled estimate (EST_SCALE, {EST_SCALE}, should be at least the largest, so that "
              "estimates err high)")
        for key, rows in results.items():
            q = np.array([r[3] / r[5] for r in rows])
            print(f"{key:24s} {len(q):3d} stills: min {q.min():.3f}  median {np.median(q):.3f}  max {q.max():.3f}")
    if args.find_budget:
        for key, (preset, need) in budgets.items():
            print(f"\n{key}: each figure's budget (the smallest count of {ladder} at which all its stills checked "
                  "are clean)")
            for fid, n in sorted(need.items()):
                now = reg.figures[fid].still_preset(preset).spp
                if n is None:
                    print(f"{fid:36s} not clean at any count up to {ladder[-1]}")
                elif n != now:
                    print(f"{fid:36s} samples={{{preset.name!r}: {n}}}   (now {now})")
            kept = sum(1 for fid, n in need.items() if n == reg.figures[fid].still_preset(preset).spp)
            print(f"{kept} of {len(need)} figure(s) keep their budget")
    return 0


if __name__ == "__main__":
    sys.exit(main())
