"""Build figures: decide what is stale, render it, write files atomically, keep the manifest."""

from __future__ import annotations

import json
import time
import traceback
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from pipeline.build.cache import RENDER_SOURCES, ROOT, Manifest, code_digest, combine, stage_digest
from pipeline.build.registry import FigureSpec

FIGURES = ROOT / "figures"


def versions() -> str:
    return f"mitsuba={metadata.version('mitsuba')},drjit={metadata.version('drjit')}"


def seed_of(fig_id: str, step: int) -> int:
    """A fixed seed per figure and step, stable across runs and machines."""
    return (zlib.crc32(fig_id.encode()) + 7919 * step) % (2**31)


def image_paths(preset_name: str, fig_id: str, step: int, root: Path = FIGURES) -> dict[str, Path]:
    base = root / preset_name / fig_id / f"step{step + 1}"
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

    def __init__(self, preset, root: Path = FIGURES, force: bool = False, on_image=None, on_start=None):
        from pipeline.render import planned_variant

        self.preset = preset
        self.root = Path(root)
        self.force = force
        self.on_image = on_image or (lambda outcome: None)
        self.on_start = on_start or (lambda fig_id, step: None)
        self.variant = planned_variant()  # no renderer import until something must be rendered
        self.manifest = Manifest(self.root / preset.key / "manifest.json")
        self._common = (json.dumps(preset.as_dict(), sort_keys=True), self.variant, versions())

    def source_key(self, spec: FigureSpec) -> str:
        return combine("source", spec.source_digest(), code_digest(), *self._common)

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
        from pipeline.render import write_exr, write_png

        rgb, result, timings = render_image(stage, self.preset, seed_of(spec.id, step), image_title(spec, step))
        paths = image_paths(self.preset.key, spec.id, step, self.root)
        paths["png"].parent.mkdir(parents=True, exist_ok=True)
        tw = time.perf_counter()
        with ThreadPoolExecutor(max_workers=1) as pool:  # EXR compression and PNG encoding overlap
            exr = pool.submit(write_exr, paths["exr"], result)
            write_png(paths["png"], rgb)
            exr.result()
        timings["write"] = time.perf_counter() - tw + timings.pop("overlay")
        return timings


def image_title(spec: FigureSpec, step: int) -> str:
    return spec.title if spec.steps == 1 else f"{spec.title}  ({step + 1}/{spec.steps})"


def render_image(stage, preset, seed: int, title: str | None = None):
    """Render a Stage and draw its labels, title and caption: (sRGB uint8 image, RenderResult, timings).

    The text is laid out and rasterised in a worker thread while Mitsuba renders (it needs only
    the placed camera), so a cold process pays its matplotlib start-up during the render.
    """
    from pipeline.render import layout_overlay, paste_overlay, render_stage, to_srgb

    camera = stage.placed_camera(preset.width / preset.height)
    with ThreadPoolExecutor(max_workers=1) as pool:
        text = pool.submit(layout_overlay, (preset.width, preset.height), stage, camera, title, stage.caption)
        result = render_stage(stage, preset, seed=seed)
        t0 = time.perf_counter()
        items = text.result()
    timings = dict(result.timings)
    rgb = paste_overlay(to_srgb(result.color), items)
    timings["overlay"] = time.perf_counter() - t0
    return rgb, result, timings
