"""Write one figure step's whole scene as plain arrays (npz) for another renderer.

    .venv/bin/python bench/peer/dump.py FIG STEP W H OUT.npz      (STEP 1-based)

What the project's renderer draws, from the same functions it uses: every shape's vertices, faces,
normals and vertex colours with its material (palette kind, colour, roughness, opacity), the placed
camera, and the studio (`pipeline.render.scene.studio_layout`: key soft box, grey environment,
vertex-albedo floor).  `bench/peer/cycles_render.py` reads it.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))


def dump(fig_id: str, step: int, width: int, height: int, out: Path) -> int:
    from pipeline.figures import discover
    from pipeline.palette import material
    from pipeline.render.materials import SHELL_ALPHA_SCALE, SHELL_SHADE
    from pipeline.render.scene import studio_layout

    reg = discover()
    if fig_id not in reg.figures:
        raise SystemExit(f"dump.py: unknown figure {fig_id!r}")
    stage = reg.figures[fig_id].stage(step - 1)
    camera = stage.placed_camera(width / height)
    studio = studio_layout(stage, camera, width, height)
    arrays, shapes = {}, []
    for i, sh in enumerate(stage.shapes):
        m = material(sh.look)
        arrays[f"v{i}"] = np.asarray(sh.mesh.vertices, np.float32)
        arrays[f"f{i}"] = np.asarray(sh.mesh.faces, np.int32)
        arrays[f"n{i}"] = np.asarray(sh.vertex_normals(), np.float32)
        if sh.colours is not None:
            arrays[f"c{i}"] = np.asarray(sh.colours, np.float32)[:, :3]
        shapes.append({"kind": m.kind, "colour": [float(c) for c in m.colour], "roughness": float(m.roughness),
                       "opacity": float(m.opacity), "vertex_colours": sh.colours is not None})
    if studio["floor"] is not None:
        v, f, a = studio["floor"]
        arrays.update(floor_v=v.astype(np.float32), floor_f=f.astype(np.int32), floor_a=a.astype(np.float32))
    key = studio["key"]
    info = {"figure": fig_id, "step": step, "width": width, "height": height, "shapes": shapes,
            "floor": studio["floor"] is not None, "env_radiance": float(studio["env_radiance"]),
            "shell_shade": SHELL_SHADE, "shell_alpha_scale": SHELL_ALPHA_SCALE,
            "camera": {"origin": [float(x) for x in camera.origin], "target": [float(x) for x in camera.target],
                       "up": [float(x) for x in camera.up], "fov": float(camera.fov)},
            "key": {"position": [float(x) for x in key["position"]], "target": [float(x) for x in key["target"]],
                    "side": float(key["side"]), "radiance": float(key["radiance"])}}
    arrays["info"] = np.frombuffer(json.dumps(info).encode(), dtype=np.uint8)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez(out, **arrays)
    return len(shapes)


if __name__ == "__main__":
    if len(sys.argv) != 6:
        raise SystemExit(__doc__)
    n = dump(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), Path(sys.argv[5]))
    print(f"{sys.argv[5]}: {n} shapes")
