"""`python -m pipeline`: list, build and clean the tutorial's figures."""

from __future__ import annotations

import argparse
import shutil
import sys
import time

from pipeline.build.registry import UnknownFigure, discover

EPILOG = """examples:
  python -m pipeline list
  python -m pipeline build                          all figures, final preset
  python -m pipeline build part1/euler_axis -q ci   one figure at the CI preset
  python -m pipeline build 'part1/*' --spp 64       a glob, with more samples
  python -m pipeline diff                           image regression against tests/reference
  python -m pipeline update-refs part1/euler_axis   accept new references for one figure
  python -m pipeline deck -q ci --pdf               the slide deck (figures/deck/) and its PDF
  python -m pipeline clean -q ci                    remove the ci outputs
"""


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
    b.add_argument("-q", "--quality", default="final", help="preset: ci, draft or final (default: final)")
    b.add_argument("--width", type=int, help="override the preset's width (pixels)")
    b.add_argument("--height", type=int, help="override the preset's height (pixels)")
    b.add_argument("--spp", type=int, help="override the preset's samples per pixel (a power of four: 4, 16, 64, ...)")
    b.add_argument("--force", action="store_true", help="re-render even when the cache is fresh")
    b.add_argument("--no-progress", action="store_true", help="plain log lines instead of a progress bar")
    d = sub.add_parser("diff", help="render at the ci preset and compare with tests/reference (HTML report)")
    d.add_argument("patterns", nargs="*", help="figure ids or glob patterns (default: all)")
    d.add_argument("--no-progress", action="store_true", help="plain log lines instead of a progress bar")
    u = sub.add_parser("update-refs", help="render at the ci preset and accept the images as new references")
    u.add_argument("patterns", nargs="*", help="figure ids or glob patterns (default: all)")
    u.add_argument("--no-progress", action="store_true", help="plain log lines instead of a progress bar")
    dk = sub.add_parser("deck", help="build the slide deck: figures/deck/index.html (and deck.pdf with --pdf)")
    dk.add_argument("-q", "--quality", default="final", help="figure preset: ci, draft or final (default: final)")
    dk.add_argument("--pdf", action="store_true", help="also print figures/deck/deck.pdf with headless Chromium")
    dk.add_argument("--parts", help="only these parts, e.g. 1 or 1,3 (default: all)")
    dk.add_argument("--slides", help="folder with the partN.md slide files (default: scenes/)")
    dk.add_argument("--out", help="output folder (default: figures/deck)")
    dk.add_argument("--check", action="store_true", help="only check the slides (ids, steps, LaTeX)")
    dk.add_argument("--no-progress", action="store_true", help="plain log lines instead of a progress bar")
    c = sub.add_parser("clean", help="remove rendered outputs")
    c.add_argument("-q", "--quality", help="only this preset (default: every preset)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "clean":
        return _clean(args)
    if args.command == "deck":
        return _deck(args)
    registry = discover(lazy=args.command in ("build", "list"))
    try:
        specs = registry.select(args.patterns)
    except UnknownFigure as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.command == "list":
        for s in specs:
            steps = f"{s.steps} steps" if s.steps > 1 else "1 step"
            print(f"{s.id:34s} {steps:9s} {s.title}")
        _report_import_errors(registry.import_errors)
        return 1 if registry.import_errors else 0
    if args.command == "build":
        return _build(args, specs, registry.import_errors)
    return _regress(args, specs, registry)


def _report_import_errors(errors: dict[str, str]) -> None:
    for module, tb in errors.items():
        print(f"\nerror: scene module {module} failed to import; its figures were not built:\n{tb}", file=sys.stderr)


def _build(args, specs, import_errors) -> int:
    from pipeline.render import get_preset

    try:
        preset = get_preset(args.quality)
        if args.width or args.height or args.spp:
            preset = preset.override(width=args.width, height=args.height, spp=args.spp)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    report = _run(preset, specs, import_errors, force=args.force, plain=args.no_progress)
    if report is None:
        return 130
    return 0 if report.ok else 1


def _run(preset, specs, import_errors, force=False, plain=False):
    """Build `specs` at `preset` with a progress bar and a summary; None when interrupted."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from pipeline.build.executor import Builder

    console = Console(stderr=True)
    total = sum(s.steps for s in specs)
    plain = plain or not console.is_terminal
    progress = Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=console, disable=plain,
    )
    task = progress.add_task("figures", total=total)

    def on_start(fig_id, step):
        progress.update(task, description=f"{fig_id} step {step + 1}")

    def on_image(o):
        progress.advance(task)
        if plain and o.status != "cached":
            console.print(f"  {o.status:8s} {o.fig_id} step {o.step + 1}  {o.seconds:6.1f}s")
        if o.status == "failed" and o.error and not o.error.startswith("skipped"):
            progress.console.print(f"[red]failed[/red] {o.fig_id} step {o.step + 1}:\n{o.error}")

    t0 = time.perf_counter()
    try:
        with progress:
            builder = Builder(preset, force=force, on_image=on_image, on_start=on_start)
            report = builder.build(specs)
    except KeyboardInterrupt:
        console.print("\ninterrupted: finished images are kept, nothing half-written was left")
        return None
    report.import_errors = import_errors
    _report_import_errors(import_errors)
    rendered, cached, failed = (report.count(s) for s in ("rendered", "cached", "failed"))
    console.print(
        f"{preset.key} [{report.variant}]: {rendered} rendered, {cached} cached, {failed} failed "
        f"in {time.perf_counter() - t0:.1f}s; manifest {builder.manifest.path}"
    )
    if report.failed_figures:
        console.print(f"[red]failed figures:[/red] {', '.join(report.failed_figures)}")
    return report


def _regress(args, specs, registry) -> int:
    from pipeline.compare.regress import PRESET, REFERENCES, run_diff, update_references
    from pipeline.render import get_preset

    report = _run(get_preset(PRESET), specs, registry.import_errors, plain=args.no_progress)
    if report is None:
        return 130
    if args.command == "update-refs":
        accepted, refused = update_references(specs, report)
        print(f"accepted references for {len(accepted)} figures into {REFERENCES}")
        if refused:
            print(f"error: refused (render failed): {', '.join(refused)}", file=sys.stderr)
        return 1 if refused or registry.import_errors else 0
    diff = run_diff(specs, registry.figures)
    failed = [r for r in diff.rows if r.failed]
    for r in failed:
        print(f"FAIL {r.fig_id} step {r.step + 1}: {r.status}: {'; '.join(r.reasons)}", file=sys.stderr)
    for name in diff.stale:
        print(f"FAIL reference for a figure that no longer exists: {name}", file=sys.stderr)
    worst = max((r.metrics.get("flip_mean", 0.0) for r in diff.rows), default=0.0)
    print(f"image diff: {len(diff.rows) - len(failed)} of {len(diff.rows)} images pass "
          f"(worst mean FLIP {worst:.4f}); report {diff.path}")
    return 0 if diff.ok and report.ok else 1


def _deck(args) -> int:
    from pipeline.deck import DeckError, build_deck

    try:
        parts = [int(p) for p in args.parts.split(",")] if args.parts else None
    except ValueError:
        print(f"error: --parts takes part numbers like 1 or 1,3, not {args.parts!r}", file=sys.stderr)
        return 2
    try:
        if args.check:
            from pipeline.deck.build import prepare

            prep = prepare(args.quality, slides_dir=args.slides, parts=parts)
            print(f"slides ok: {prep.stats.slides} slides, {prep.stats.equations} equations, "
                  f"{len(prep.used)} figures")
            return 0
        build_deck(args.quality, out=args.out, slides_dir=args.slides, parts=parts, pdf=args.pdf,
                   plain=args.no_progress)
    except DeckError as exc:
        print(f"error: {exc}\nnothing was written to the deck folder", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\ninterrupted: the deck folder was left as it was", file=sys.stderr)
        return 130
    return 0


def _clean(args) -> int:
    from pipeline.build.executor import FIGURES

    targets = [FIGURES / args.quality] if args.quality else [p for p in FIGURES.iterdir() if p.is_dir()]
    for t in targets:
        if t.exists():
            shutil.rmtree(t)
            print(f"removed {t}")
    return 0
