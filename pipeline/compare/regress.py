"""Compare the ci-preset renders with the committed references; write the HTML report; accept new references."""

from __future__ import annotations

import html
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pipeline.cache import Manifest
from pipeline.compare.rule import RULE, TIGHT, Rule, compare_images, load_png, rule_for
from pipeline.config import paths
from pipeline.executor import image_paths
from pipeline.files import atomic_write_text, mark_owned, remove_owned

PRESET = "ci"


def reference_path(fig_id: str, step: int, root: Path | None = None) -> Path:
    return (root if root is not None else paths().references) / fig_id / f"step{step + 1}.png"


@dataclass
class Row:
    fig_id: str
    step: int
    status: str  # "pass", "fail", "missing reference", "render failed"
    reasons: list[str] = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    images: dict = field(default_factory=dict)  # role -> file name in the report folder

    @property
    def failed(self) -> bool:
        return self.status != "pass"


@dataclass
class DiffReport:
    rows: list[Row]
    stale: list[str]  # references whose figure or step no longer exists
    path: Path
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.stale and not any(r.failed for r in self.rows)


VARIANTS = "variants.json"  # in the references folder: figure id -> Mitsuba variant that rendered it


def reference_variants(root: Path | None = None) -> dict[str, str]:
    """Figure id -> the render variant of its reference images (empty when unrecorded)."""
    root = root if root is not None else paths().references
    try:
        data = json.loads((root / VARIANTS).read_text())
        return {str(k): str(v) for k, v in data.items()} if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def stale_references(specs_by_id: dict, root: Path | None = None) -> list[str]:
    """References for figures (or steps) that no longer exist, by name."""
    root = root if root is not None else paths().references
    out = []
    for png in sorted(root.glob("part*/*/step*.png")):
        fig_id = f"{png.parent.parent.name}/{png.parent.name}"
        spec = specs_by_id.get(fig_id)
        step = int(png.stem.removeprefix("step")) if png.stem.removeprefix("step").isdigit() else 0
        if spec is None or not 1 <= step <= spec.steps:
            out.append(f"{fig_id} step {step}")
    return out


def run_diff(specs, all_specs_by_id: dict, rule: Rule | None = None, figures: Path | None = None,
             references: Path | None = None, report_dir: Path | None = None, preset: str = PRESET) -> DiffReport:
    """Compare every step of `specs` (already rendered at the ci preset) with its reference.

    The report folder (default figures/diff) is replaced; a folder there that the pipeline did not
    write is refused (`files.NotOwned`), never deleted.  Without an explicit `rule`, each image is judged
    by `rule_for(its render variant, its reference's variant)`: the tight rule when they agree, else the
    loose one with a warning in the report.
    """
    where = paths()
    figures = figures if figures is not None else where.figures
    references = references if references is not None else where.references
    report_dir = report_dir if report_dir is not None else where.figures / "diff"
    if report_dir.exists():
        remove_owned(report_dir)
    mark_owned(report_dir, "image regression report")
    img_dir = report_dir / "img"
    img_dir.mkdir(parents=True)
    manifest = Manifest(figures / preset / "manifest.json")
    ref_variants = reference_variants(references)
    rows, warnings = [], []
    for spec in specs:
        chosen = rule
        if chosen is None:
            variant = (manifest.entries.get(Manifest.image_id(spec.id, 0)) or {}).get("variant", "unknown")
            chosen, warning = rule_for(variant, ref_variants.get(spec.id))
            if warning:
                warnings.append(f"{spec.id}: {warning}")
        for step in range(spec.steps):
            damaged = manifest.damaged(Manifest.image_id(spec.id, step))
            new_path = image_paths(preset, spec.id, step, figures)["png"]
            if new_path.exists() and damaged:
                rows.append(Row(spec.id, step, "damaged render",
                                [f"{_shown(f)} differs from the size and hash the build recorded" for f in damaged]))
                continue
            row = _compare_one(spec.id, step, chosen, figures, references, img_dir, preset)
            row.metrics["rule"] = "tight" if chosen == TIGHT else "loose" if chosen == RULE else "custom"
            rows.append(row)
    stale = stale_references(all_specs_by_id, references)
    report = DiffReport(rows, stale, report_dir / "index.html", warnings)
    atomic_write_text(report.path, _html(report, rule))
    return report


def _compare_one(fig_id, step, rule, figures, references, img_dir, preset=PRESET) -> Row:
    from PIL import Image

    new_path = image_paths(preset, fig_id, step, figures)["png"]
    ref_path = reference_path(fig_id, step, references)
    stem = f"{fig_id.replace('/', '__')}__{step + 1}"
    row = Row(fig_id, step, "pass")
    if ref_path.exists():
        shutil.copyfile(ref_path, img_dir / f"{stem}_ref.png")
        row.images["reference"] = f"img/{stem}_ref.png"
    if new_path.exists():
        shutil.copyfile(new_path, img_dir / f"{stem}_new.png")
        row.images["new"] = f"img/{stem}_new.png"
    if not new_path.exists():
        row.status, row.reasons = "render failed", ["no image was rendered"]
        return row
    if not ref_path.exists():
        row.status, row.reasons = "missing reference", [f"no reference at {_shown(ref_path)}"]
        return row
    ref, new = load_png(ref_path), load_png(new_path)
    try:
        cmp = compare_images(ref, new, rule)
    except ValueError as exc:
        row.status, row.reasons = "fail", [str(exc)]
        return row
    row.metrics = cmp.metrics
    row.reasons = cmp.reasons
    row.status = "pass" if cmp.passed else "fail"
    amplified = np.clip(cmp.diff.astype(np.float32) * 8, 0, 255).astype(np.uint8)
    Image.fromarray(amplified).save(img_dir / f"{stem}_diff.png")
    row.images["diff ×8"] = f"img/{stem}_diff.png"
    Image.fromarray(_magma(cmp.flip_map)).save(img_dir / f"{stem}_flip.png")
    row.images["FLIP"] = f"img/{stem}_flip.png"
    return row


