"""Build figures: decide what is stale, render it, write files atomically, keep the manifest.

Animations (docs/design.md §6): every frame is an image of its own in the manifest
(`part2/x@f017`, figures/<preset>/<id>/frame017.png) with the same two keys as a step, so an
edit re-renders only the frames whose scene changed; the MP4 (figures/<preset>/<id>/<name>.mp4)
is keyed on the frames' hashes and re-encoded only when one of them changed.
"""

from __future__ import annotations

import contextlib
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


def animation_seed(fig_id: str) -> int:
    """One seed for every frame of an animation: the same sample pattern in each frame, so still
    regions do not boil from frame to frame (only what moves changes)."""
    return zlib.crc32(f"{fig_id}@animation".encode()) % (2**31)


def frame_name(frame: int) -> str:
    """'frame017' for frame 17 (0-based, like t = frame / (frames - 1))."""
    return f"frame{frame:03d}"


def frame_paths(preset_name: str, fig_id: str, frame: int, root: Path | None = None) -> dict[str, Path]:
    """The file of one animation frame: figures/<preset>/<partN>/<name>/frameNNN.png (no EXR: a frame is
    a picture for the video; the stills keep their linear EXR)."""
    base = (root if root is not None else paths().figures) / preset_name / fig_id / frame_name(frame)
    return {"png": base.with_suffix(".png")}


def video_path(preset_name: str, fig_id: str, root: Path | None = None) -> Path:
    """The animation's MP4: figures/<preset>/<partN>/<name>/<name>.mp4."""
    return (root if root is not None else paths().figures) / preset_name / fig_id / f"{fig_id.rsplit('/', 1)[1]}.mp4"


#: H.264 constant-rate factor of every video the pipeline writes (20: visually lossless for these renders).
CRF = 20
VIDEO_SCHEMA = "animation-1"


def encode_mp4(frames, out: Path, fps: int, size: tuple[int, int] | None = None) -> Path:
    """Encode uint8 (H, W, 3) frames to an H.264 MP4 (yuv420p, +faststart), written atomically.

    The encoder is the ffmpeg of the `imageio-ffmpeg` wheel.  Odd sizes are cropped to even ones
    (yuv420p needs them).  `frames` is any iterable; `size` (width, height) defaults to the first frame's.

    Parameters
    ----------
    frames : iterable of ndarray
        sRGB uint8 images, all of one size.
    out : Path
        The .mp4 to write (its folder is created).
    fps : int
        Frames per second.

    Returns
    -------
    Path
        `out`.
    """
    import imageio_ffmpeg
    import numpy as np

    it = iter(frames)
    first = np.asarray(next(it))
    h, w = first.shape[:2]
    h, w = h - h % 2, w - w % 2
    if size is not None and tuple(size) != (w, h):
        raise ValueError(f"frames are {w}x{h}, not the size {size} given")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.{os.getpid()}{TMP_SUFFIX}.mp4")
    writer = imageio_ffmpeg.write_frames(
        str(tmp), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p", quality=None,
        macro_block_size=2, ffmpeg_log_level="error",
        output_params=["-crf", str(CRF), "-preset", "medium", "-movflags", "+faststart", "-an"],
    )
    try:
        writer.send(None)
        writer.send(np.ascontiguousarray(first[:h, :w, :3]))
        for k, f in enumerate(it, 1):
            f = np.asarray(f)
            if f.shape[0] < h or f.shape[1] < w:
                raise ValueError(f"frame {k} is {f.shape[1]}x{f.shape[0]}, smaller than the first ({w}x{h})")
            writer.send(np.ascontiguousarray(f[:h, :w, :3]))
        writer.close()
        os.replace(tmp, out)
    except BaseException:
        writer.close()
        tmp.unlink(missing_ok=True)
        raise
    return out


def image_paths(preset_name: str, fig_id: str, step: int, root: Path | None = None) -> dict[str, Path]:
    """The files of one image: figures/<preset>/<partN>/<name>/stepK.{png,exr} (K = step + 1)."""
    base = (root if root is not None else paths().figures) / preset_name / fig_id / f"step{step + 1}"
    return {"png": base.with_suffix(".png"), "exr": base.with_suffix(".exr")}


