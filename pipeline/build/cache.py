"""Content-hash cache keys and the build manifest.

Two keys per image (DESIGN.md §6):
- `source key`: hash of the figure's module source, the pipeline's own source, the
  preset, the render variant and the mitsuba/drjit versions.  Cheap (no scene is
  built), so a no-op build is fast.
- `content key`: hash of the canonical scene (mesh bytes with dtype and shape,
  materials, labels, camera, caption), the figure's source, the render code, the
  preset, the variant and the versions.  Exact: when the source key changed but the
  content did not (a comment edited in the algebra), nothing is re-rendered.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from dataclasses import asdict, is_dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
PIPELINE = ROOT / "pipeline"
# Sources whose edits can change pixels (render, geometry, algebra, palette, stage).
OUTPUT_SOURCES = ("algebra", "geometry", "render", "palette.py", "stage.py")
RENDER_SOURCES = ("render", "palette.py", "stage.py")  # what turns a scene into pixels


def _hash_tree(h, parts) -> None:
    for part in parts:
        path = PIPELINE / part
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            h.update(str(f.relative_to(ROOT)).encode())
            h.update(f.read_bytes())


_tree_cache: dict[tuple, str] = {}


def code_digest(parts=OUTPUT_SOURCES) -> str:
    """Hash of pipeline source files (computed once per process)."""
    parts = tuple(parts)
    if parts not in _tree_cache:
        h = hashlib.sha256()
        _hash_tree(h, parts)
        _tree_cache[parts] = h.hexdigest()
    return _tree_cache[parts]


def _feed(h, obj) -> None:
    """Canonical, type-tagged serialisation of scene data into a hash."""
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(f"nd{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    elif isinstance(obj, (bool, int, float, str, type(None))):
        h.update(f"{type(obj).__name__}:{obj!r};".encode())
    elif isinstance(obj, (list, tuple)):
        h.update(f"seq{len(obj)}[".encode())
        for x in obj:
            _feed(h, x)
        h.update(b"]")
    elif isinstance(obj, dict):
        h.update(f"map{len(obj)}{{".encode())
        for k in sorted(obj):
            _feed(h, k)
            _feed(h, obj[k])
        h.update(b"}")
    elif is_dataclass(obj):
        h.update(type(obj).__name__.encode())
        _feed(h, {k: v for k, v in asdict(obj).items()})
    elif isinstance(obj, np.generic):
        _feed(h, obj.item())
    else:
        raise TypeError(f"cannot hash {type(obj).__name__} into a cache key")


def stage_digest(stage) -> str:
    """Hash of everything in a Stage that can change its image."""
    h = hashlib.sha256()
    for s in stage.objects:
        _feed(h, [np.asarray(s.mesh.vertices), np.asarray(s.mesh.faces), s.vertex_normals(), s.colours])
        _feed(h, s.look)
    _feed(h, [(lab.text, lab.at, lab.colour, lab.size, tuple(lab.offset)) for lab in stage.labels])
    _feed(h, stage.camera)
    _feed(h, [stage.caption, stage.floor])
    return h.hexdigest()


def combine(*parts) -> str:
    h = hashlib.sha256()
    _feed(h, [str(p) for p in parts])
    return h.hexdigest()[:32]


def atomic_write_text(path: Path, text: str) -> None:
    """Write text so that readers see the old file or the new one, never half of one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class Manifest:
    """JSON record of every output of one preset: key, files, variant, timings.

    Stored at figures/<preset>/manifest.json; written after each image, atomically, so
    an interrupted build keeps what it finished.
    """

    VERSION = 1

    def __init__(self, path: Path):
        self.path = Path(path)
        self.entries: dict[str, dict] = {}
        if self.path.exists():
            try:
                data = json.loads(self.path.read_text())
                if data.get("version") == self.VERSION:
                    self.entries = data.get("images", {})
            except (json.JSONDecodeError, OSError):
                self.entries = {}  # a damaged manifest only costs a re-render

    @staticmethod
    def image_id(fig_id: str, step: int) -> str:
        return f"{fig_id}#{step + 1}"

    def fresh(self, image_id: str, key: str, field: str) -> dict | None:
        """The entry if its `field` key equals `key` and all its files still exist."""
        e = self.entries.get(image_id)
        if not e or e.get(field) != key:
            return None
        root = self.path.parent
        if all((root / rel).exists() for rel in e.get("files", {}).values()):
            return e
        return None

    def record(self, image_id: str, entry: dict) -> None:
        entry = dict(entry, written=time.strftime("%Y-%m-%dT%H:%M:%S"))
        self.entries[image_id] = entry
        self.save()

    def drop_missing(self, known: set[str]) -> list[str]:
        gone = [k for k in self.entries if k not in known]
        for k in gone:
            del self.entries[k]
        return gone

    def save(self) -> None:
        data = {"version": self.VERSION, "images": dict(sorted(self.entries.items()))}
        atomic_write_text(self.path, json.dumps(data, indent=1))
