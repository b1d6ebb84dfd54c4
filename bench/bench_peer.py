"""Time to a clean slide, the project's renderer against Blender Cycles on the same scene.

    make bench-peer [ARGS="--figure 'part2/rotation_line#1' --size 960x540"]
    .venv/bin/python bench/bench_peer.py [--figure FIG#STEP]... [--size WxH]... [--spp 4,16,64]

For each figure step and size: the scene is dumped once (bench/peer/dump.py: the project's meshes,
materials, camera and studio), each renderer makes its own converged reference (1024 spp + OIDN,
cached under figures/.bench-cache/peer/ by the dumped scene and that renderer's code), then at each spp
both render it as a whole process (imports, scene, compiles, render, OIDN: bench/peer/project_render.py
with .venv, and bench/peer/cycles_render.py with .venv-peer's `bpy`), interleaved, `--repeats` times.
Each image is scored by mean FLIP (LDR, after the sRGB curve) against its own renderer's reference.
--raw also scores each renderer's image before denoising.

"Time to clean" is the fastest whole-process wall time among the spp whose FLIP is <= 0.02 (the deck's bar
for a clean slide; not simply the fewest such spp: a power-of-two count can render faster than a smaller
one); the ratio column is project / Cycles (the goal is <= 0.5).  The machine's load average is
printed: seconds taken on a loaded machine are upper bounds, FLIP does not depend on load.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

DEFAULT_FIGURES = ("part3/frenet_vs_parallel#1", "part2/rotation_line#1")
CLEAN = 0.02
PROJECT_PY = ROOT / ".venv" / "bin" / "python"
PEER_PY = ROOT / ".venv-peer" / "bin" / "python"
PEER = ROOT / "bench" / "peer"


def run(cmd: list[str]) -> tuple[float, str]:
    """Run a whole process; (wall seconds, its last output line).  A failure stops the bench, naming it."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"bench_peer: {' '.join(map(str, cmd[:3]))} ... failed ({proc.returncode}):\n"
                         + (proc.stderr or proc.stdout)[-2000:])
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(("PROJECT", "CYCLES"))]
    return wall, lines[-1] if lines else ""


def render(who: str, fig: str, step: int, W: int, H: int, spp: int, npz: Path, out: Path, threads: int,
           denoise: bool = True):
    dn = "dn" if denoise else "raw"
    if who == "project":
        cmd = [str(PROJECT_PY), str(PEER / "project_render.py"), fig, str(step), str(W), str(H), str(spp), dn,
               str(out)]
    else:
        cmd = [str(PEER_PY), str(PEER / "cycles_render.py"), str(npz), str(spp), dn, str(out), str(threads)]
    return run(cmd)