@dataclass
class ImageOutcome:
    fig_id: str
    step: int  # the still's step, or the animation frame when `frame` is set
    status: str  # "rendered", "cached", "failed"; for a video: "encoded", "cached", "failed"
    seconds: float = 0.0
    timings: dict = field(default_factory=dict)
    error: str = ""
    kind: str = "step"  # "step", "frame" or "video"
    worker: str = ""  # the Dask worker a distributed build made it on ("": this process)

    @property
    def what(self) -> str:
        """'step 3', 'frame 17' or 'video', for progress lines."""
        return "video" if self.kind == "video" else f"{self.kind} {self.step + (self.kind == 'step')}"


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


@dataclass
class Made:
    """What `ImageMaker.make` did for one image: its content key and seed, and unless the cache already
    held that key (`cached`), the files it wrote and the time each part took."""

    key: str
    seed: int
    variant: str
    cached: bool
    files: dict[str, Path] = field(default_factory=dict)  # "png" (and "exr" for a step) -> written file
    timings: dict = field(default_factory=dict)
    seconds: float = 0.0


class ImageMaker:
    """The work of one image (a still's step or an animation frame), in one place (docs/design.md §6).

    `make` builds the Stage, takes its content key and, unless `known_key` already names that content,
    renders, denoises and writes the image's files under `root`.  It keeps no manifest, so the serial
    build (`Builder`, writing into the figures folder) and a Dask worker (`pipeline.distributed`,
    writing into a temporary folder whose bytes it sends back) run the very same code.
    """

    def __init__(self, preset, root: Path, variant: str, common: tuple | None = None):
        self.preset = preset
        self.root = Path(root)
        self.variant = variant
        self._common = common or (json.dumps(preset.as_dict(), sort_keys=True), variant, versions())

    def content_key(self, spec: FigureSpec, stage) -> str:
        render_code = code_digest(RENDER_SOURCES)
        own = spec.still_preset(self.preset)  # the figure's sample budget, when it has one here
        budget = () if own is self.preset else (f"spp={own.spp}",)
        return combine("content", stage_digest(stage), spec.title, spec.source_digest(), render_code, *self._common,
                       *budget)

    def frame_content_key(self, spec: FigureSpec, stage, seed: int) -> str:
        """A frame's content key: the scene, title, seed, render code, preset (and its frame_spp and
        frame_denoise), variant and versions.

        Unlike a still's it leaves out the scene module's source hash: everything that reaches a
        frame's pixels is in its stage digest, so an edit that changes some frames re-renders only
        those (a 120-frame animation would otherwise re-render whole for any edit of its file).
        """
        return combine("frame", stage_digest(stage), spec.title, seed, code_digest(RENDER_SOURCES),
                       f"spp={self.preset.frame_spp}", f"denoise={self.preset.frame_denoise}", *self._common)

    def files_of(self, spec: FigureSpec, kind: str, index: int) -> dict[str, Path]:
        """The files image (`kind`, `index`) of `spec` is written to under `root`."""
        if kind == "frame":
            return frame_paths(self.preset.key, spec.id, index, self.root)
        return image_paths(self.preset.key, spec.id, index, self.root)

    def make(self, spec: FigureSpec, kind: str, index: int, known_key: str | None = None) -> Made:
        """Build, key and (unless its key is `known_key`) render and write step or frame `index` of `spec`.

        Parameters
        ----------
        spec : FigureSpec
            The figure.
        kind : {"step", "frame"}
            A still's step (0-based) or an animation frame (0-based).
        index : int
            The step or frame.
        known_key : str, optional
            The content key the cache holds with intact files: when the scene still hashes to it,
            nothing is rendered (`Made.cached`).

        Returns
        -------
        Made
        """
        t0 = time.perf_counter()
        stage = spec.stage(index) if kind == "step" else spec.frame_stage(index)
        geometry_s = time.perf_counter() - t0
        self._select_variant()
        if kind == "step":
            seed = seed_of(spec.id, index)
            key = self.content_key(spec, stage)
        else:
            seed = animation_seed(spec.id)
            key = self.frame_content_key(spec, stage, seed)
        if known_key is not None and key == known_key:
            return Made(key, seed, self.variant, True, seconds=time.perf_counter() - t0)
        timings = self._render(spec, index, stage) if kind == "step" else self._render_frame(spec, index, stage, seed)
        timings["geometry"] = geometry_s
        return Made(key, seed, self.variant, False, self.files_of(spec, kind, index), timings,
                    time.perf_counter() - t0)

    def _select_variant(self) -> None:
        """Load the renderer; should it pick another variant than planned, key with the real one."""
        from pipeline.render import select_variant

        actual = select_variant()
        if actual != self.variant:
            self.variant = actual
            self._common = (self._common[0], actual, self._common[2])

    def _render(self, spec: FigureSpec, step: int, stage) -> dict:
        from pipeline.render import render_image, write_exr, write_png

        rgb, result, timings = render_image(stage, spec.still_preset(self.preset), seed_of(spec.id, step),
                                            spec.image_title(step))
        paths = image_paths(self.preset.key, spec.id, step, self.root)
        paths["png"].parent.mkdir(parents=True, exist_ok=True)
        tw = time.perf_counter()
        with ThreadPoolExecutor(max_workers=1) as pool:  # EXR compression and PNG encoding overlap
            exr = pool.submit(write_exr, paths["exr"], result)
            write_png(paths["png"], rgb)
            exr.result()
        timings["write"] = time.perf_counter() - tw + timings.pop("overlay")
        return timings

    def _render_frame(self, spec: FigureSpec, frame: int, stage, seed: int) -> dict:
        from pipeline.render import render_image, write_png

        rgb, _, timings = render_image(stage, self.preset.for_frames(), seed, spec.title,
                                       denoise_quality=self.preset.frame_denoise)
        files = frame_paths(self.preset.key, spec.id, frame, self.root)
        files["png"].parent.mkdir(parents=True, exist_ok=True)
        tw = time.perf_counter()
        write_png(files["png"], rgb)
        timings["write"] = time.perf_counter() - tw + timings.pop("overlay")
        return timings


