"""A figure step's whole scene for another renderer: GLB meshes plus a JSON of camera, lights,
materials, floor and labels (docs/design.md §5: the studio is placed relative to the camera
and the scene's bounding sphere, so a scene is these numbers, not a lookup in this code).

The deck's 3D views (three.js) read exactly this; so can a user taking a figure into Blender
(`python -m pipeline export part2/rotation_line --step 2 OUT/`).

The GLB is `pipeline.geometry.export`'s: one node per shape, named ``"000_<name>"``,
``"001_<name>"``, ... in stage order, with linear-RGB vertex colours (``COLOR_0``; the
material's colour where the shape has none) and the material's opacity as alpha.  The JSON's
``materials`` list is in the same order.  Everything is in the scene's own frame and units, z up,
right-handed, vertices unrotated (glTF's convention is y up: Blender's importer turns a glTF's
y-up into its z-up, so rotate the imported objects by +90 degrees about x to undo it).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from pipeline.files import atomic_write_text
from pipeline.palette import linear_to_srgb, to_hex

# The geometry and the studio (trimesh, scipy) are imported where a scene is exported, not here:
# the deck imports this module for EXPORT_VERSION on every build, text-only rebuilds included.

#: Bump when the files written change, so caches keyed on it (the deck's GLB cache) re-export.
EXPORT_VERSION = 1
ASPECT = 16 / 9


def _floats(v) -> list[float]:
    return [round(float(x), 6) for x in np.asarray(v, dtype=np.float64).ravel()]


def scene_description(stage, aspect: float = ASPECT, width: int = 1920) -> dict:
    """Camera, lights, materials, floor and labels of `stage`, as the renderer places them.

    Parameters
    ----------
    stage : Stage
        The figure step.
    aspect : float
        Image width / height (the camera is fitted to it, as for the render).
    width : int
        Image width in pixels the key light is kept out of (its placement depends on it).

    Returns
    -------
    dict
        JSON-ready: ``camera`` (position, target, up, horizontal and vertical fov in degrees,
        aspect), ``lights`` (a uniform environment and the key soft box), ``floor``,
        ``materials`` (one per GLB node, in order), ``labels``, ``bounds``.

    Examples
    --------
    >>> from pipeline.geometry import sphere
    >>> from pipeline.stage import Camera, Stage
    >>> d = scene_description(Stage([sphere(radius=1.0)], camera=Camera.looking_at(distance=8)))
    >>> round(d["camera"]["fov_x"], 3), len(d["materials"])
    (30.0, 1)
    """
    from pipeline.render.scene import ENV_RADIANCE, FLOOR_GAP, FLOOR_MIN_ALBEDO, FLOOR_RADIUS, studio_layout

    height = max(1, round(width / aspect))
    cam = stage.placed_camera(aspect)
    studio = studio_layout(stage, cam, width, height)  # the render's own studio (docs/design.md §5)
    c, r, key = studio["centre"], studio["radius"], studio["key"]
    lo, hi = (np.asarray(b, dtype=np.float64) for b in stage.studio_box())
    fov_x = float(cam.fov)
    fov_y = math.degrees(2 * math.atan(math.tan(math.radians(fov_x) / 2) / aspect))
    materials = []
    for i, s in enumerate(stage.objects):  # a Stage holds its shapes flattened, in the GLB's order
        m = s.look
        materials.append({
            "node": f"{i:03d}_{s.name or 'shape'}", "name": s.name, "kind": m.kind,
            "colour": _floats(m.colour), "colour_hex": to_hex(m.colour), "roughness": float(m.roughness),
            "opacity": float(m.opacity), "vertex_colours": s.colours is not None,
        })
    background = float(linear_to_srgb(np.array([ENV_RADIANCE]))[0])
    return {
        "format": "pipeline-scene", "version": EXPORT_VERSION, "units": "scene", "up": "+z",
        "camera": {"position": _floats(cam.origin), "target": _floats(cam.target), "up": _floats(cam.up),
                   "fov_x": fov_x, "fov_y": round(fov_y, 6), "aspect": round(float(aspect), 6),
                   "projection": "perspective"},
        "lights": {
            "environment": {"type": "constant", "radiance": [ENV_RADIANCE] * 3,
                            "background_srgb": "#" + f"{round(255 * background):02x}" * 3},
            "key": {"type": "rectangle", "position": _floats(key["position"]), "target": _floats(key["target"]),
                    "side": round(float(key["side"]), 6), "radiance": round(float(key["radiance"]), 6),
                    "up": [0.0, 0.0, 1.0]},
        },
        "floor": {"enabled": bool(stage.floor), "centre": _floats([c[0], c[1], float(lo[2]) - FLOOR_GAP * r]),
                  "radius": round(FLOOR_RADIUS * r, 6), "kind": "shadow catcher",
                  "min_albedo": FLOOR_MIN_ALBEDO},
        "materials": materials,
        "labels": [{"text": lab.text, "at": _floats(lab.at), "colour": lab.colour, "size": float(lab.size),
                    "offset": _floats(lab.offset)} for lab in stage.labels],
        "caption": stage.caption,
        "bounds": {"centre": _floats(c), "radius": round(float(r), 6), "min": _floats(lo), "max": _floats(hi)},
    }


def export_stage(stage, out_dir, name: str = "scene", aspect: float = ASPECT) -> tuple[Path, Path]:
    """Write `stage` as ``<out_dir>/<name>.glb`` and ``<out_dir>/<name>.json`` (both atomically).

    Parameters
    ----------
    stage : Stage
        The figure step to export.
    out_dir : str or Path
        The folder (created if missing).
    name : str
        The files' stem.
    aspect : float
        The image aspect the camera is fitted to (16:9, as every preset's).

    Returns
    -------
    (Path, Path)
        The GLB and the JSON written.
    """
    from pipeline.geometry.export import export as export_meshes

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    desc = scene_description(stage, aspect)
    glb = export_meshes(stage.objects, out_dir / f"{name}.glb")
    js = out_dir / f"{name}.json"
    atomic_write_text(js, json.dumps(desc, indent=1, ensure_ascii=False) + "\n")
    return glb, js
