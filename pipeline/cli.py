"""`python -m pipeline`: list, build, compare, clean the tutorial's figures; build the deck; write videos.

The top layer (docs/design.md §2): it parses arguments and calls the public functions of the layers
below (`figures.discover`, `executor.build_figures`, `compare`, `deck`); it holds no build logic.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from pipeline.figures import UnknownFigure, discover
from pipeline.presets import PRESETS, get_preset

EPILOG = """examples:
  python -m pipeline list
  python -m pipeline build                          all figures, final preset
  python -m pipeline build part1/euler_axis -q ci   one figure at the CI preset
  python -m pipeline build 'part1/*' --spp 64       a glob, with more samples
  python -m pipeline diff                           image regression against tests/reference
  python -m pipeline update-refs part1/euler_axis   accept new references for one figure
  python -m pipeline deck -q ci --pdf               the slide deck (figures/deck/) and its PDF
  python -m pipeline video part1/belt_trick -q ci   a multi-step figure as an MP4
  python -m pipeline video part2/rotation_line_motion -q draft   an animation's MP4
  python -m pipeline build 'part2/*_motion' -q anim_ci --frames 0:4   some frames of animations
  python -m pipeline export part2/rotation_line --step 2 out/   a step's GLB + camera/lights JSON
  python -m pipeline build -q ci --workers 2        on a local Dask cluster of 2 processes
  python -m pipeline build --scheduler tcp://10.0.0.5:8786   on a running Dask cluster
  python -m pipeline clean -q ci                    remove the ci outputs
