"""Distributed builds: wall time of 48 cold ci images serial vs `--workers 1` vs `--workers 2`, in one run.

    .venv/bin/python bench/bench_dask.py [--figures 'part1/*' 'part4/*'] [--quality ci]

Each build is a fresh `python -m pipeline build` into a throwaway figures folder (PIPELINE_FIGURES_DIR;
PIPELINE_CACHE_DIR too, warmed once by `list` so the variant probe is not timed), so every image is a
cold render and the user's figures/ are never touched.  The table gives the wall time, the cluster's
start-up (LocalCluster and workers' first import), and per image: the time, and the overhead the cluster
adds around a worker's render (reading the encoded files back, transfer to the client, writing them
there), as the build's summary line measures it.  The outputs of the three builds are compared byte for byte.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# 'part1/*' has 32 steps and 'part4/*' 16 at the ci preset (the animation there renders no frames at ci).
DEFAULT = ["part1/*", "part4/*"]
SUMMARY = re.compile(r"\]: (\d+) rendered.*? in ([\d.]+)s")
CLUSTER = re.compile(r"connected in ([\d.]+)s\); per image pack ([\d.]+) ms, transfer ([\d.]+) ms, store ([\d.]+) ms")


def build(figures: list[str], quality: str, env: dict, extra: list[str]) -> dict:
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "pipeline", "build", *figures, "-q", quality, "--no-progress", *extra],
                       cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    text = " ".join(r.stderr.split())  # the summary may be wrapped to the console width
    if r.returncode != 0:
        raise SystemExit(f"build {' '.join(extra) or 'serial'} failed:\n{r.stderr[-3000:]}")
    m = SUMMARY.search(text)
    c = CLUSTER.search(text)
    return {"wall": wall, "images": int(m.group(1)), "connect": float(c.group(1)) if c else 0.0,
            "overhead_ms": sum(float(c.group(k)) for k in (2, 3, 4)) if c else 0.0,
            "parts": tuple(float(c.group(k)) for k in (2, 3, 4)) if c else None}


def outputs(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.suffix in (".png", ".exr")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figures", nargs="+", default=DEFAULT, help="figure ids or globs (default: 48 ci images)")
    ap.add_argument("--quality", default="ci")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-dask-") as tmp:
        tmp = Path(tmp)
        base = dict(os.environ, PIPELINE_CACHE_DIR=str(tmp / "cache"))
        base.pop("DASK_SCHEDULER_ADDRESS", None)
        subprocess.run([sys.executable, "-m", "pipeline", "list"], cwd=ROOT, env=base, capture_output=True)
        rows, outs = [], {}
        for name, extra in (("serial", []), ("--workers 1", ["--workers", "1"]), ("--workers 2", ["--workers", "2"])):
            folder = tmp / name.strip("-").replace(" ", "")
            res = build(args.figures, args.quality, dict(base, PIPELINE_FIGURES_DIR=str(folder)), extra)
            rows.append((name, res))
            outs[name] = outputs(folder)
        load = os.getloadavg()
    serial = rows[0][1]
    print(f"distributed build of {serial['images']} cold {args.quality} images ({' '.join(args.figures)}); "
          f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}, {os.cpu_count()} cores")
    print(f"  {'build':12s} {'wall s':>7s} {'cluster start s':>15s} {'s / image':>9s} {'speed-up':>8s} "
          f"{'overhead ms / image (pack + transfer + store)':>46s}")
    for name, r in rows:
        per = (r["wall"] - r["connect"]) / max(r["images"], 1)
        over = "-"
        if r["parts"]:
            over = f"{r['overhead_ms']:.1f} (" + " + ".join(f"{x:.1f}" for x in r["parts"]) + ")"
        print(f"  {name:12s} {r['wall']:7.1f} {r['connect']:15.1f} {per:9.2f} {serial['wall'] / r['wall']:8.2f} "
              f"{over:>46s}")
    same = all(o == outs["serial"] for o in outs.values()) and bool(outs["serial"])
    print(f"  outputs byte-identical across the three builds: {'yes' if same else 'NO'}")
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
