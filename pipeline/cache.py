"""Content-hash cache keys and the build manifest.

Two keys per image (docs/design.md §6):
- `source key`: hash of every project module the figure's module imports (transitively:
  scene helpers and pipeline code alike, found by reading their imports), the render
  code, the figure's title and step count, the preset, the render variant and the
  mitsuba/drjit versions.  Cheap (no scene is built), so a no-op build is fast.
- `content key`: hash of the canonical scene (mesh bytes with dtype and shape,
  materials, labels, camera, caption), the figure's source, the render code, the
  preset, the variant and the versions.  Exact: when the source key changed but the
  content did not (a comment edited in the algebra), nothing is re-rendered.
"""

from __future__ import annotations

import ast
import fcntl
import hashlib
import json
import os
import time
from dataclasses import fields, is_dataclass
from pathlib import Path

import numpy as np

from pipeline.config import PACKAGE
from pipeline.files import atomic_write_text

ROOT = PACKAGE.parent
PIPELINE = PACKAGE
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


# ---------------------------------------------------------------------------------------------
# the project modules a figure imports


def imports_of(path: Path, root: Path) -> set[str]:
    """Every module the file `path` (module of the package tree under `root`) imports, anywhere in it.

    Relative imports are resolved; `from pkg import name` counts as importing `pkg.name` when that
    is a module under `root`, else `pkg`.
    """
    path = Path(path)
    data = path.read_bytes()
    memo = _imports_memo()
    key = f"{path}|{root}|{hashlib.sha1(data).hexdigest()}"  # the file's content: an edit is a new entry
    if key not in memo:  # parse each file once, not once per figure whose closure walks it
        memo[key] = sorted(_parse_imports(path, root, data))
        _imports_dirty.append(key)
    return set(memo[key])


_imports: dict[str, list[str]] = {}
_imports_dirty: list[str] = []


def _imports_path() -> Path:
    from pipeline.config import paths

    return paths().cache / "imports.json"


def _imports_memo() -> dict[str, list[str]]:
    """The imports of every file read so far, by content, kept across processes in .cache/imports.json
    (a fresh `python -m pipeline deck` would otherwise parse some 80 files: about 1 s of a 2 s budget)."""
    if not _imports:
        _imports["#"] = []
        try:
            stored = json.loads(_imports_path().read_text())
            if isinstance(stored, dict):
                _imports.update({k: v for k, v in stored.items() if isinstance(v, list)})
        except (OSError, ValueError):
            pass
    return _imports


def save_imports_memo() -> None:
    """Write the imports learnt in this process to .cache/imports.json (entries of edited files are dropped)."""
    if not _imports_dirty:
        return
    live = {k: v for k, v in _imports.items() if k != "#" and _still_current(k)}
    try:
        atomic_write_text(_imports_path(), json.dumps(live, sort_keys=True))
    except OSError:
        pass
    _imports_dirty.clear()


def _still_current(key: str) -> bool:
    path, _, digest = key.rpartition("|")
    try:
        return hashlib.sha1(Path(path.rpartition("|")[0]).read_bytes()).hexdigest() == digest
    except OSError:
        return False


