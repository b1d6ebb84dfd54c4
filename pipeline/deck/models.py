"""Each figure step of the deck in 3D: its scene exported (`pipeline.deck.export`), cached by content.

The cache key is the step image's own content key from the build manifest (the stage digest:
meshes, materials, labels, camera; the scene source; the preset) plus the export version, so
a model is re-exported exactly when its image was re-rendered, and a text-only rebuild builds
no stage at all.  `figures/.deck-cache/models/<key>/` holds `scene.glb`, `scene.json` and
`scene.js`: the GLB (base64) and the JSON wrapped in a classic script, the one way a page
opened from file:// can read a binary file beside it (fetch and XHR are refused there).
The deck gets only the script (`models/<id>/stepK.js`); `python -m pipeline export` writes
the GLB and JSON.
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import shutil
from pathlib import Path

from pipeline.cache import Manifest, combine
from pipeline.config import paths
from pipeline.files import atomic_write_text

SCHEMA = "deck-model-1"


def cache_dir() -> Path:
    return paths().figures / ".deck-cache" / "models"


def model_key(image_key: str) -> str:
    from pipeline.deck.export import EXPORT_VERSION

    return combine(SCHEMA, EXPORT_VERSION, image_key)[:32]


def label_html(text: str) -> str:
    """A label's text for the 3D view: its `$...$` mathtext as MathML (the deck's converter), the rest escaped;
    plain text without the markup when the math does not convert."""
    from pipeline.deck.mathml import MathError, to_mathml

    out = []
    for k, piece in enumerate(re.split(r"(?<!\\)\$", text)):
        if k % 2 == 0:
            out.append(html.escape(piece))
            continue
        try:
            out.append(to_mathml(piece, False))
        except MathError:
            out.append(html.escape(re.sub(r"\\[A-Za-z]+|[{}^_]", "", piece)))
    return "".join(out)


def model_script(fig_step: str, glb: Path, scene: dict) -> str:
    scene = dict(scene, labels=[dict(lab, html=label_html(lab["text"])) for lab in scene["labels"]])
    data = base64.b64encode(Path(glb).read_bytes()).decode("ascii")
    return ("(window.DeckModels=window.DeckModels||{})[" + json.dumps(fig_step) + "]={scene:"
            + json.dumps(scene, ensure_ascii=False, separators=(",", ":")) + ',glb:"' + data + '"};\n')


def cached_model(spec, step: int, preset, manifest: Manifest) -> tuple[Path, bool]:
    """The model script of `spec`'s step (0-based) at `preset`, exporting it first if needed; (path, exported?).

    The step's image must be built (its manifest entry gives the key)."""
    entry = manifest.entries.get(Manifest.image_id(spec.id, step)) or {}
    if not entry.get("key"):
        raise LookupError(f"{spec.id} step {step + 1} has no image at preset {preset.key}: build it first")
    folder = cache_dir() / model_key(entry["key"])
    script = folder / "scene.js"
    if script.is_file():
        return script, False
    from pipeline.deck.export import export_stage

    stage = spec.stage(step)
    tmp = folder.with_name(f".{folder.name}.{os.getpid()}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    glb, js = export_stage(stage, tmp, "scene", preset.aspect)
    scene = json.loads(js.read_text(encoding="utf-8"))
    atomic_write_text(tmp / "scene.js", model_script(f"{spec.id}#{step + 1}", glb, scene))
    try:
        os.replace(tmp, folder)
    except OSError:  # another build exported it meanwhile
        shutil.rmtree(tmp, ignore_errors=True)
    return script, True
