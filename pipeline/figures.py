"""The figure registry (docs/design.md §6): `@figure(...)` marks a scene function; `discover()` finds them all.

A figure is a function of its step (0-based) returning a `Stage`.  Ids look like
`part1/euler_axis`; a figure with `steps=k` is the same scene at k parameter values,
as the tutorial's repeated slides are.

An animated figure (`frames=N`) is also a function of a continuous parameter: called
as `func(t=t)` with t = k / (N - 1) for frame k, it returns the Stage of that moment.
Its stills are still `func(step)`, so one function serves both::

    @figure("part2/x_motion", "...", steps=2, frames=120, fps=30)
    def x_motion(step=None, *, t=None):
        t = (0.0, 1.0)[step] if t is None else t
        ...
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
    frames: int = 0  # frames of the animation (0: a still figure)
    fps: int = 30
    samples: tuple = ()  # ((preset name, spp), ...): the stills' beauty samples where the preset's are not enough

    def still_preset(self, preset):
        """The preset this figure's stills render at: `preset` with `spp` from `samples` for its name (same
        key and folder; the executor adds the budget to the stills' source and content keys).  An `--spp`
        override wins.  Animation frames keep the preset's `frame_spp`."""
        from dataclasses import replace

        spp = dict(self.samples).get(preset.name)
        if spp is None or spp == preset.spp or any(k == "spp" for k, _ in preset.overrides):
            return preset
        return replace(preset, spp=spp)

    @property
    def animated(self) -> bool:
        return self.frames > 0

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

    def frame_t(self, frame: int) -> float:
        """The parameter t in [0, 1] of frame `frame` (0-based): frame / (frames - 1)."""
        if not self.animated:
            raise ValueError(f"{self.id} is not an animation (declare frames=N in @figure)")
        if not 0 <= frame < self.frames:
            raise ValueError(f"{self.id} has frames 0..{self.frames - 1}, not {frame}")
        return frame / (self.frames - 1) if self.frames > 1 else 0.0

    def frame_stage(self, frame: int):
        """Build the Stage of one animation frame (0-based): the scene function called with t=frame_t(frame)."""
        from pipeline.stage import Stage

        t = self.frame_t(frame)
        out = self.load()(t=t)
        if not isinstance(out, Stage):
            raise TypeError(f"{self.id}: the scene function must return a Stage, got {type(out).__name__}")
        return out

    def frame_indices(self, max_frames: int | None = None) -> list[int]:
        """The frames to render: all of them, or `max_frames` of them evenly spread, first and last kept
        (a reduced preset renders a subset of the full animation's frames, at the same t)."""
        if not self.animated or max_frames == 0:
            return []
        if max_frames is None or max_frames >= self.frames:
            return list(range(self.frames))
        if max_frames == 1:
            return [0]
        return sorted({round(k * (self.frames - 1) / (max_frames - 1)) for k in range(max_frames)})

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


_STEADY_BOXES: dict = {}  # stage_at -> its studio box over the whole motion


def motion_frame(stage_at, stills, step: int | None = None, t: float | None = None):
    """Frame `t` of an animation, or its still `step` (at t = stills[step]), as a Stage carrying the
    studio box over the whole motion (`pipeline.stage.steady_studio_bounds(stage_at)`, computed once
    per `stage_at`), so the key light and floor stay put while the subject moves.

    An animated figure's function is then one line::

        @figure("part4/two_reflections_motion", "...", steps=len(STILLS), frames=120)
        def two_reflections_motion(step=None, *, t=None):
            return motion_frame(_stage, STILLS, step, t)

    Parameters
    ----------
    stage_at : callable
        t -> Stage, the animation's frame at parameter t in [0, 1] (a module-level function: the box
        is remembered per function).
    stills : sequence of float
        The t of each still step.
    step, t : int or None, float or None
        Exactly one of them: the still's 0-based step, or the frame's t.

    Returns
    -------
    Stage
    """
    from dataclasses import replace

    from pipeline.stage import steady_studio_bounds

    if (step is None) == (t is None):
        raise ValueError(f"motion_frame needs exactly one of step and t, got step={step!r}, t={t!r}")
    if step is not None and not 0 <= step < len(stills):
        raise ValueError(f"step must be in 0..{len(stills) - 1} (one per still), got {step!r}")
    if stage_at not in _STEADY_BOXES:
        _STEADY_BOXES[stage_at] = steady_studio_bounds(stage_at)
    stage = stage_at(float(stills[step]) if t is None else float(t))
    return replace(stage, studio_bounds=_STEADY_BOXES[stage_at])