"""


def _samples_help(p) -> str:
    if p.max_frames == 0:
        return f"{p.spp} spp"
    return f"{p.frame_spp} spp frames only" if not p.stills else f"{p.spp} spp ({p.frame_spp} a frame)"


PRESET_HELP = "; ".join(f"{p.name}: {p.width}x{p.height}, {_samples_help(p)}" for p in PRESETS.values())


def _quality(parser: argparse.ArgumentParser, default: str = "final") -> None:
    parser.add_argument("-q", "--quality", default=default, choices=list(PRESETS),
                        help=f"render preset (default: {default}; {PRESET_HELP})")


def _progress(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--no-progress", action="store_true", help="plain log lines instead of a progress bar")


def _cluster(parser: argparse.ArgumentParser) -> None:
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--workers", metavar="N", type=_positive,
                   help="render on a local Dask cluster of N worker processes (Dr.Jit threads: cores / N)")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="render on the workers of a running Dask scheduler (default: $DASK_SCHEDULER_ADDRESS; "
                        "README.md, 'Distributed builds')")


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"--workers takes a positive number of worker processes, not {text!r}")
    return n


def _runner(args):
    """The DaskRunner of --workers / --scheduler / $DASK_SCHEDULER_ADDRESS, or None (the serial build)."""
    import os

    scheduler = args.scheduler or (None if args.workers else os.environ.get("DASK_SCHEDULER_ADDRESS") or None)
    if not args.workers and not scheduler:
        return None
    from pipeline.distributed import DaskRunner

    return DaskRunner(workers=args.workers, scheduler=scheduler)


def _frame_range(text: str) -> tuple[int | None, int | None]:
    """'a:b', 'a:' or ':b' -> (a, b) with None for an open end."""
    a, sep, b = text.partition(":")
    try:
        if not sep:
            raise ValueError
        lo, hi = (int(a) if a else None), (int(b) if b else None)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--frames takes A:B (e.g. 0:30, 60: or :10), not {text!r}") from None
    if (lo is not None and lo < 0) or (lo is not None and hi is not None and hi <= lo):
        raise argparse.ArgumentTypeError(f"--frames {text}: need 0 <= A < B")
    return lo, hi


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pipeline",
        description="Regenerate the figures of 'Visualizing Quaternions' as lit renders.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest="command", required=True)
    ls = sub.add_parser("list", help="list the figures and their steps")
    ls.add_argument("patterns", nargs="*", help="figure ids or glob patterns")
    b = sub.add_parser("build", help="render what is stale (all figures when none are named)")
    b.add_argument("patterns", nargs="*", help="figure ids or glob patterns, e.g. part1/euler_axis 'part2/*'")
    _quality(b)
    b.add_argument("--width", type=int, help="override the preset's width (pixels)")
    b.add_argument("--height", type=int, help="override the preset's height (pixels)")
    b.add_argument("--spp", type=int,
                   help="override the preset's samples per pixel, stills and frames (a count multijitter keeps: "
                        "4, 8, 9, 16, 25, 36, 64, ...; powers of two give bit-identical pixels)")
    b.add_argument("--force", action="store_true", help="re-render even when the cache is fresh")
    b.add_argument("--frames", metavar="A:B", type=_frame_range,
                   help="animations: only frames A <= k < B (0-based, as in frameNNN.png; A: or :B open)")
    _cluster(b)
    _progress(b)
    d = sub.add_parser("diff", help="render at the ci preset and compare with tests/reference (HTML report)")
    d.add_argument("patterns", nargs="*", help="figure ids or glob patterns (default: all)")
    _progress(d)
    u = sub.add_parser("update-refs", help="render at the ci preset and accept the images as new references")
    u.add_argument("patterns", nargs="*", help="figure ids or glob patterns (default: all)")
    _progress(u)
    dk = sub.add_parser("deck", help="build the slide deck: figures/deck/index.html (and deck.pdf with --pdf)")
    _quality(dk)
    dk.add_argument("--pdf", action="store_true", help="also print figures/deck/deck.pdf with headless Chromium")
    dk.add_argument("--handout", action="store_true",
                    help="also print figures/deck/deck-handout.pdf: every step of every multi-step figure on a page")
    dk.add_argument("--parts", help="only these parts, e.g. 1 or 1,3 (default: all)")
    dk.add_argument("--slides", help="folder with the partN.md slide files (default: scenes/)")
    dk.add_argument("--out", help="output folder (default: figures/deck)")
    dk.add_argument("--check", action="store_true", help="only check the slides (ids, steps, LaTeX)")
    _cluster(dk)
    _progress(dk)
    v = sub.add_parser("video", help="render (through the cache) an animation, or a multi-step figure as a "
                                     "cross-fade, and write it as an MP4")
    v.add_argument("figure", help="figure id, e.g. part1/belt_trick")
    _quality(v)
    v.add_argument("-o", "--output", help="output file (default: figures/video/<preset>/<id>.mp4)")
    v.add_argument("--steps", help="steps to use, e.g. 1-3 or 1,3,5 (default: all)")
    v.add_argument("--hold", type=float, default=1.0, help="seconds each step is held (default 1)")
    v.add_argument("--fade", type=float, default=0.5, help="seconds of cross-fade between steps (default 0.5)")
    ex = sub.add_parser("export", help="write a figure step's scene for another renderer (Blender, three.js): "
                                       "OUT/<name>_stepK.glb (meshes) and .json (camera, lights, materials, floor)")
    ex.add_argument("figure", help="figure id, e.g. part2/rotation_line")
    ex.add_argument("out", help="output folder (created if missing)")
    ex.add_argument("--step", type=int, default=1, help="the step, from 1 (default 1)")
    ex.add_argument("--frame", type=int, help="an animation's frame instead of a step (0-based, as frameNNN.png)")
    c = sub.add_parser("clean", help="remove rendered outputs (only folders the pipeline wrote)")
    c.add_argument("-q", "--quality", choices=list(PRESETS),
                   help="only this preset's outputs (default: every output folder the pipeline wrote)")
    c.add_argument("--stale", action="store_true",
                   help="only the outputs of figures or steps that no longer exist (keeps everything else)")
    return p


def main(argv: list[str] | None = None) -> int:
    for stream in (sys.stdout, sys.stderr):  # titles hold θ, π, S³: never crash on an ASCII terminal
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="replace")
    args = _parser().parse_args(argv)
    if args.command == "clean":
        return _clean(args)
    if args.command == "deck":
        return _deck(args)
    if args.command == "video":
        return _video(args)
    if args.command == "export":
        return _export(args)
    registry = discover(lazy=args.command in ("build", "list"))
    try:
        specs = registry.select(args.patterns)
    except UnknownFigure as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.command == "list":
        for s in specs:
            steps = f"{s.steps} steps" if s.steps > 1 else "1 step"
            if s.frames:
                steps += f", {s.frames} frames"
            budget = "".join(f"  [{name}: {spp} spp]" for name, spp in s.samples)
            print(f"{s.id:34s} {steps:9s} {s.title}{budget}")
        _report_import_errors(registry.import_errors)
        return 1 if registry.import_errors else 0
    if args.command == "build":
        return _build(args, specs, registry.import_errors)
    return _regress(args, specs, registry)


def _report_import_errors(errors: dict[str, str]) -> None:
    for module, tb in errors.items():
        print(f"\nerror: scene module {module} failed to import; its figures were not built:\n{tb}", file=sys.stderr)


def _progress_mode(args) -> str:
    return "plain" if args.no_progress else "auto"


def _build(args, specs, import_errors) -> int:
    from pipeline.distributed import ClusterError
    from pipeline.executor import build_figures

    try:
        preset = get_preset(args.quality)
        if args.width is not None or args.height is not None or args.spp is not None:
            preset = preset.override(width=args.width, height=args.height, spp=args.spp)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        runner = _runner(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        with runner or contextlib.nullcontext():
            report = build_figures(specs, preset, force=args.force, progress=_progress_mode(args),
                                   import_errors=import_errors, frame_range=args.frames, runner=runner)
    except (OSError, ClusterError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if report is None:
        return 130
    return 0 if report.ok else 1


def _regress(args, specs, registry) -> int:
    from pipeline.compare.regress import PRESET, run_diff, update_references
    from pipeline.executor import build_figures

    report = build_figures(specs, get_preset(PRESET), progress=_progress_mode(args),
                           import_errors=registry.import_errors)
    if report is None:
        return 130
    animated = [s for s in specs if s.animated]
    anim = None
    if animated:
        anim = build_figures(animated, get_preset(ANIM_PRESET), progress=_progress_mode(args))
        if anim is None:
            return 130
    if args.command == "update-refs":
        from pipeline.config import paths

        if anim is not None:
            done, bad = _accept_frames(animated, anim)
            print(f"accepted animation frame references for {len(done)} animations")
            if bad:
                print("error: refused animation frames (render failed): " + ", ".join(bad), file=sys.stderr)
                return 1
        accepted, refused = update_references(specs, report)
        print(f"accepted references for {len(accepted)} figures into {paths().references}")
        if refused:
            print("error: refused (render failed, or the render differs from what its build recorded): "
                  + ", ".join(refused), file=sys.stderr)
        return 1 if refused or registry.import_errors else 0
    diff = run_diff(specs, registry.figures)
    for w in diff.warnings:
        print(f"warning: {w}", file=sys.stderr)
    failed = [r for r in diff.rows if r.failed]
    for r in failed:
        print(f"FAIL {r.fig_id} step {r.step + 1}: {r.status}: {'; '.join(r.reasons)}", file=sys.stderr)
    for name in diff.stale:
        print(f"FAIL reference for a figure that no longer exists: {name}", file=sys.stderr)
    frame_failures = _diff_frames(animated, anim) if anim is not None else []
    for line in frame_failures:
        print(f"FAIL {line}", file=sys.stderr)
    worst = max((r.metrics.get("flip_mean", 0.0) for r in diff.rows), default=0.0)
    print(f"image diff: {len(diff.rows) - len(failed)} of {len(diff.rows)} images pass "
          f"(worst mean FLIP {worst:.4f}); report {diff.path}")
    return 0 if diff.ok and report.ok and not frame_failures and (anim is None or anim.ok) else 1


#: The preset animations are checked at against tests/reference/<id>/frameNNN.png.
ANIM_PRESET = "anim_ci"


def frame_reference(fig_id: str, frame: int) -> Path:
    """tests/reference/<partN>/<name>/frameNNN.png (the anim_ci render of that frame)."""
    from pipeline.config import paths
    from pipeline.executor import frame_name

    return paths().references / fig_id / f"{frame_name(frame)}.png"


def _accept_frames(specs, report) -> tuple[list[str], list[str]]:
    """Copy the anim_ci frames of `specs` to the references; (accepted ids, refused ids)."""
    import json
    import shutil

    from pipeline.compare.regress import VARIANTS, reference_variants
    from pipeline.config import paths
    from pipeline.executor import frame_paths
    from pipeline.files import atomic_write_text

    preset = get_preset(ANIM_PRESET)
    failed, done, bad = set(report.failed_figures), [], []
    for spec in specs:
        if spec.id in failed:
            bad.append(spec.id)
            continue
        keep = set()
        for k in spec.frame_indices(preset.max_frames):
            dst = frame_reference(spec.id, k)
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(frame_paths(preset.key, spec.id, k)["png"], dst)
            keep.add(dst.name)
        for old in dst.parent.glob("frame*.png"):
            if old.name not in keep:
                old.unlink()
        done.append(spec.id)
    if done:
        variants = reference_variants()
        variants.update({fig_id: report.variant for fig_id in done})
        atomic_write_text(paths().references / VARIANTS, json.dumps(dict(sorted(variants.items())), indent=1) + "\n")
    return done, bad


def animation_frame_diff(specs, variant: str) -> list[str]:
    """Compare each anim_ci frame of `specs` with its reference (the stills' rule: tight for the
    references' own variant, else loose); a line per failing frame and per missing video frame count."""
    from pipeline.compare.regress import reference_variants
    from pipeline.compare.rule import compare_images, load_png, rule_for
    from pipeline.executor import frame_paths

    preset = get_preset(ANIM_PRESET)
    refs = reference_variants()
    out = []
    for spec in specs:
        rule, _ = rule_for(variant, refs.get(spec.id))
        for k in spec.frame_indices(preset.max_frames):
            ref, new = frame_reference(spec.id, k), frame_paths(preset.key, spec.id, k)["png"]
            if not ref.exists() or not new.exists():
                out.append(f"{spec.id} frame {k}: {'no reference' if new.exists() else 'not rendered'}")
                continue
            try:
                cmp = compare_images(load_png(ref), load_png(new), rule)
            except ValueError as exc:  # e.g. the reference is of another size: a failure, not a crash
                out.append(f"{spec.id} frame {k}: {exc}")
                continue
            if not cmp.passed:
                out.append(f"{spec.id} frame {k}: " + "; ".join(cmp.reasons))
    return out


def _diff_frames(specs, report) -> list[str]:
    return animation_frame_diff(specs, report.variant)


def _deck(args) -> int:
    from pipeline.deck import DeckError, build_deck
    from pipeline.distributed import ClusterError
    from pipeline.executor import building_on

    try:
        parts = [int(p) for p in args.parts.split(",")] if args.parts else None
    except ValueError:
        print(f"error: --parts takes part numbers like 1 or 1,3, not {args.parts!r}", file=sys.stderr)
        return 2
    try:
        runner = _runner(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        if args.check:
            from pipeline.deck.build import prepare

            prep = prepare(args.quality, slides_dir=args.slides, parts=parts)
            print(f"slides ok: {prep.stats.slides} slides, {prep.stats.equations} equations, "
                  f"{len(prep.used)} figures")
            return 0
        with runner or contextlib.nullcontext(), building_on(runner):
            build_deck(args.quality, out=args.out, slides_dir=args.slides, parts=parts, pdf=args.pdf,
                       plain=args.no_progress, handout=args.handout)
    except ClusterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except DeckError as exc:
        print(f"error: {exc}\nnothing was written to the deck folder", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\ninterrupted: the deck folder was left as it was", file=sys.stderr)
        return 130
    return 0


def _video(args) -> int:
    from pipeline.config import paths
    from pipeline.deck.slides import parse_steps
    from pipeline.deck.video import write_video
    from pipeline.executor import build_figures, image_paths

    registry = discover()
    try:
        (spec,) = registry.select([args.figure])
        preset = get_preset(args.quality)
        steps = parse_steps(args.steps) if args.steps else list(range(1, spec.steps + 1))
    except (UnknownFigure, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if spec.animated and not args.steps:
        return _animation_video(spec, preset, args.output)
    bad = [k for k in steps if k > spec.steps]
    if bad:
        print(f"error: {spec.id} has steps 1..{spec.steps}, not {bad[0]}", file=sys.stderr)
        return 2
    report = build_figures([spec], preset, progress="plain")
    if report is None:
        return 130
    if not report.ok:
        return 1
    frames = [image_paths(preset.key, spec.id, k - 1)["png"] for k in steps]
    out = Path(args.output) if args.output else paths().figures / "video" / preset.key / f"{spec.id}.mp4"
    write_video(frames, out, args.hold, args.fade)
    print(f"wrote {out}")
    return 0


def _export(args) -> int:
    from pipeline.deck.export import export_stage

    registry = discover()
    try:
        (spec,) = registry.select([args.figure])
    except UnknownFigure as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        print(f"error: the output {out} exists and is not a folder", file=sys.stderr)
        return 2
    name = spec.id.rsplit("/", 1)[1]
    what = f"frame {args.frame}" if args.frame is not None else f"step {args.step}"
    print(f"building the scene of {spec.id} {what} ...", file=sys.stderr)
    try:
        if args.frame is not None:
            stage = spec.frame_stage(args.frame)  # checks the figure is animated and the frame exists
            stem = f"{name}_frame{args.frame:03d}"
        else:
            if not 1 <= args.step <= spec.steps:
                raise ValueError(f"{spec.id} has steps 1..{spec.steps}, not --step {args.step}")
            stage = spec.stage(args.step - 1)
            stem = f"{name}_step{args.step}"
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    glb, js = export_stage(stage, out, stem)
    print(f"wrote {glb} ({glb.stat().st_size // 1024} KB, {len(stage.objects)} meshes) and {js}")
    return 0


def _animation_video(spec, preset, output) -> int:
    """Build the animation's frames and MP4 through the cache; copy it to `output` when given."""
    import shutil

    from pipeline.executor import build_figures, video_path

    report = build_figures([spec], preset, progress="plain")
    if report is None:
        return 130
    if not report.ok:
        return 1
    out = video_path(preset.key, spec.id)
    if output:
        Path(output).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out, output)
        out = Path(output)
    print(f"wrote {out}")
    return 0


def _clean(args) -> int:
    from pipeline.executor import clean_outputs, prune_stale
    from pipeline.files import NotOwned

    if args.stale:
        registry = discover()
        if registry.import_errors:
            _report_import_errors(registry.import_errors)
            print("error: not pruning while scene modules fail to import (their outputs would look stale)",
                  file=sys.stderr)
            return 1
        removed = prune_stale(registry.figures)
        print(f"removed {len(removed)} files of figures that no longer exist")
        return 0
    try:
        removed = clean_outputs(args.quality)
    except NotOwned as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for folder in removed:
        print(f"removed {folder}")
    if not removed:
        print("nothing to remove")
    return 0