class Builder(ImageMaker):
    """Renders stale images of the given figures for one preset.

    `on_image(outcome)` is called after every image (the CLI's progress bar).  With a `runner`
    (`pipeline.distributed.DaskRunner`) the stale images are made on Dask workers and only this
    process writes files and the manifest; without one (the default) they are made here, one by one.
    """

    def __init__(self, preset, root: Path | None = None, force: bool = False, on_image=None, on_start=None,
                 frame_range: tuple[int | None, int | None] | None = None, runner=None, on_progress=None):
        from pipeline.render import planned_variant

        # no renderer import until something must be rendered
        super().__init__(preset, Path(root) if root is not None else paths().figures, planned_variant())
        self.force = force
        self.on_image = on_image or (lambda outcome: None)
        self.on_start = on_start or (lambda fig_id, what: None)
        self.on_progress = on_progress or (lambda text: None)  # a distributed build's in-flight line
        self.frame_range = frame_range  # (a, b): only frames a <= k < b (None: open end)
        self.runner = runner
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

    def source_key(self, spec: FigureSpec) -> str:
        """Every project module the figure imports, the render code, its title, step count and sample budget,
        the preset."""
        modules = files_digest(module_files(spec.module, spec.source_file))
        budget = (repr(spec.samples),) if spec.samples else ()  # (already in its source; said outright)
        return combine("source", modules, code_digest(RENDER_SOURCES), spec.title, spec.steps, *self._common,
                       *budget)

    def frames_of(self, spec: FigureSpec) -> list[int]:
        """The frames of `spec` this build renders: the preset's share (`Preset.max_frames`), within `frame_range`."""
        frames = spec.frame_indices(self.preset.max_frames)
        if self.frame_range is not None:
            a, b = self.frame_range
            frames = [k for k in frames if (a is None or k >= a) and (b is None or k < b)]
        return frames

    def planned(self, specs: list[FigureSpec]) -> int:
        """How many images (steps and frames) a build of `specs` looks at: the progress bar's total."""
        return sum((spec.steps if self.preset.stills else 0) + len(self.frames_of(spec)) for spec in specs)

    def build(self, specs: list[FigureSpec]) -> BuildReport:
        t0 = time.perf_counter()
        report = BuildReport(self.preset.key, self.variant)
        # Every source key is taken now, right after the scene modules were imported: a source edited
        # while the build runs must not be recorded as the source of an image rendered from the old code.
        skeys = {spec.id: self.source_key(spec) for spec in specs}
        fkeys = {spec.id: self.frame_source_key(spec) for spec in specs if spec.animated}
        if self.runner is not None:
            self.runner.build(self, specs, skeys, fkeys, report)
            report.variant = self.variant
            report.seconds = time.perf_counter() - t0
            return report
        for spec in specs:
            skey = skeys[spec.id]
            if spec.animated:
                self._animation(spec, report, fkeys[spec.id])
            for step in range(spec.steps if self.preset.stills else 0):
                outcome = self._one(spec, step, skey)
                report.outcomes.append(outcome)
                self.on_image(outcome)
                if outcome.status == "failed":
                    # The remaining steps of a broken figure would fail the same way.
                    for rest in range(step + 1, spec.steps):
                        skipped = self.skipped(spec, "step", rest)
                        report.outcomes.append(skipped)
                        self.on_image(skipped)
                    break
        report.seconds = time.perf_counter() - t0
        return report

    @staticmethod
    def skipped(spec: FigureSpec, kind: str, index: int) -> ImageOutcome:
        """The outcome of an image not made because an earlier one of its figure (or animation) failed."""
        return ImageOutcome(spec.id, index, "failed", error=f"skipped after an earlier {kind} failed", kind=kind)

    def frame_source_key(self, spec: FigureSpec) -> str:
        return combine("frame-source", self.source_key(spec), spec.frames, animation_seed(spec.id),
                       f"spp={self.preset.frame_spp}", f"denoise={self.preset.frame_denoise}")

    def _animation(self, spec: FigureSpec, report: BuildReport, skey: str | None = None) -> None:
        """Render the stale frames of `spec`, then (re-)encode its video when every frame is there."""
        skey = self.frame_source_key(spec) if skey is None else skey
        failed = False
        for frame in self.frames_of(spec):
            if failed:
                o = self.skipped(spec, "frame", frame)
            else:
                o = self._one_frame(spec, frame, skey)
                failed = o.status == "failed"
            report.outcomes.append(o)
            self.on_image(o)
        if not failed:
            self.finish_animation(spec, report)

    def finish_animation(self, spec: FigureSpec, report: BuildReport) -> None:
        """Encode the video of `spec` once its frames are made (nothing when this build does not own all)."""
        v = self._video(spec)
        if v is not None:
            report.outcomes.append(v)
            self.on_image(v)

    def image_id(self, spec: FigureSpec, kind: str, index: int) -> str:
        """The manifest entry of step or frame `index` of `spec`."""
        return Manifest.frame_id(spec.id, index) if kind == "frame" else Manifest.image_id(spec.id, index)

    def source_fresh(self, spec: FigureSpec, kind: str, index: int, skey: str) -> bool:
        """True when the manifest holds the image with source key `skey` and intact files (no scene is built)."""
        return not self.force and self.manifest.fresh(self.image_id(spec, kind, index), skey, "source_key") is not None

    def known_key(self, spec: FigureSpec, kind: str, index: int) -> str | None:
        """The content key the manifest holds for the image with intact files (None: none, or --force)."""
        if self.force:
            return None
        image_id = self.image_id(spec, kind, index)
        key = (self.manifest.entries.get(image_id) or {}).get("key")
        return key if key is not None and self.manifest.fresh(image_id, key, "key") is not None else None

    @staticmethod
    def what(spec: FigureSpec, kind: str, index: int) -> str:
        """'step 2' or 'frame 17/120', for the progress bar."""
        return f"frame {index + 1}/{spec.frames}" if kind == "frame" else f"step {index + 1}"

    def _one(self, spec: FigureSpec, step: int, skey: str) -> ImageOutcome:
        return self._image(spec, "step", step, skey)

    def _one_frame(self, spec: FigureSpec, frame: int, skey: str) -> ImageOutcome:
        return self._image(spec, "frame", frame, skey)

    def _image(self, spec: FigureSpec, kind: str, index: int, skey: str) -> ImageOutcome:
        """Make one image in this process, unless its source key says it is fresh, and record it."""
        if self.source_fresh(spec, kind, index, skey):
            return ImageOutcome(spec.id, index, "cached", kind=kind)
        self.on_start(spec.id, self.what(spec, kind, index))
        t0 = time.perf_counter()
        try:
            made = self.make(spec, kind, index, self.known_key(spec, kind, index))
            outcome = self.commit(spec, kind, index, skey, made)
            outcome.seconds = time.perf_counter() - t0
            return outcome
        except KeyboardInterrupt:
            raise
        except Exception:
            return ImageOutcome(spec.id, index, "failed", time.perf_counter() - t0, error=traceback.format_exc(),
                                kind=kind)

    def commit(self, spec: FigureSpec, kind: str, index: int, skey: str, made: Made, worker: str = "") -> ImageOutcome:
        """Record a made image in the manifest (its files are in place under `root`): the one writer of entries.

        A `cached` image keeps its entry, now under source key `skey`; a rendered one gets a new entry
        with its keys, files (sizes and hashes), variant, versions, seed and timings.
        """
        image_id = self.image_id(spec, kind, index)
        if made.cached:
            entry = self.manifest.fresh(image_id, made.key, "key")
            if entry is None:
                raise RuntimeError(f"{image_id}: its cache entry changed while it was checked; build again")
            self.manifest.record(image_id, dict(entry, source_key=skey))
            return ImageOutcome(spec.id, index, "cached", made.seconds, kind=kind, worker=worker)
        where = {"frame": index, "t": spec.frame_t(index)} if kind == "frame" else {"step": index + 1}
        entry = {
            "figure": spec.id, **where, "title": spec.title, "key": made.key, "source_key": skey,
            "preset": self.preset.key, "variant": made.variant, "versions": versions(), "seed": made.seed,
            "files": {k: str(p.relative_to(self.manifest.path.parent)) for k, p in made.files.items()},
            "timings": {k: round(v, 4) for k, v in made.timings.items()},
        }
        if worker:
            entry["rendered_on"] = worker
        self.manifest.record(image_id, entry)
        return ImageOutcome(spec.id, index, "rendered", made.seconds, made.timings, kind=kind, worker=worker)

    def video_key(self, spec: FigureSpec, frames: list[int]) -> str | None:
        """Hash of the frames' recorded PNG hashes and the encoder settings; None while a frame is missing."""
        import imageio_ffmpeg

        hashes = []
        for k in frames:
            e = self.manifest.entries.get(Manifest.frame_id(spec.id, k)) or {}
            h = e.get("checks", {}).get("png", {}).get("sha256")
            if h is None or self.manifest.fresh(Manifest.frame_id(spec.id, k), e.get("key"), "key") is None:
                return None
            hashes.append(h)
        return combine(VIDEO_SCHEMA, spec.fps, CRF, imageio_ffmpeg.__version__, frames, *hashes)

    def _video(self, spec: FigureSpec) -> ImageOutcome | None:
        """Encode the animation's MP4 when its frames changed (None when this build does not own all of them)."""
        frames = spec.frame_indices(self.preset.max_frames)
        if not frames:
            return None
        key = self.video_key(spec, frames)
        if key is None:  # a --frames range left some frames unrendered: no video yet
            return None
        video_id = Manifest.video_id(spec.id)
        if not self.force and self.manifest.fresh(video_id, key, "key"):
            return ImageOutcome(spec.id, 0, "cached", kind="video")
        self.on_start(spec.id, "video")
        t0 = time.perf_counter()
        try:
            import numpy as np
            from PIL import Image

            def pictures():
                for k in frames:
                    with Image.open(frame_paths(self.preset.key, spec.id, k, self.root)["png"]) as im:
                        yield np.asarray(im.convert("RGB"))

            out = encode_mp4(pictures(), video_path(self.preset.key, spec.id, self.root), spec.fps)
            self.manifest.record(video_id, {
                "figure": spec.id, "video": True, "frames": frames, "fps": spec.fps, "key": key,
                "preset": self.preset.key, "files": {"mp4": str(out.relative_to(self.manifest.path.parent))},
            })
            return ImageOutcome(spec.id, 0, "encoded", time.perf_counter() - t0, kind="video")
        except KeyboardInterrupt:
            raise
        except Exception:
            return ImageOutcome(spec.id, 0, "failed", time.perf_counter() - t0, error=traceback.format_exc(),
                                kind="video")