def _parse_imports(path: Path, root: Path, data: bytes) -> set[str]:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
        package = parts
    else:
        package = parts[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(data.decode("utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.add(sub if module_file(sub, root) else target)
    out.discard("__future__")
    return out


def module_file(name: str, root: Path) -> Path | None:
    """The file of module `name` in the tree under `root` (`a/b.py` or `a/b/__init__.py`), or None."""
    if not name:
        return None
    p = Path(root).joinpath(*name.split("."))
    for f in (p.with_suffix(".py"), p / "__init__.py"):
        if f.is_file():
            return f
    return None


_closure_memo: dict[tuple[str, str], list[Path]] = {}
_file_memo: dict[tuple[str, Path], Path | None] = {}


def _resolved_module_file(name: str, root: Path) -> Path | None:
    """module_file(name, root).resolve(), remembered for this process (`clear_memo` forgets): each
    figure's closure asks for the same few hundred names."""
    key = (name, root)
    if key not in _file_memo:
        f = module_file(name, root)
        _file_memo[key] = f.resolve() if f is not None else None
    return _file_memo[key]


def clear_memo() -> None:
    """Forget the module closures and code digests computed in this process (after source edits)."""
    _closure_memo.clear()
    _tree_cache.clear()
    _file_memo.clear()


def module_files(module: str, source_file: str | os.PathLike | None = None) -> list[Path]:
    """The files of `module` and of every project module it imports, transitively, sorted.

    Project modules are those of `module`'s own tree (found from `source_file`, or under this
    checkout) and of the `pipeline` package; third-party and standard-library imports are not followed.
    """
    if source_file is None:
        source_file = module_file(module, ROOT)
        if source_file is None:
            raise LookupError(f"module {module} is not in {ROOT}")
    source_file = Path(source_file).resolve()
    depth = module.count(".") + (1 if source_file.name == "__init__.py" else 0)
    root = source_file.parents[depth]
    memo_key = (module, str(source_file))
    if memo_key in _closure_memo:
        return _closure_memo[memo_key]
    roots = [root] if root == ROOT else [root, ROOT]
    seen: dict[Path, None] = {}
    stack = [(source_file, root)]
    while stack:
        f, r = stack.pop()
        if f in seen:
            continue
        seen[f] = None
        # a module's parent packages run first on import: their __init__ files count too
        rel = f.relative_to(r).parts
        parents = [r.joinpath(*rel[:k]) / "__init__.py" for k in range(1, len(rel))]
        stack += [(p, r) for p in parents if p.is_file()]
        for name in imports_of(f, r):
            for rr in roots:
                g = _resolved_module_file(name, rr)
                if g is not None:
                    stack.append((g, rr))
                    break
    out = sorted(seen)
    _closure_memo[memo_key] = out
    save_imports_memo()
    return out


def files_digest(paths) -> str:
    """Hash of files' names (relative to the checkout where they lie in it) and contents."""
    h = hashlib.sha256()
    for f in paths:
        f = Path(f)
        h.update((str(f.relative_to(ROOT)) if f.is_relative_to(ROOT) else f.name).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


_SCALARS = (bool, int, float, str, type(None))


def _scalar(v) -> str:
    return f"{type(v).__name__}:{v!r};"


def _feed(h, obj, plain: bool = False) -> None:
    """Canonical, type-tagged serialisation of scene data into a hash.

    A dataclass is its type name and then its fields as a mapping; dataclasses nested in it (``plain``)
    are their fields alone (the bytes ``dataclasses.asdict`` gave, without its deep copy).  Sequences of
    plain points (tuples of scalars: a camera's fit points) are serialised in bulk, to the same bytes.
    """
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(f"nd{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    elif isinstance(obj, _SCALARS):
        h.update(_scalar(obj).encode())
    elif isinstance(obj, (list, tuple)):
        h.update(f"seq{len(obj)}[".encode())
        run: list[str] = []
        for x in obj:
            if type(x) is tuple and all(isinstance(v, _SCALARS) for v in x):
                run.append(f"seq{len(x)}[" + "".join(_scalar(v) for v in x) + "]")
                continue
            if run:
                h.update("".join(run).encode())
                run.clear()
            _feed(h, x, plain)
        if run:
            h.update("".join(run).encode())
        h.update(b"]")
    elif isinstance(obj, dict):
        h.update(f"map{len(obj)}{{".encode())
        for k in sorted(obj):
            _feed(h, k, plain)
            _feed(h, obj[k], plain)
        h.update(b"}")
    elif is_dataclass(obj):
        if not plain:
            h.update(type(obj).__name__.encode())
        _feed(h, {f.name: getattr(obj, f.name) for f in fields(obj)}, True)
    elif isinstance(obj, np.generic):
        _feed(h, obj.item(), plain)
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
    if stage.studio_bounds is not None:  # the studio box moves the light and floor (older keys stay valid)
        _feed(h, ["studio_bounds", *stage.studio_bounds])
    return h.hexdigest()


def combine(*parts) -> str:
    h = hashlib.sha256()
    _feed(h, [str(p) for p in parts])
    return h.hexdigest()[:32]


def file_check(path: Path) -> dict:
    """Size and SHA-256 of a written file, as the manifest records them."""
    data = Path(path).read_bytes()
    return {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}


class Manifest:
    """JSON record of every output of one preset: keys, files (with size and hash), variant, timings.

    Stored at figures/<preset>/manifest.json; written after each image, atomically, under an OS
    file lock and merged with what is on disk, so overlapping builds keep each other's entries and an
    interrupted build keeps what it finished.
    """

    VERSION = 2

    def __init__(self, path: Path):
        self.path = Path(path)
        self.entries: dict[str, dict] = self._load()

    def _load(self) -> dict[str, dict]:
        try:
            data = json.loads(self.path.read_text())
            if isinstance(data, dict) and data.get("version") == self.VERSION and isinstance(data.get("images"), dict):
                return data["images"]
        except (json.JSONDecodeError, OSError, UnicodeDecodeError):
            pass  # a missing or damaged manifest only costs a re-render
        return {}

    def _locked(self):
        """An exclusive OS lock on `manifest.json.lock` for one read-merge-write."""
        import contextlib

        @contextlib.contextmanager
        def lock():
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path.with_name(self.path.name + ".lock"), os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX)
                yield
            finally:
                fcntl.flock(fd, fcntl.LOCK_UN)
                os.close(fd)

        return lock()

    @staticmethod
    def image_id(fig_id: str, step: int) -> str:
        return f"{fig_id}#{step + 1}"

    @staticmethod
    def frame_id(fig_id: str, frame: int) -> str:
        """The entry of animation frame `frame` (0-based): 'part2/x@f017'."""
        return f"{fig_id}@f{frame:03d}"

    @staticmethod
    def video_id(fig_id: str) -> str:
        """The entry of an animation's MP4: 'part2/x@video'."""
        return f"{fig_id}@video"

    def fresh(self, image_id: str, key: str, field: str) -> dict | None:
        """The entry if its `field` key equals `key` and its files exist with the recorded sizes."""
        e = self.entries.get(image_id)
        if not e or e.get(field) != key:
            return None
        checks = e.get("checks", {})
        for kind, rel in e.get("files", {}).items():
            f = self.path.parent / rel
            want = checks.get(kind, {}).get("size")
            try:
                if want is None or f.stat().st_size != want:
                    return None
            except OSError:
                return None
        return e

    def damaged(self, image_id: str) -> list[Path]:
        """The files of `image_id` that are missing or differ from the recorded size and hash."""
        e = self.entries.get(image_id) or {}
        bad = []
        for kind, rel in e.get("files", {}).items():
            f = self.path.parent / rel
            want = e.get("checks", {}).get(kind)
            try:
                if want is None or file_check(f) != want:
                    bad.append(f)
            except OSError:
                bad.append(f)
        return bad

    def record(self, image_id: str, entry: dict) -> None:
        """Add or replace one entry (with its files' sizes and hashes), merged into the file on disk."""
        entry = dict(entry, written=time.strftime("%Y-%m-%dT%H:%M:%S"))
        if "checks" not in entry:
            entry["checks"] = {k: file_check(self.path.parent / rel) for k, rel in entry.get("files", {}).items()
                               if (self.path.parent / rel).is_file()}
        with self._locked():
            self.entries = self._load()
            self.entries[image_id] = entry
            self._save()

    def drop(self, image_ids) -> None:
        """Remove entries, merged into the file on disk."""
        with self._locked():
            self.entries = self._load()
            for k in image_ids:
                self.entries.pop(k, None)
            self._save()

    def _save(self) -> None:
        data = {"version": self.VERSION, "images": dict(sorted(self.entries.items()))}
        atomic_write_text(self.path, json.dumps(data, indent=1))