def reference_key(who: str, npz: Path) -> str:
    """What a renderer's reference depends on: the dumped scene's arrays, and the renderer's own code (the
    project's render sources, which also hold what the dump does not: its studio's Mitsuba details; or
    cycles_render.py).  A change to either makes a new reference instead of scoring against a stale one."""
    from pipeline.cache import RENDER_SOURCES, code_digest, combine

    with np.load(npz) as d:  # the arrays, not the file: np.savez stamps the zip with the time
        arrays = combine(*(f"{k}:{d[k].dtype}:{d[k].shape}:{hashlib.sha256(d[k].tobytes()).hexdigest()}"
                           for k in sorted(d.files)))
    code = (code_digest(RENDER_SOURCES) if who == "project"
            else hashlib.sha256((PEER / "cycles_render.py").read_bytes()).hexdigest())
    return combine(arrays, code)[:12]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--figure", action="append",
                   help="FIG#STEP (1-based); repeatable (default: a tube and a shell figure)")
    p.add_argument("--size", action="append", help="WxH; repeatable (default 480x270 and 960x540)")
    p.add_argument("--spp", default="4,16,64", help="comma-separated spp to time (default 4,16,64)")
    p.add_argument("--ref-spp", type=int, default=1024)
    p.add_argument("--repeats", type=int, default=2, help="runs per renderer and spp, interleaved (default 2)")
    p.add_argument("--threads", type=int, default=os.cpu_count() or 2, help="Cycles threads (Dr.Jit uses all cores)")
    p.add_argument("--fresh", action="store_true", help="re-render the cached references")
    p.add_argument("--raw", action="store_true",
                   help="also score each renderer's image before denoising (one untimed run per spp): whether a "
                        "gap in FLIP is in the samples or in what OIDN makes of them")
    p.add_argument("--refs-only", action="store_true",
                   help="only make the missing references (the long part: run it ahead, untimed) and stop")
    args = p.parse_args(argv)
    if not PEER_PY.is_file():
        p.error(f"{PEER_PY} is missing: run `make bench-peer` (it builds .venv-peer with bpy from "
                "bench/peer/requirements.txt)")
    sizes = []
    for s in args.size or ("480x270", "960x540"):
        m = re.fullmatch(r"(\d+)x(\d+)", s)
        if not m:
            p.error(f"--size must be WxH, e.g. 480x270, got {s!r}")
        sizes.append((int(m[1]), int(m[2])))
    try:
        spps = [int(v) for v in args.spp.split(",")]
    except ValueError:
        p.error(f"--spp must be comma-separated integers, got {args.spp!r}")

    from pipeline.compare import flip_linear
    from pipeline.config import paths

    cache = paths().figures / ".bench-cache" / "peer"
    cache.mkdir(parents=True, exist_ok=True)
    print(f"load average {os.getloadavg()[0]:.1f}; references {args.ref_spp} spp + OIDN; clean = FLIP <= {CLEAN}")
    summary = []
    for item in args.figure or DEFAULT_FIGURES:
        fig, _, step = item.partition("#")
        step = int(step or 1)
        for W, H in sizes:
            tag = f"{fig.replace('/', '_')}-{step}-{W}x{H}"
            npz = cache / f"{tag}.npz"
            run([str(PROJECT_PY), str(PEER / "dump.py"), fig, str(step), str(W), str(H), str(npz)])
            refs = {}
            for who in ("project", "cycles"):
                ref = cache / f"{tag}-{who}-ref{args.ref_spp}-{reference_key(who, npz)}.npy"
                if args.fresh or not ref.is_file():
                    wall, _ = render(who, fig, step, W, H, args.ref_spp, npz, ref, args.threads)
                    print(f"{item} {W}x{H}: {who} reference in {wall:.0f} s", flush=True)
                refs[who] = np.load(ref)
            if args.refs_only:
                continue
            print(f"\n{item} at {W}x{H}")
            print(f"{'spp':>5s} | {'project wall s':>15s} {'FLIP':>7s} | {'Cycles wall s':>14s} {'FLIP':>7s}"
                  + (f" | {'raw FLIP: project':>17s} {'Cycles':>7s}" if args.raw else ""))
            rows = {}
            for spp in spps:
                walls = {"project": [], "cycles": []}
                for _ in range(args.repeats):
                    for who in ("project", "cycles"):
                        out = cache / f"{tag}-{who}-{spp}.npy"
                        wall, _ = render(who, fig, step, W, H, spp, npz, out, args.threads)
                        walls[who].append(wall)
                flips = {who: flip_linear(refs[who], np.load(cache / f"{tag}-{who}-{spp}.npy")) for who in walls}
                rows[spp] = {who: (min(walls[who]), max(walls[who]), flips[who]) for who in walls}
                pr, cy = rows[spp]["project"], rows[spp]["cycles"]
                raw = ""
                if args.raw:
                    raws = {}
                    for who in ("project", "cycles"):
                        out = cache / f"{tag}-{who}-{spp}-raw.npy"
                        render(who, fig, step, W, H, spp, npz, out, args.threads, denoise=False)
                        raws[who] = flip_linear(refs[who], np.load(out))
                    raw = f" | {raws['project']:17.4f} {raws['cycles']:7.4f}"
                print(f"{spp:5d} | {pr[0]:6.1f}–{pr[1]:<6.1f}  {pr[2]:7.4f} | {cy[0]:6.1f}–{cy[1]:<6.1f} {cy[2]:7.4f}"
                      + raw, flush=True)
            clean = {}
            for who in ("project", "cycles"):
                ok = [(r[who][0], spp) for spp, r in sorted(rows.items()) if r[who][2] <= CLEAN]
                clean[who] = (min(ok)[1], min(ok)[0]) if ok else None
            summary.append((item, W, H, clean))
    if args.refs_only:
        return 0
    print("\ntime to clean (the fastest whole-process wall time of an spp with FLIP <= 0.02)")
    print(f"{'figure':32s} {'size':>8s} | {'project':>14s} | {'Cycles':>14s} | {'ratio':>6s}")
    for item, W, H, clean in summary:
        cell = {w: (f"{c[1]:6.1f} s @{c[0]:<4d}" if c else f"not ≤{max(spps)} spp") for w, c in clean.items()}
        ratio = (f"{clean['project'][1] / clean['cycles'][1]:6.2f}" if clean["project"] and clean["cycles"]
                 else "   n/a")
        print(f"{item:32s} {W:>4d}x{H:<4d}| {cell['project']:>14s} | {cell['cycles']:>14s} | {ratio}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
