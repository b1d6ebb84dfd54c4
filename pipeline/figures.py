"""The figure registry (docs/design.md §6): `@figure(...)` marks a scene function; `discover()` finds them all.

A figure is a function of its step (0-based) returning a `Stage`.  Ids look like
`part1/euler_axis`; a figure with `steps=k` is the same scene at k parameter values,
as the tutorial's repeated slides are.
"""

from __future__ import annotations

import difflib
import fnmatch
import hashlib
import importlib
import inspect
import json
import re
import sys
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.config import PACKAGE, paths
from pipeline.files import atomic_write_text

_ID = re.compile(r"^part[1-9]/[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class FigureSpec:
    id: str
    title: str
    steps: int
    func: Callable | None  # None: known from the index, its module not imported yet
    module: str
    source_file: str
    line: int = 0  # where @figure stands in source_file (0: unknown)

    @property
    def where(self) -> str:
        """'file:line' of the definition, for error messages."""
        return f"{self.source_file}:{self.line}" if self.line else self.source_file

    def load(self) -> Callable:
        """The scene function, importing its module if this spec came from the index."""
        if self.func is not None:
            return self.func
        importlib.import_module(self.module)
        spec = REGISTRY.figures.get(self.id)
        if spec is None or spec.func is None:
            raise LookupError(f"{self.id}: module {self.module} no longer defines this figure")
        return spec.func

    def stage(self, step: int):
        """Build the Stage of one step (0-based), checking what the scene returned."""
        from pipeline.stage import Stage

        if not 0 <= step < self.steps:
            raise ValueError(f"{self.id} has steps 0..{self.steps - 1}, not {step}")
        func = self.load()
        takes_step = bool(inspect.signature(func).parameters)
        out = func(step) if takes_step else func()
        if not isinstance(out, Stage):
            raise TypeError(f"{self.id}: the scene function must return a Stage, got {type(out).__name__}")
        return out

    def image_title(self, step: int) -> str:
        """The title drawn on the image of `step` (0-based): "(k/n)" is added for multi-step figures."""
        return self.title if self.steps == 1 else f"{self.title}  ({step + 1}/{self.steps})"

    def source_digest(self) -> str:
        """Hash of the scene module's source (an edit to it re-renders this figure)."""
        return hashlib.sha256(Path(self.source_file).read_bytes()).hexdigest()


@dataclass
class Registry:
    figures: dict[str, FigureSpec] = field(default_factory=dict)
    import_errors: dict[str, str] = field(default_factory=dict)  # module -> traceback

    def add(self, spec: FigureSpec) -> None:
        """Register `spec`; a second definition of the same id anywhere else is refused, naming both."""
        old = self.figures.get(spec.id)
        if old is not None and old.func is not None and (old.source_file, old.line) != (spec.source_file, spec.line):
            raise DuplicateFigure(f"figure id {spec.id!r} is defined twice: at {old.where} and at {spec.where}")
        self.figures[spec.id] = spec

    def select(self, patterns: list[str] | None) -> list[FigureSpec]:
        """Figures matching ids or glob patterns (all when none); unknown ids raise with close matches."""
        if not patterns:
            return [self.figures[k] for k in sorted(self.figures)]
        chosen: dict[str, FigureSpec] = {}
        for pat in patterns:
            hits = [k for k in self.figures if fnmatch.fnmatchcase(k, pat)]
            if not hits:
                close = difflib.get_close_matches(pat, self.figures.keys(), n=5, cutoff=0.5)
                hint = f"; did you mean: {', '.join(close)}?" if close else "; run `python -m pipeline list`"
                if self.import_errors:
                    failed = "; ".join(f"{m} ({tb.strip().splitlines()[-1]})" for m, tb in self.import_errors.items())
                    hint += f"; it may be defined in a scene module that failed to import: {failed}"
                raise UnknownFigure(f"unknown figure {pat!r}{hint}")
            for k in sorted(hits):
                chosen[k] = self.figures[k]
        return list(chosen.values())


class UnknownFigure(LookupError):
    pass


class DuplicateFigure(ValueError):
    """Two `@figure` definitions share one id."""


REGISTRY = Registry()


def figure(id: str, title: str, steps: int = 1):
    """Register a scene function as a figure.

    id:    "partN/name" (lower case, digits, underscores).
    title: shown on the image and in the deck.
    steps: how many parameter values the figure is shown at; the function gets the
           0-based step (a function with no parameters is allowed when steps == 1).
    """
    if not _ID.match(id):
        raise ValueError(f"figure id {id!r} must look like 'part1/name' (lower case, digits, underscores)")
    if not isinstance(steps, int) or steps < 1:
        raise ValueError(f"figure {id!r}: steps must be a positive integer, got {steps!r}")
    if not title:
        raise ValueError(f"figure {id!r} needs a title")

    def register(func):
        if steps > 1 and not inspect.signature(func).parameters:
            raise TypeError(f"figure {id!r} has {steps} steps, so its function must take the step")
        try:
            line = inspect.getsourcelines(func)[1]
        except (OSError, TypeError):
            line = 0
        REGISTRY.add(FigureSpec(id, title, steps, func, func.__module__, inspect.getsourcefile(func) or "", line))
        return func

    return register


def _scene_files(root: Path) -> list[Path]:
    return [p for p in sorted((root / "scenes").glob("part*/*.py"))]


def _index_key(root: Path) -> str:
    """Hash of every scene file and every pipeline module: anything a title or step count could come from."""
    h = hashlib.sha256()
    for p in [*sorted((root / "scenes").rglob("*.py")), *sorted(PACKAGE.rglob("*.py"))]:
        h.update(str(p).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def _index_check(figures: list) -> str:
    """Checksum of the index's own records, so an edited index is not trusted."""
    return hashlib.sha256(json.dumps(figures, sort_keys=True).encode()).hexdigest()


def _index_path() -> Path:
    return paths().cache / "registry-index.json"


def discover(root: Path | None = None, lazy: bool = False) -> Registry:
    """Import every `scenes/partN/*.py` (not starting with '_') and return the registry.

    A module that fails to import is recorded in `import_errors` with its traceback;
    the other modules still load.  With `lazy=True` and an index whose key (a hash of
    every scene file) is current, no scene module is imported: the specs come from the
    index and import their module when a stage is first needed (a no-op build stays fast).
    """
    root = Path(root) if root is not None else paths().root
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    index = _index_path()
    if lazy and index.exists():
        try:
            data = json.loads(index.read_text())
            if data.get("key") == _index_key(root) and data.get("check") == _index_check(data["figures"]):
                for f in data["figures"]:
                    if f["id"] not in REGISTRY.figures:
                        REGISTRY.figures[f["id"]] = FigureSpec(f["id"], f["title"], f["steps"], None, f["module"],
                                                               f["source_file"], f.get("line", 0))
                return REGISTRY
        except (OSError, ValueError, KeyError):
            pass  # a damaged index only costs the imports
    for path in _scene_files(root):
        if path.name.startswith("_"):
            continue
        name = f"scenes.{path.parent.name}.{path.stem}"
        if name in sys.modules:
            continue
        try:
            importlib.import_module(name)
        except Exception:
            sys.modules.pop(name, None)
            REGISTRY.import_errors[name] = traceback.format_exc()
    if not REGISTRY.import_errors:
        figures = [{"id": s.id, "title": s.title, "steps": s.steps, "module": s.module, "source_file": s.source_file,
                    "line": s.line} for s in REGISTRY.figures.values() if s.module.startswith("scenes.")]
        try:
            atomic_write_text(index, json.dumps({"key": _index_key(root), "check": _index_check(figures),
                                                 "figures": figures}, indent=1))
        except OSError:
            pass
    return REGISTRY
