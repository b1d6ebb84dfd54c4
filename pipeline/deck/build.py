"""Build the deck: slide text -> checked -> figures (through the cache) -> figures/deck/.

    build_deck(quality="final")            figures/deck/index.html, img/, video/
    build_deck(quality="ci", pdf=True)     ... and figures/deck/deck.pdf

Everything that can be wrong with the slide text (unknown figure or step, LaTeX that does not
convert, bad syntax) is found before anything is rendered or written, and reported all at
once with file, line, slide and the offending text.  The deck is assembled in a temporary
folder beside the output and swapped in only when complete (PDF included), so a failed
build leaves the previous deck as it was and nothing half-written.
"""

from __future__ import annotations

import difflib
import hashlib
import os
import re
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from pipeline.cache import Manifest
from pipeline.config import paths
from pipeline.deck.page import FigureView, render_page
from pipeline.deck.slides import DeckError, FigureRef, Problem, parse_dir
from pipeline.executor import build_figures, frame_name, image_paths
from pipeline.files import is_owned, mark_owned

SLIDES = paths().scenes
OUT = paths().figures / "deck"
VIDEO_CACHE = paths().figures / ".deck-cache" / "video"
PAGE_W, PAGE_H = 1280, 720


@dataclass
class DeckResult:
    out: Path
    slides: int
    parts: list[int]
    figures: int
    images: int
    videos: int
    equations: int
    rendered: int = 0
    cached: int = 0
    videos_encoded: int = 0
    models: int = 0
    models_exported: int = 0
    pdf: Path | None = None
    pdf_pages: int = 0
    handout: Path | None = None
    handout_pages: int = 0
    seconds: float = 0.0
    timings: dict = field(default_factory=dict)

    def summary(self) -> str:
        pdf = f", {self.pdf_pages}-page PDF" if self.pdf else ""
        pdf += f", {self.handout_pages}-page handout" if self.handout else ""
        return (f"deck: {self.slides} slides (parts {', '.join(map(str, self.parts))}), {self.equations} equations, "
                f"{self.figures} figures ({self.rendered} images rendered, {self.cached} cached), "
                f"{self.videos} videos ({self.videos_encoded} encoded), "
                f"{self.models} 3D views ({self.models_exported} exported){pdf} -> {_rel(self.out / 'index.html')} "
                f"in {self.seconds:.2f}s")


