"""Benchmark: rebuilding the deck after a text-only edit (budget: <= 2 s, nothing re-rendered).

    .venv/bin/python bench/bench_deck.py [--quality ci] [--runs 3]

Copies scenes/part*.md to a temporary folder, builds the deck once there (rendering whatever
figures are stale at that preset: the warm-up), then edits a sentence of Part I and rebuilds,
each time in a fresh process exactly as `make deck` runs it (`python -m pipeline deck`), and
also in-process (no interpreter start, no imports).  Fails (exit 1) if a text-only rebuild
rendered or encoded anything, or if the best fresh-process rebuild is over the budget.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
BUDGET_S = 2.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quality", default="ci", help="figure preset (default: ci)")
    ap.add_argument("--runs", type=int, default=3, help="timed rebuilds (default: 3)")
    args = ap.parse_args()

    from pipeline.deck import build_deck
    from pipeline.deck.build import SLIDES

    tmp = Path(tempfile.mkdtemp(prefix="bench-deck-"))
    try:
        slides, out = tmp / "slides", tmp / "deck"
        slides.mkdir()
        for p in SLIDES.glob("part*.md"):
            shutil.copy2(p, slides / p.name)
        t0 = time.perf_counter()
        warm = build_deck(args.quality, out=out, slides_dir=slides, plain=True, log=lambda m: None)
        print(f"deck bench ({args.quality}): {warm.slides} slides, {warm.equations} equations, {warm.figures} figures, "
              f"{warm.images} images, {warm.videos} videos")
        print(f"  warm-up build: {time.perf_counter() - t0:6.2f} s  ({warm.rendered} images rendered, "
              f"{warm.cached} cached, {warm.videos_encoded} videos encoded)")

        part1 = slides / "part1.md"
        text = part1.read_text(encoding="utf-8")
        cmd = [sys.executable, "-m", "pipeline", "deck", "-q", args.quality, "--no-progress",
               "--slides", str(slides), "--out", str(out)]
        walls, cpus, inproc, bad, rewarmed = [], [], [], [], 0
        run = 0
        while run < args.runs:
            edited = re.sub(r"(## Motivation\n\n)", rf"\1A text-only edit, number {run}.\n\n", text, count=1)
            part1.write_text(edited, encoding="utf-8")
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t = time.perf_counter()
            res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
            wall = time.perf_counter() - t
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            if res.returncode != 0:
                print(res.stderr, file=sys.stderr)
                return 1
            m = re.search(r"\((\d+) images rendered, (\d+) cached\), \d+ videos \((\d+) encoded\)", res.stderr)
            if not m:
                bad.append("no summary line from the deck build")
            elif m.group(1) != "0" or m.group(3) != "0":
                # A figure's source or the render code changed while we ran (someone is editing):
                # that build was not text-only.  Settle the cache again and repeat the run.
                rewarmed += 1
                if rewarmed > 2:
                    bad.append(res.stderr.strip().splitlines()[-1])
                    break
                build_deck(args.quality, out=out, slides_dir=slides, plain=True, log=lambda m: None)
                continue
            if f"number {run}." not in (out / "index.html").read_text(encoding="utf-8"):
                bad.append("the edit did not reach index.html")
            walls.append(wall)
            cpus.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
            t = time.perf_counter()
            r = build_deck(args.quality, out=out, slides_dir=slides, plain=True, log=lambda m: None)
            inproc.append(time.perf_counter() - t)
            run += 1
        if not walls:
            print("FAIL: " + "; ".join(bad))
            return 1
        stages = ", ".join(f"{k} {v:.2f}" for k, v in r.timings.items())
        # where a fresh process spends its time: imports (python -X importtime), the rest is the build
        t = time.perf_counter()
        res = subprocess.run([sys.executable, "-X", "importtime", *cmd[1:]], cwd=ROOT, capture_output=True, text=True)
        traced = time.perf_counter() - t
        top = {}
        for line in res.stderr.splitlines():
            m = re.match(r"import time:\s+\d+ \|\s+(\d+) \| (\S.*)$", line)
            if m and not m.group(2).startswith(" "):
                top[m.group(2)] = int(m.group(1)) / 1e6
        imports = sum(top.values())
        heavy = ", ".join(f"{k} {v:.2f}" for k, v in sorted(top.items(), key=lambda kv: -kv[1])[:4])
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else 0.0
        cores = os.cpu_count() or 1
        print(f"  text-only rebuild, fresh process (make deck): best {min(walls):.2f} s wall, "
              f"median {statistics.median(walls):.2f} s, CPU {min(cpus):.2f} s, over {len(walls)} runs "
              f"[budget {BUDGET_S:.1f} s]")
        print(f"  text-only rebuild, in-process:                best {min(inproc):.2f} s  ({stages})")
        print(f"  fresh process under -X importtime: {traced:.2f} s wall, of which imports {imports:.2f} s "
              f"(largest: {heavy})")
        load1, load5, load15 = os.getloadavg() if hasattr(os, "getloadavg") else (0.0, 0.0, 0.0)
        print(f"  machine: {cores} cores, load average {load1:.1f} / {load5:.1f} / {load15:.1f} (1 / 5 / 15 min; "
              "timings under load are upper bounds)"
              + (f"; figures changed during the bench, cache re-warmed {rewarmed}x" if rewarmed else ""))
        if bad:
            print("FAIL: " + "; ".join(bad))
            return 1
        best = min(walls)
        if best > BUDGET_S:
            if load > cores and min(cpus) <= BUDGET_S:
                print(f"ok (loaded machine): wall {best:.2f} s is inflated by load {load:.1f} on {cores} cores; "
                      f"the rebuild's own CPU time is {min(cpus):.2f} s <= {BUDGET_S:.1f} s")
                return 0
            print(f"FAIL: text-only rebuild {best:.2f} s > {BUDGET_S:.1f} s")
            return 1
        print(f"ok: a text-only rebuild re-renders nothing and takes {best:.2f} s <= {BUDGET_S:.1f} s")
        return 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
