"""Build figures: decide what is stale, render it, write files atomically, keep the manifest."""

from __future__ import annotations

import json
import os
import time
import traceback
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from pipeline.cache import RENDER_SOURCES, Manifest, code_digest, combine, files_digest, module_files, stage_digest
from pipeline.config import paths
from pipeline.figures import FigureSpec
from pipeline.files import TMP_SUFFIX, is_owned, mark_owned, remove_owned


def versions() -> str:
    return f"mitsuba={metadata.version('mitsuba')},drjit={metadata.version('drjit')}"


def seed_of(fig_id: str, step: int) -> int:
    """A fixed seed per figure and step, stable across runs and machines."""
    return (zlib.crc32(fig_id.encode()) + 7919 * step) % (2**31)


def image_paths(preset_name: str, fig_id: str, step: int, root: Path | None = None) -> dict[str, Path]:
    """The files of one image: figures/<preset>/<partN>/<name>/stepK.{png,exr} (K = step + 1)."""
    base = (root if root is not None else paths().figures) / preset_name / fig_id / f"step{step + 1}"
    return {"png": base.with_suffix(".png"), "exr": base.with_suffix(".exr")}


@dataclass
class ImageOutcome:
    fig_id: str
    step: int
    status: str  # "rendered", "cached", "failed"
    seconds: float = 0.0
    timings: dict = field(default_factory=dict)
    error: str = ""


@dataclass
class BuildReport:
    preset: str
    variant: str
    outcomes: list[ImageOutcome] = field(default_factory=list)
    import_errors: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0

    def count(self, status: str) -> int:
        return sum(o.status == status for o in self.outcomes)

    @property
    def failed_figures(self) -> list[str]:
        return sorted({o.fig_id for o in self.outcomes if o.status == "failed"})

    @property
    def ok(self) -> bool:
        return not self.failed_figures and not self.import_errors