_RUNNER: list = [None]  # the runner build_figures uses when given none (see `building_on`)


@contextlib.contextmanager
def building_on(runner):
    """Inside the block, `build_figures` calls without a `runner` use `runner` (the CLI's `deck --workers`:
    the deck builds its figures through build_figures).  None: the serial build."""
    old, _RUNNER[0] = _RUNNER[0], runner
    try:
        yield runner
    finally:
        _RUNNER[0] = old


def build_figures(specs: list[FigureSpec], preset, *, force: bool = False, progress: str = "auto",
                  import_errors: dict[str, str] | None = None, root: Path | None = None,
                  frame_range: tuple[int | None, int | None] | None = None, runner=None) -> BuildReport | None:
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
    frame_range : (int or None, int or None), optional
        Render only the animation frames a <= k < b (0-based; None: open end).  The video is
        encoded once every frame of the preset is there.
    runner : pipeline.distributed.DaskRunner, optional
        Make the stale images on Dask workers (this process still writes every file and the
        manifest).  Default: the one `building_on` set, else none -- the serial in-process build.

    Returns
    -------
    BuildReport or None
        None when interrupted (Ctrl-C); finished images are kept, nothing half-written is left.
    """
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    if progress not in ("auto", "bar", "plain", "quiet"):
        raise ValueError(f"progress must be 'auto', 'bar', 'plain' or 'quiet', not {progress!r}")
    import_errors = dict(import_errors or {})
    runner = runner if runner is not None else _RUNNER[0]
    console = Console(stderr=True, quiet=progress == "quiet")
    bar = progress == "bar" or (progress == "auto" and console.is_terminal)
    plain = progress == "plain" or (progress == "auto" and not bar)
    bar_ui = Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        TextColumn("eta"), TimeRemainingColumn(), console=console, disable=not bar,
    )
    task = bar_ui.add_task("figures", total=None)
    done = {"n": 0, "total": 0, "rendered_s": 0.0, "rendered": 0}

    def on_start(fig_id, what):
        bar_ui.update(task, description=f"{fig_id} {what}")

    def on_progress(text):  # a distributed build: done / in flight / per worker
        bar_ui.update(task, description=text)

    def on_image(o):
        if o.kind != "video":
            bar_ui.advance(task)
            done["n"] += 1
        if o.status == "rendered":
            done["rendered_s"] += o.seconds
            done["rendered"] += 1
        if plain and o.status != "cached":
            left = done["total"] - done["n"]
            eta = f"  eta ≤{left * done['rendered_s'] / done['rendered']:.0f}s" \
                if o.kind == "frame" and done["rendered"] and left else ""
            on = f"  on {o.worker}" if o.worker else ""
            console.print(f"  {o.status:8s} {o.fig_id} {o.what}  {o.seconds:6.1f}s{eta}{on}")
        if o.status == "failed" and o.error and not o.error.startswith("skipped"):
            bar_ui.console.print(f"[red]failed[/red] {o.fig_id} {o.what}:\n{o.error}")

    t0 = time.perf_counter()
    try:
        with bar_ui:
            builder = Builder(preset, root=root, force=force, on_image=on_image, on_start=on_start,
                              frame_range=frame_range, runner=runner, on_progress=on_progress)
            done["total"] = builder.planned(specs)
            bar_ui.update(task, total=done["total"])
            report = builder.build(specs)
    except KeyboardInterrupt:
        console.print("\ninterrupted: finished images are kept, nothing half-written was left")
        return None
    report.import_errors = import_errors
    for module, tb in import_errors.items():
        console.print(f"\nerror: scene module {module} failed to import; its figures were not built:\n{tb}",
                      markup=False, highlight=False)
    rendered, cached, failed = (report.count(s) for s in ("rendered", "cached", "failed"))
    frames = sum(o.kind == "frame" and o.status == "rendered" for o in report.outcomes)
    videos = report.count("encoded")
    anim = f" ({frames} of them animation frames; {videos} videos encoded)" if frames or videos else ""
    console.print(
        f"{preset.key} [{report.variant}]: {rendered} rendered{anim}, {cached} cached, {failed} failed "
        f"in {time.perf_counter() - t0:.1f}s; manifest {builder.manifest.path}", markup=False, highlight=False
    )
    if runner is not None and runner.stats.workers:
        console.print(runner.stats.line(), markup=False, highlight=False)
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
            if "@" in image_id:  # an animation frame 'id@f017' or its video 'id@video'
                fig_id, _, k = image_id.rpartition("@")
                spec = specs_by_id.get(fig_id)
                keep = spec is not None and getattr(spec, "frames", 0) > 0 and (
                    k == "video" or (k[:1] == "f" and k[1:].isdigit() and int(k[1:]) < spec.frames))
            else:
                fig_id, _, k = image_id.rpartition("#")
                spec = specs_by_id.get(fig_id)
                keep = spec is not None and k.isdigit() and int(k) <= spec.steps
            if not keep:
                gone.append(image_id)
                for rel in e.get("files", {}).values():
                    f = folder / rel
                    if f.is_file() and f.resolve().is_relative_to(folder.resolve()):
                        f.unlink()
                        removed.append(f)
        if gone:
            manifest.drop(gone)
    return removed
