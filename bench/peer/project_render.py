"""Render one figure step with the project's renderer (render_stage, no label overlay); write linear RGB.

    .venv/bin/python bench/peer/project_render.py FIG STEP W H SPP dn|raw OUT.npy     (STEP 1-based)

The whole process is what the peer bench times (imports, scene build, kernel compiles, render, OIDN),
as a user running one figure would pay.  Prints: PROJECT spp=... render_s=... process_s=...
"""

import sys
import time

T_START = time.perf_counter()

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


def main(fig_id, step, width, height, spp, denoise, out):
    from pipeline.figures import discover
    from pipeline.presets import get_preset
    from pipeline.render import render_stage

    stage = discover(lazy=True).figures[fig_id].stage(step - 1)  # imports only this figure's module
    preset = get_preset("draft").override(width=width, height=height, spp=spp, denoise=denoise)
    t0 = time.perf_counter()
    res = render_stage(stage, preset, seed=1)
    render_s = time.perf_counter() - t0
    np.save(out, res.color)
    print(f"PROJECT spp={spp} dn={denoise} render_s={render_s:.2f} process_s={time.perf_counter() - T_START:.2f}")


if __name__ == "__main__":
    if len(sys.argv) != 8:
        raise SystemExit(__doc__)
    a = sys.argv
    main(a[1], int(a[2]), int(a[3]), int(a[4]), int(a[5]), a[6] == "dn", a[7])