def _shown(path: Path) -> str:
    root = paths().root
    return str(path.relative_to(root)) if path.is_relative_to(root) else str(path)


def _magma(values: np.ndarray) -> np.ndarray:
    from matplotlib import colormaps

    return (colormaps["magma"](np.clip(values, 0, 1))[..., :3] * 255).astype(np.uint8)


def _html(report: DiffReport, rule: Rule | None) -> str:
    rows = sorted(report.rows, key=lambda r: (not r.failed, r.fig_id, r.step))
    n_fail = sum(r.failed for r in rows)
    parts = [
        "<!doctype html><meta charset='utf-8'><title>Image diff report</title>",
        "<style>body{font:14px system-ui,sans-serif;margin:24px;background:#fafafa}"
        ".row{background:#fff;border-radius:8px;padding:12px;margin:12px 0;box-shadow:0 1px 3px #0002}"
        ".fail h2{color:#b00020}.pass h2{color:#1b7a3a}h2{font-size:16px;margin:0 0 6px}"
        "figure{display:inline-block;margin:4px 8px 4px 0}figcaption{font-size:12px;color:#555}"
        "img{width:320px;image-rendering:pixelated;border:1px solid #ddd}</style>",
        f"<h1>Image diff: {n_fail} of {len(rows)} images fail</h1>",
    ]
    for name, r in ((("given", rule),) if rule is not None else (("tight (same variant)", TIGHT),
                                                                  ("loose (other variant)", RULE))):
        parts.append(f"<p>Rule, {name}: mean FLIP ≤ {r.flip_mean}, FLIP p99.9 ≤ {r.flip_p999}, "
                     f"pixels differing by &gt; {r.pixel_tol}/255 ≤ {100 * r.share:.2f}%.</p>")
    parts += [f"<p class='fail'>warning: {html.escape(w)}</p>" for w in report.warnings]
    if report.stale:
        parts.append("<div class='row fail'><h2>References for figures that no longer exist</h2><ul>")
        parts += [f"<li>{html.escape(s)}</li>" for s in report.stale]
        parts.append("</ul></div>")
    for r in rows:
        cls = "fail" if r.failed else "pass"
        nums = ", ".join(f"{k} {v:.4f}" if isinstance(v, float) else f"{k} {v}" for k, v in r.metrics.items())
        parts.append(f"<div class='row {cls}'><h2>{html.escape(r.fig_id)} step {r.step + 1}: {r.status}</h2>")
        if r.reasons:
            parts.append("<p>" + "; ".join(html.escape(x) for x in r.reasons) + "</p>")
        if nums:
            parts.append(f"<p><small>{html.escape(nums)}</small></p>")
        for role, src in r.images.items():
            parts.append(f"<figure><img src='{src}' alt='{role}'><figcaption>{role}</figcaption></figure>")
        parts.append("</div>")
    return "\n".join(parts)


def update_references(specs, report, references: Path | None = None,
                      figures: Path | None = None, preset: str = PRESET) -> tuple[list, list]:
    """Copy the ci renders of `specs` to the references; refuse any figure with a failed or damaged render
    (a file that differs from the size and hash its build recorded).

    Returns (accepted figure ids, refused figure ids)."""
    references = references if references is not None else paths().references
    figures = figures if figures is not None else paths().figures
    manifest = Manifest(figures / preset / "manifest.json")
    failed = set(report.failed_figures)
    accepted, refused = [], []
    for spec in specs:
        if spec.id in failed or any(manifest.damaged(Manifest.image_id(spec.id, k)) for k in range(spec.steps)):
            refused.append(spec.id)
            continue
        for step in range(spec.steps):
            src = image_paths(preset, spec.id, step, figures)["png"]
            dst = reference_path(spec.id, step, references)
            dst.parent.mkdir(parents=True, exist_ok=True)
            tmp = dst.with_name(f".{dst.name}.tmp")
            shutil.copyfile(src, tmp)
            tmp.replace(dst)
        for extra in sorted(reference_path(spec.id, 0, references).parent.glob("step*.png")):
            k = extra.stem.removeprefix("step")
            if k.isdigit() and int(k) > spec.steps:
                extra.unlink()  # the figure lost steps
        accepted.append(spec.id)
    if accepted:
        variants = reference_variants(references)
        variants.update({fig_id: report.variant for fig_id in accepted})
        atomic_write_text(references / VARIANTS, json.dumps(dict(sorted(variants.items())), indent=1) + "\n")
    return accepted, refused