class Builder:
    """Renders stale images of the given figures for one preset.

    `on_image(outcome)` is called after every image (the CLI's progress bar).
    """

    def __init__(self, preset, root: Path | None = None, force: bool = False, on_image=None, on_start=None):
        from pipeline.render import planned_variant

        self.preset = preset
        self.root = Path(root) if root is not None else paths().figures
        self.force = force
        self.on_image = on_image or (lambda outcome: None)
        self.on_start = on_start or (lambda fig_id, step: None)
        self.variant = planned_variant()  # no renderer import until something must be rendered
        self.manifest = Manifest(self.root / preset.key / "manifest.json")
        folder = self.manifest.path.parent
        try:  # find a read-only or blocked output folder now, not after the first render
            mark_owned(folder, f"rendered figures, preset {preset.key}")
            with open(folder / f".probe.{os.getpid()}{TMP_SUFFIX}", "wb"):
                pass
            os.unlink(folder / f".probe.{os.getpid()}{TMP_SUFFIX}")
        except OSError as exc:
            raise OSError(f"cannot write the outputs to {folder}: {exc.strerror or exc}") from None
        remove_stale_temp_files(folder)
        self._common = (json.dumps(preset.as_dict(), sort_keys=True), self.variant, versions())

    def source_key(self, spec: FigureSpec) -> str:
        """Every project module the figure imports, the render code, its title and step count, the preset."""
        modules = files_digest(module_files(spec.module, spec.source_file))
        return combine("source", modules, code_digest(RENDER_SOURCES), spec.title, spec.steps, *self._common)

    def content_key(self, spec: FigureSpec, stage) -> str:
        render_code = code_digest(RENDER_SOURCES)
        return combine("content", stage_digest(stage), spec.title, spec.source_digest(), render_code, *self._common)

    def build(self, specs: list[FigureSpec]) -> BuildReport:
        t0 = time.perf_counter()
        report = BuildReport(self.preset.key, self.variant)
        for spec in specs:
            skey = self.source_key(spec)
            for step in range(spec.steps):
                outcome = self._one(spec, step, skey)
                report.outcomes.append(outcome)
                self.on_image(outcome)
                if outcome.status == "failed":
                    # The remaining steps of a broken figure would fail the same way.
                    for rest in range(step + 1, spec.steps):
                        skipped = ImageOutcome(spec.id, rest, "failed", error="skipped after an earlier step failed")
                        report.outcomes.append(skipped)
                        self.on_image(skipped)
                    break
        report.seconds = time.perf_counter() - t0
        return report

    def _one(self, spec: FigureSpec, step: int, skey: str) -> ImageOutcome:
        image_id = Manifest.image_id(spec.id, step)
        if not self.force and self.manifest.fresh(image_id, skey, "source_key"):
            return ImageOutcome(spec.id, step, "cached")
        self.on_start(spec.id, step)
        t0 = time.perf_counter()
        try:
            tg = time.perf_counter()
            stage = spec.stage(step)
            geometry_s = time.perf_counter() - tg
            self._select_variant()
            ckey = self.content_key(spec, stage)
            entry = None if self.force else self.manifest.fresh(image_id, ckey, "key")
            if entry is not None:
                self.manifest.record(image_id, dict(entry, source_key=skey))
                return ImageOutcome(spec.id, step, "cached", time.perf_counter() - t0)
            timings = self._render(spec, step, stage)
            timings["geometry"] = geometry_s
            paths = image_paths(self.preset.key, spec.id, step, self.root)
            self.manifest.record(
                image_id,
                {
                    "figure": spec.id,
                    "step": step + 1,
                    "title": spec.title,
                    "key": ckey,
                    "source_key": skey,
                    "preset": self.preset.key,
                    "variant": self.variant,
                    "versions": versions(),
                    "seed": seed_of(spec.id, step),
                    "files": {k: str(p.relative_to(self.manifest.path.parent)) for k, p in paths.items()},
                    "timings": {k: round(v, 4) for k, v in timings.items()},
                },
            )
            return ImageOutcome(spec.id, step, "rendered", time.perf_counter() - t0, timings)
        except KeyboardInterrupt:
            raise
        except Exception:
            return ImageOutcome(spec.id, step, "failed", time.perf_counter() - t0, error=traceback.format_exc())

    def _select_variant(self) -> None:
        """Load the renderer; should it pick another variant than planned, key with the real one."""
        from pipeline.render import select_variant

        actual = select_variant()
        if actual != self.variant:
            self.variant = actual
            self._common = (self._common[0], actual, self._common[2])

    def _render(self, spec: FigureSpec, step: int, stage) -> dict:
        from pipeline.render import render_image, write_exr, write_png

        rgb, result, timings = render_image(stage, self.preset, seed_of(spec.id, step), spec.image_title(step))
        paths = image_paths(self.preset.key, spec.id, step, self.root)
        paths["png"].parent.mkdir(parents=True, exist_ok=True)
        tw = time.perf_counter()
        with ThreadPoolExecutor(max_workers=1) as pool:  # EXR compression and PNG encoding overlap
            exr = pool.submit(write_exr, paths["exr"], result)
            write_png(paths["png"], rgb)
            exr.result()
        timings["write"] = time.perf_counter() - tw + timings.pop("overlay")
        return timings