def _rel(p: Path) -> str:
    try:
        return str(Path(p).resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def _video_name(f: FigureRef) -> str:
    if f.steps is None and (f.hold, f.fade) == (1.0, 0.5):
        return f"video/{f.fig_id}.mp4"
    tag = hashlib.sha1(f"{f.steps}|{f.hold}|{f.fade}".encode()).hexdigest()[:8]
    return f"video/{f.fig_id}-{tag}.mp4"


#: Frames a printed animation shows (its filmstrip): evenly spread, the first and the last kept.
FILMSTRIP = 4
#: The preset whose frames a deck at a given preset plays: ci renders no frames (anim_ci does), and a
#: final (1920x1080) frame costs about 9 s, so the nine animations' 1080 frames would take hours; draft
#: frames (960x540) fill the slide's figure column.  Other presets play their own frames.
ANIMATION_PRESET = {"ci": "anim_ci", "final": "draft"}


def is_animation(f: FigureRef, spec) -> bool:
    """An animated figure (`@figure(frames=N)`) named without steps or {video} shows as its animation;
    `#k` shows its stills, `{video}` its steps as a cross-faded video."""
    return bool(getattr(spec, "frames", 0)) and f.steps is None and not f.video


def animation_preset(preset):
    """The preset whose frames the deck shows for animations: ANIMATION_PRESET's choice (ci -> anim_ci,
    final -> draft), else the deck's own (anim_ci for any other preset that renders no frames).
    Stills off: the deck shows the frames."""
    from dataclasses import replace

    from pipeline.presets import get_preset

    if preset.name in ANIMATION_PRESET and not preset.overrides:
        preset = get_preset(ANIMATION_PRESET[preset.name])
    elif preset.max_frames == 0:
        preset = get_preset("anim_ci")
    return replace(preset, stills=False)


def filmstrip(frames: list[int], n: int = FILMSTRIP) -> list[int]:
    """`n` of the rendered `frames`, evenly spread, first and last kept (fewer if there are fewer)."""
    if len(frames) <= n:
        return list(frames)
    return sorted({frames[round(k * (len(frames) - 1) / (n - 1))] for k in range(n)})


def check_figures(parts, registry) -> tuple[list[Problem], dict[str, object]]:
    """Every figure reference names a known figure and existing steps; returns problems and
    the specs used (id -> FigureSpec, in order of first use)."""
    problems: list[Problem] = []
    used: dict[str, object] = {}
    known = registry.figures
    for pf in parts:
        for s in pf.slides:
            for f in s.figures:
                title = s.title.text if s.kind != "title" else ""
                spec = known.get(f.fig_id)
                if spec is None:
                    close = difflib.get_close_matches(f.fig_id, known.keys(), n=3, cutoff=0.6)
                    hint = (f"; did you mean {' or '.join(close)}?" if close
                            else "; `python -m pipeline list` shows them")
                    broken = [m for m in registry.import_errors if m.split(".")[1:2] == f.fig_id.split("/")[:1]]
                    if broken:
                        hint += f" (scene modules that failed to import: {', '.join(broken)})"
                    problems.append(Problem(s.file, f.line, title, f.source, f"unknown figure {f.fig_id!r}{hint}"))
                    continue
                bad = [k for k in (f.steps or []) if k > spec.steps]
                if bad:
                    have = "1 step" if spec.steps == 1 else f"steps 1-{spec.steps}"
                    problems.append(Problem(s.file, f.line, title, f.source,
                                            f"{f.fig_id} has {have}; there is no step {bad[0]}"))
                    continue
                if f.video and len(f.steps or range(spec.steps)) < 2:
                    problems.append(Problem(s.file, f.line, title, f.source,
                                            f"{{video}} needs two or more steps; {f.fig_id} shows one here"))
                    continue
                used.setdefault(f.fig_id, spec)
    return problems, used


@dataclass
class Prepared:
    """The deck, parsed and checked, its page assembled; nothing rendered or written yet."""

    preset: object
    part_files: list
    used: dict  # figure id -> FigureSpec
    page: str
    stats: object
    timings: dict


def prepare(quality: str = "final", slides_dir: Path | str | None = None,
            parts: list[int] | None = None, models: bool | set = False) -> Prepared:
    """Parse the slide files, check every figure reference and formula, assemble the page.

    models: the page offers a 3D view of every figure step (the build supplies models/<id>/stepK.js), or,
    given a set of figure ids, of those figures' steps.
    Raises DeckError listing every problem (file, line, slide, text).  Renders nothing.
    """
    from pipeline.figures import discover
    from pipeline.presets import get_preset

    slides_dir = Path(slides_dir) if slides_dir is not None else SLIDES
    timings: dict[str, float] = {}
    try:
        preset = get_preset(quality)
    except ValueError as exc:
        raise DeckError(str(exc)) from None
    tp = time.perf_counter()
    part_files, problems = parse_dir(slides_dir, parts)
    timings["parse"] = time.perf_counter() - tp
    tp = time.perf_counter()
    registry = discover(lazy=True)  # from the index: no scene module (nor trimesh, scipy) is imported
    timings["discover"] = time.perf_counter() - tp
    fig_problems, used = check_figures(part_files, registry)
    problems += fig_problems
    aspect = preset.width / preset.height

    anim = animation_preset(preset)

    def resolve(f: FigureRef) -> FigureView | None:
        spec = used.get(f.fig_id)
        if spec is None:
            return None
        if is_animation(f, spec):
            strip = filmstrip(spec.frame_indices(anim.max_frames))
            stills = [f"img/{f.fig_id}/{frame_name(k)}.png" for k in strip]
            times = [spec.frame_t(k) for k in strip]
            return FigureView(stills, aspect, spec.title, f"video/{f.fig_id}.anim.mp4", animation=times)
        steps = f.steps or list(range(1, spec.steps + 1))
        if any(k > spec.steps for k in steps):
            return None
        stills = [f"img/{f.fig_id}/step{k}.png" for k in steps]
        wanted = models is True or (bool(models) and f.fig_id in models)
        meshes = [f"models/{f.fig_id}/step{k}.js" for k in steps] if wanted and not f.video else None
        return FigureView(stills, aspect, spec.title, _video_name(f) if f.video else None, models=meshes)

    tp = time.perf_counter()
    page, stats = render_page(part_files, resolve, preset=preset.key, generator=f"pipeline.deck ({preset.key})")
    timings["page"] = time.perf_counter() - tp
    problems += stats.problems
    if problems:
        problems.sort(key=lambda p: (str(p.file), p.line))
        raise DeckError(problems)
    return Prepared(preset, part_files, used, page, stats, timings)


def build_deck(quality: str = "final", out: Path | str | None = None, slides_dir: Path | str | None = None,
               parts: list[int] | None = None, pdf: bool = False, plain: bool = False,
               log=None, handout: bool = False, view3d: bool = True) -> DeckResult:
    """Build the deck (see the module doc); raises DeckError with every problem found.

    view3d: give every figure step a 3D view (three.js, installed once with npm; without npm or
    the registry the deck is built without them, with a warning); a collection of figure ids gives
    only those figures 3D views (the browser test's cheap deck).

    pdf: also print deck.pdf (one page a slide); handout: also print deck-handout.pdf (every step of
    every multi-step figure on a page of its own).  Both need Chromium.
    """
    t0 = time.perf_counter()
    log = log or (lambda msg: print(msg, file=sys.stderr))
    out = Path(out) if out is not None else OUT
    if pdf or handout:
        from pipeline.deck.chromium import ChromiumNotFound, require_chromium

        try:
            require_chromium()
        except ChromiumNotFound as exc:
            raise DeckError(f"cannot print the PDF: {exc}") from None
    if out.exists() and not is_owned(out) and (not out.is_dir() or any(out.iterdir())):
        raise DeckError(f"refusing to write the deck into {out}: it exists and was not written by the pipeline "
                        "(choose an empty or new folder with --out)")
    three = None  # the three.js bundle for the 3D views (None: the deck has none)
    if view3d:
        from pipeline.deck.three import ThreeUnavailable, bundle_path, ensure_bundle

        three = bundle_path() if bundle_path().is_file() else None
        if three is None:
            prepare(quality, slides_dir, parts)  # bad slide text fails before npm runs
            try:
                three = ensure_bundle(log)
            except ThreeUnavailable as exc:
                log(f"warning: the deck is built WITHOUT 3D views: {exc}")
    prep = prepare(quality, slides_dir, parts, models=three is not None and (view3d is True or set(view3d)))
    preset, part_files, used, page, stats = prep.preset, prep.part_files, prep.used, prep.page, prep.stats
    timings = dict(prep.timings)

    # Figures, through the build cache.
    rendered = cached = anim_encoded = 0
    refs = [(f, used[f.fig_id]) for pf in part_files for s in pf.slides for f in s.figures]
    animated = list({spec.id: spec for f, spec in refs if is_animation(f, spec)}.values())
    still = list({spec.id: spec for f, spec in refs if not is_animation(f, spec)}.values())
    anim = animation_preset(preset)
    failed: list[str] = []
    tp = time.perf_counter()
    for group, at in ((still, preset), (animated, anim)):
        if not group:
            continue
        report = build_figures(group, at, progress="plain" if plain else "auto")
        if report is None:
            raise DeckError("interrupted while building figures; the deck was not written")
        rendered += report.count("rendered")
        anim_encoded += report.count("encoded")
        cached += report.count("cached")
        failed += report.failed_figures
    timings["figures"] = time.perf_counter() - tp
    if failed:
        why = "failed to render (traceback above)"
        where = [Problem(s.file, f.line, s.title.text, f.source, f"figure {f.fig_id} {why}")
                 for pf in part_files for s in pf.slides for f in s.figures if f.fig_id in failed]
        raise DeckError(where or f"figures failed to render: {', '.join(failed)}")

    # Images and videos the page refers to.
    files: dict[str, Path] = {}
    videos: dict[str, tuple[list[Path], float, float]] = {}
    for pf in part_files:
        for s in pf.slides:
            for f in s.figures:
                spec = used[f.fig_id]
                if is_animation(f, spec):
                    files.update(animation_files(spec, anim))
                    continue
                steps = f.steps or list(range(1, spec.steps + 1))
                srcs = [image_paths(preset.key, f.fig_id, k - 1)["png"] for k in steps]
                for k, src in zip(steps, srcs, strict=True):
                    files[f"img/{f.fig_id}/step{k}.png"] = src
                if f.video:
                    videos[_video_name(f)] = (srcs, f.hold, f.fade)
    missing = [str(p) for p in files.values() if not p.exists()]
    if missing:
        raise DeckError(f"rendered images are missing (was figures/{preset.key} removed during the build?): "
                        + ", ".join(missing[:5]))
    manifest = Manifest(paths().figures / preset.key / "manifest.json")
    damaged = damaged_pngs(manifest, [Manifest.image_id(spec.id, k) for spec in still for k in range(spec.steps)])
    if animated:
        anim_manifest = Manifest(paths().figures / anim.key / "manifest.json")
        damaged += damaged_pngs(anim_manifest, [Manifest.frame_id(spec.id, k) for spec in animated
                                                for k in spec.frame_indices(anim.max_frames)])
    if damaged:
        raise DeckError("rendered images differ from the size and hash their build recorded (edited or damaged; "
                        "rebuild them with --force): " + ", ".join(damaged[:5]))
    links: dict[str, Path] = {}  # content-addressed cache files: hard-linked, not copied
    exported = 0
    if three is not None:
        from pipeline.deck.models import cached_model

        tp = time.perf_counter()
        links["js/three-viewer.js"] = three
        for pf in part_files:
            for s in pf.slides:
                for f in s.figures:
                    spec = used[f.fig_id]
                    if f.video or is_animation(f, spec) or (view3d is not True and f.fig_id not in view3d):
                        continue
                    for k in f.steps or range(1, spec.steps + 1):
                        rel = f"models/{f.fig_id}/step{k}.js"
                        if rel in links:
                            continue
                        try:
                            links[rel], new = cached_model(spec, k - 1, preset, manifest)
                            exported += new
                        except Exception as exc:  # a 3D view is a bonus: the deck is built without it
                            log(f"warning: no 3D view for {f.fig_id} step {k}: {type(exc).__name__}: {exc}")
        timings["models"] = time.perf_counter() - tp
    encoded = anim_encoded
    if videos:
        from pipeline.deck.video import cached_video

        tp = time.perf_counter()
        for rel, (srcs, hold, fade) in videos.items():
            path, new = cached_video(srcs, VIDEO_CACHE, hold, fade)
            encoded += new
            files[rel] = path
        timings["videos"] = time.perf_counter() - tp

    # Assemble beside the output, then swap it in.
    tp = time.perf_counter()
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it private; the deck is an ordinary folder
    result = DeckResult(out, stats.slides, [pf.part for pf in part_files], len(used), stats.images,
                        stats.videos, stats.equations, rendered, cached, encoded, models=stats.models,
                        models_exported=exported)
    try:
        mark_owned(staging, "slide deck")
        for rel, src in files.items():
            _copy(src, staging / rel)
        for rel, src in links.items():
            _link(src, staging / rel)
        (staging / "index.html").write_text(page, encoding="utf-8")
        timings["assemble"] = time.perf_counter() - tp
        if pdf:
            tp = time.perf_counter()
            result.pdf_pages = print_pdf(staging / "index.html", staging / "deck.pdf", stats.slides)
            result.pdf = out / "deck.pdf"
            timings["pdf"] = time.perf_counter() - tp
        if handout:
            tp = time.perf_counter()
            result.handout_pages = print_pdf(staging / "index.html", staging / "deck-handout.pdf",
                                             stats.handout_pages, query="handout")
            result.handout = out / "deck-handout.pdf"
            timings["handout"] = time.perf_counter() - tp
        _swap(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    result.seconds = time.perf_counter() - t0
    result.timings = timings
    log(result.summary())
    return result


VERIFIED = paths().figures / ".deck-cache" / "verified.json"


def damaged_pngs(manifest: Manifest, image_ids: list[str]) -> list[str]:
    """The PNGs of `image_ids` (what the deck shows; not the EXRs) missing or unlike the size and SHA-256
    their build recorded.  A file whose size and mtime are those it had when it last matched is not
    hashed again (figures/.deck-cache/verified.json): a text-only rebuild of the final deck would
    otherwise hash every image."""
    import json

    from pipeline.cache import file_check
    from pipeline.files import atomic_write_text

    try:
        seen = json.loads(VERIFIED.read_text())
    except (OSError, ValueError):
        seen = {}
    bad, changed = [], False
    for image_id in image_ids:
        e = manifest.entries.get(image_id) or {}
        rel, want = e.get("files", {}).get("png"), e.get("checks", {}).get("png")
        f = manifest.path.parent / rel if rel else None
        try:
            st = f.stat() if f is not None else None
        except OSError:
            st = None
        if st is None or want is None:
            bad.append(str(f or image_id))
            continue
        stamp = [st.st_size, st.st_mtime_ns, want.get("sha256")]
        if seen.get(str(f)) == stamp:
            continue
        if file_check(f) != want:
            bad.append(str(f))
            continue
        seen[str(f)] = stamp
        changed = True
    if changed:
        try:
            atomic_write_text(VERIFIED, json.dumps(seen))
        except OSError:
            pass
    return sorted(bad)


def animation_files(spec, preset) -> dict[str, Path]:
    """The deck's copies of one animation built at `preset` (see `animation_preset`): deck path -> source.

    `video/<id>.anim.mp4` is the animation (figures/<preset>/<id>/<name>.mp4); `img/<id>/frameNNN.png`
    are the frames of its filmstrip, the first of them the video's poster.
    """
    from pipeline.executor import frame_paths, video_path

    frames = spec.frame_indices(preset.max_frames)
    out = {f"video/{spec.id}.anim.mp4": video_path(preset.key, spec.id)}
    for k in filmstrip(frames):
        out[f"img/{spec.id}/{frame_name(k)}.png"] = frame_paths(preset.key, spec.id, k)["png"]
    return out


def _copy(src: Path, dst: Path) -> None:
    """Copy (not hard-link: a later edit of a figure file must not change a built deck)."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dst)


def _link(src: Path, dst: Path) -> None:
    """Hard-link a content-addressed cache file (never rewritten in place), else copy it."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        shutil.copyfile(src, dst)


def _swap(staging: Path, out: Path) -> None:
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
        os.rmdir(old)
        os.replace(out, old)
    os.replace(staging, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def pdf_page_count(path: Path) -> int:
    """Pages in a PDF written by Chromium (its page objects are plain dictionaries)."""
    data = Path(path).read_bytes()
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", data))


def print_pdf(index: Path, pdf: Path, expected_pages: int, query: str = "") -> int:
    """Print the deck with headless Chromium, one slide (or, with query="handout", one step) per page;
    checks the page count."""
    from pipeline.deck.chromium import Browser, ChromiumError

    try:
        with Browser() as b:
            page = b.open(index, PAGE_W, PAGE_H, query=query)
            page.wait_for("window.deck && window.deck.ready", timeout=60)
            page.wait_for("Array.prototype.every.call(document.images, i => i.complete)", timeout=60)
            page.print_pdf(pdf)
    except ChromiumError as exc:
        raise DeckError(f"printing the PDF with Chromium failed: {exc}") from None
    pages = pdf_page_count(pdf)
    if pages != expected_pages:
        raise DeckError(f"the PDF has {pages} pages for {expected_pages} slides (a slide overflowed its page?)")
    return pages
