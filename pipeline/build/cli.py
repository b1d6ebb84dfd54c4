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
    b.add_argument("--spp", type=int, help="override the preset's samples per pixel (a power of two)")
    b.add_argument("--force", action="store_true", help="re-render even when the cache is fresh")
    b.add_argument("--no-progress", action="store_true", help="plain log lines instead of a progress bar")
    c = sub.add_parser("clean", help="remove rendered outputs")
    c.add_argument("-q", "--quality", help="only this preset (default: every preset)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "clean":
        return _clean(args)
    registry = discover()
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
    return _build(args, specs, registry.import_errors)


def _report_import_errors(errors: dict[str, str]) -> None:
    for module, tb in errors.items():
        print(f"\nerror: scene module {module} failed to import; its figures were not built:\n{tb}", file=sys.stderr)


def _build(args, specs, import_errors) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from pipeline.build.executor import Builder
    from pipeline.render import get_preset

    console = Console(stderr=True)
    try:
        preset = get_preset(args.quality)
        if args.width or args.height or args.spp:
            preset = preset.override(width=args.width, height=args.height, spp=args.spp)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    total = sum(s.steps for s in specs)
    plain = args.no_progress or not console.is_terminal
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
            builder = Builder(preset, force=args.force, on_image=on_image, on_start=on_start)
            report = builder.build(specs)
    except KeyboardInterrupt:
        console.print("\ninterrupted: finished images are kept, nothing half-written was left")
        return 130
    report.import_errors = import_errors
    _report_import_errors(import_errors)
    rendered, cached, failed = (report.count(s) for s in ("rendered", "cached", "failed"))
    console.print(
        f"{preset.identity()} [{report.variant}]: {rendered} rendered, {cached} cached, {failed} failed "
        f"in {time.perf_counter() - t0:.1f}s; manifest {builder.manifest.path}"
    )
    if report.failed_figures:
        console.print(f"[red]failed figures:[/red] {', '.join(report.failed_figures)}")
    return 0 if report.ok else 1


def _clean(args) -> int:
    from pipeline.build.executor import FIGURES

    targets = [FIGURES / args.quality] if args.quality else [p for p in FIGURES.iterdir() if p.is_dir()]
    for t in targets:
        if t.exists():
            shutil.rmtree(t)
            print(f"removed {t}")
    return 0