def build_figures(specs: list[FigureSpec], preset, *, force: bool = False, progress: str = "auto",
                  import_errors: dict[str, str] | None = None, root: Path | None = None) -> BuildReport | None:
    """Render the stale images of `specs` at `preset`, with progress and a one-line summary on stderr.

    The one entry point for building figures: the CLI, the deck and the image regression call it.

    Parameters
    ----------
    specs : list of FigureSpec
        The figures to build (`Registry.select` gives them).
    preset : Preset
        Size, samples and key of the output folder.
    force : bool
        Re-render even what the cache says is fresh.
    progress : {"auto", "bar", "plain", "quiet"}
        A progress bar ("auto": when stderr is a terminal), one log line per rendered image, or nothing.
    import_errors : dict, optional
        Scene modules that failed to import (module -> traceback): reported, and they make the build fail.
    root : Path, optional
        The figures folder (default: `config.paths().figures`).

    Returns
    -------
    BuildReport or None
        None when interrupted (Ctrl-C); finished images are kept, nothing half-written is left.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    if progress not in ("auto", "bar", "plain", "quiet"):
        raise ValueError(f"progress must be 'auto', 'bar', 'plain' or 'quiet', not {progress!r}")
    import_errors = dict(import_errors or {})
    console = Console(stderr=True, quiet=progress == "quiet")
    bar = progress == "bar" or (progress == "auto" and console.is_terminal)
    plain = progress == "plain" or (progress == "auto" and not bar)
    bar_ui = Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=console, disable=not bar,
    )
    task = bar_ui.add_task("figures", total=sum(s.steps for s in specs))

    def on_start(fig_id, step):
        bar_ui.update(task, description=f"{fig_id} step {step + 1}")

    def on_image(o):
        bar_ui.advance(task)
        if plain and o.status != "cached":
            console.print(f"  {o.status:8s} {o.fig_id} step {o.step + 1}  {o.seconds:6.1f}s")
        if o.status == "failed" and o.error and not o.error.startswith("skipped"):
            bar_ui.console.print(f"[red]failed[/red] {o.fig_id} step {o.step + 1}:\n{o.error}")

    t0 = time.perf_counter()
    try:
        with bar_ui:
            builder = Builder(preset, root=root, force=force, on_image=on_image, on_start=on_start)
            report = builder.build(specs)
    except KeyboardInterrupt:
        console.print("\ninterrupted: finished images are kept, nothing half-written was left")
        return None
    report.import_errors = import_errors
    for module, tb in import_errors.items():
        console.print(f"\nerror: scene module {module} failed to import; its figures were not built:\n{tb}",
                      markup=False, highlight=False)
    rendered, cached, failed = (report.count(s) for s in ("rendered", "cached", "failed"))
    console.print(
        f"{preset.key} [{report.variant}]: {rendered} rendered, {cached} cached, {failed} failed "
        f"in {time.perf_counter() - t0:.1f}s; manifest {builder.manifest.path}", markup=False, highlight=False
    )
    if report.failed_figures:
        console.print(f"[red]failed figures:[/red] {', '.join(report.failed_figures)}")
    return report


def clean_outputs(preset_key: str | None = None, root: Path | None = None) -> list[Path]:
    """Delete rendered outputs: one preset's folder, or every folder under figures/ the pipeline wrote.

    Only folders carrying the pipeline's marker file are deleted (`files.remove_owned`); a named
    preset whose folder exists without it raises `files.NotOwned`.  Returns the folders removed.
    """
    root = Path(root) if root is not None else paths().figures
    if preset_key is not None:
        target = root / preset_key
        if not target.exists():
            return []
        remove_owned(target)
        return [target]
    removed = []
    for folder in sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []:
        if is_owned(folder):
            remove_owned(folder)
            removed.append(folder)
    return removed


#: A temporary file this old was left by a killed process (a live write takes seconds).
STALE_TEMP_SECONDS = 15 * 60


def remove_stale_temp_files(folder: Path, older_than: float = STALE_TEMP_SECONDS) -> list[Path]:
    """Delete the pipeline's temporary files (`.<name>.<random>.tmp*`) under `folder` left by a kill."""
    now, removed = time.time(), []
    for f in Path(folder).rglob(f".*{TMP_SUFFIX}*"):
        try:
            if f.is_file() and now - f.stat().st_mtime > older_than:
                f.unlink()
                removed.append(f)
        except OSError:
            pass
    return removed


def prune_stale(specs_by_id: dict, root: Path | None = None) -> list[Path]:
    """Delete outputs of figures (or steps) that no longer exist, in every preset folder the pipeline wrote.

    Only files the manifests record are deleted, and their entries dropped.  Returns the files removed.
    """
    root = Path(root) if root is not None else paths().figures
    removed: list[Path] = []
    for folder in sorted(p for p in root.iterdir() if is_owned(p) and (p / "manifest.json").is_file()) \
            if root.is_dir() else []:
        manifest = Manifest(folder / "manifest.json")
        gone = []
        for image_id, e in manifest.entries.items():
            fig_id, _, k = image_id.rpartition("#")
            spec = specs_by_id.get(fig_id)
            if spec is None or not k.isdigit() or int(k) > spec.steps:
                gone.append(image_id)
                for rel in e.get("files", {}).values():
                    f = folder / rel
                    if f.is_file() and f.resolve().is_relative_to(folder.resolve()):
                        f.unlink()
                        removed.append(f)
        if gone:
            manifest.drop(gone)
    return removed