def _samples(fig_id: str, samples: dict | None) -> tuple:
    """@figure's `samples`, checked: known preset names, counts a preset accepts; as sorted pairs."""
    from pipeline.presets import PRESETS, get_preset

    if samples is None:
        return ()
    if not isinstance(samples, dict):
        raise TypeError(f"figure {fig_id!r}: samples must be a dict {{preset name: spp}}, got {type(samples).__name__}")
    for name, spp in samples.items():
        if name not in PRESETS:
            raise ValueError(f"figure {fig_id!r}: samples names an unknown preset {name!r}; "
                             f"known: {', '.join(PRESETS)}")
        try:
            get_preset(name).override(spp=spp)
        except ValueError as e:
            raise ValueError(f"figure {fig_id!r}: samples[{name!r}]: {e}") from None
    return tuple(sorted(samples.items()))


def figure(id: str, title: str, steps: int = 1, frames: int = 0, fps: int = 30, samples: dict | None = None):
    """Register a scene function as a figure.

    id:     "partN/name" (lower case, digits, underscores).
    title:  shown on the image and in the deck.
    steps:  how many parameter values the figure is shown at; the function gets the
            0-based step (a function with no parameters is allowed when steps == 1).
    frames: 0 for a still figure; N >= 2 makes it an animation of N frames, the function
            then also takes a keyword-only `t` in [0, 1] (frame k has t = k / (N - 1)).
            Every frame must have the same scene structure (shapes, materials, vertex
            counts) and the same camera, so Dr.Jit compiles once (docs/design.md §5).
    fps:    frames per second of the animation's video.
    samples: {preset name: spp} for the stills of a figure that the preset's spp leaves noisier than
            the deck's bar (mean FLIP <= 0.02 against the converged image, bench/bench_clean.py),
            e.g. {"draft": 64}; a count the multijitter sampler keeps.  Frames are not affected.
    """
    if not _ID.match(id):
        raise ValueError(f"figure id {id!r} must look like 'part1/name' (lower case, digits, underscores)")
    if not isinstance(steps, int) or steps < 1:
        raise ValueError(f"figure {id!r}: steps must be a positive integer, got {steps!r}")
    if not title:
        raise ValueError(f"figure {id!r} needs a title")
    if not isinstance(frames, int) or isinstance(frames, bool) or frames < 0 or frames == 1:
        raise ValueError(f"figure {id!r}: frames must be 0 (a still) or an integer >= 2, got {frames!r}")
    if not isinstance(fps, int) or isinstance(fps, bool) or not 1 <= fps <= 120:
        raise ValueError(f"figure {id!r}: fps must be an integer from 1 to 120, got {fps!r}")
    budget = _samples(id, samples)

    def register(func):
        params = inspect.signature(func).parameters
        if steps > 1 and not params:
            raise TypeError(f"figure {id!r} has {steps} steps, so its function must take the step")
        if frames and ("t" not in params or params["t"].kind is not inspect.Parameter.KEYWORD_ONLY):
            raise TypeError(f"figure {id!r} has {frames} frames, so its function must take a keyword-only t, "
                            "e.g. def f(step=None, *, t=None)")
        try:
            line = inspect.getsourcelines(func)[1]
        except (OSError, TypeError):
            line = 0
        REGISTRY.add(FigureSpec(id, title, steps, func, func.__module__, inspect.getsourcefile(func) or "", line,
                                frames, fps, budget))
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
                                                               f["source_file"], f.get("line", 0),
                                                               f.get("frames", 0), f.get("fps", 30),
                                                               tuple(map(tuple, f.get("samples", ()))))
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
                    "line": s.line, "frames": s.frames, "fps": s.fps, "samples": s.samples}
                   for s in REGISTRY.figures.values() if s.module.startswith("scenes.")]
        try:
            atomic_write_text(index, json.dumps({"key": _index_key(root), "check": _index_check(figures),
                                                 "figures": figures}, indent=1))
        except OSError:
            pass
    return REGISTRY
