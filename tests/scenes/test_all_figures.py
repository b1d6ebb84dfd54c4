"""Every registered figure: builds, is finite, keeps its text inside the frame and apart,
and passes the figure lint (pipeline.lint) but for the findings listed in lint_known.txt."""

import collections
import functools
import itertools
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from pipeline.figures import discover
from pipeline.lint import RULES, lint_figure
from pipeline.render.labels import draw_overlay, layout_overlay
from pipeline.stage import Stage

REG = discover()
STEPS = [(fid, k) for fid, spec in sorted(REG.figures.items()) if fid.startswith("part") for k in range(spec.steps)]
FIGURES = sorted({fid for fid, _ in STEPS})
KNOWN = Path(__file__).with_name("lint_known.txt")


def test_every_part_has_figures_and_no_module_failed():
    assert not REG.import_errors, REG.import_errors
    parts = {fid.split("/")[0] for fid, _ in STEPS}
    assert parts == {"part1", "part2", "part3", "part4"}


@pytest.mark.parametrize("fig_id,step", STEPS)
def test_stage_is_finite_and_its_text_is_in_frame_and_apart(fig_id, step):
    stage = REG.figures[fig_id].stage(step)
    assert isinstance(stage, Stage) and stage.objects and stage.labels and stage.caption
    for s in stage.objects:
        assert np.all(np.isfinite(s.mesh.vertices)), s.name
    for w, h in ((320, 180), (960, 540), (1920, 1080)):
        cam = stage.placed_camera(w / h)
        if stage.labels:
            uvz = cam.project(np.array([lab.at for lab in stage.labels]), w, h)
            assert np.all(uvz[:, 2] > 0), "a label is behind the camera"
            assert np.all((uvz[:, 0] >= 0) & (uvz[:, 0] <= w) & (uvz[:, 1] >= 0) & (uvz[:, 1] <= h))
        title = REG.figures[fig_id].image_title(step)
        # The overlay draws every label, title and caption without warnings (nothing skipped or cut) ...
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            items = layout_overlay((w, h), stage, cam, title=title, caption=stage.caption)
            draw_overlay(np.zeros((h, w, 3), np.uint8), stage, cam, title=title, caption=stage.caption)
        # ... and no text box (halo included) touches another: labels make way, scenes leave them room.
        for a, b in itertools.combinations(items, 2):
            (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.box, b.box
            shared = max(min(ax1, bx1) - max(ax0, bx0), 0) * max(min(ay1, by1) - max(ay0, by0), 0)
            assert shared == 0, f"{w}x{h}: {a.kind} {a.text!r} overlaps {b.kind} {b.text!r} by {shared} px"


# --- the figure lint: a ratchet --------------------------------------------------------
# lint_known.txt lists today's findings, one a line: figure <TAB> step <TAB> rule <TAB> subject
# <TAB> why.  A finding not in the list fails (a figure got worse, or a new one is faulty); a
# listed entry that no longer occurs fails too (a figure was fixed: remove its line).


def known_findings() -> dict[tuple, str]:
    entries: dict[tuple, str] = {}
    for n, line in enumerate(KNOWN.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split("\t")
        assert len(parts) == 5, f"{KNOWN.name}:{n}: want figure, step, rule, subject, why (tab-separated): {line!r}"
        fig, step, rule, subject, why = parts
        assert rule in RULES, f"{KNOWN.name}:{n}: unknown rule {rule!r}; rules: {RULES}"
        assert why.strip(), f"{KNOWN.name}:{n}: say why the finding is there"
        key = (fig, int(step), rule, subject)
        assert key not in entries, f"{KNOWN.name}:{n}: listed twice: {key}"
        entries[key] = why
    return entries


LINT_SECONDS: dict[str, tuple[float, float]] = {}  # figure -> (wall, CPU) seconds of lint_figure


@functools.cache
def figure_findings(fig_id: str) -> tuple:
    spec = REG.figures[fig_id]
    stages = [spec.stage(k) for k in range(spec.steps)]
    t0, c0 = time.perf_counter(), time.process_time()
    found = lint_figure(fig_id, stages, titles=[spec.image_title(k) for k in range(spec.steps)])
    LINT_SECONDS[fig_id] = (time.perf_counter() - t0, time.process_time() - c0)
    return tuple(found)


def line(f) -> str:
    return f"{f.figure}\t{f.step}\t{f.rule}\t{f.subject}\t<why>    # {f}"


@pytest.mark.parametrize("fig_id", FIGURES)
def test_figure_lint_finds_exactly_the_known_faults(fig_id):
    found = {f.key: f for f in figure_findings(fig_id)}
    known = {k: why for k, why in known_findings().items() if k[0] == fig_id}
    new = [line(found[k]) for k in sorted(found.keys() - known.keys())]
    fixed = ["\t".join(map(str, k)) for k in sorted(known.keys() - found.keys())]
    msg = []
    if new:
        msg.append(f"{len(new)} new lint finding(s) in {fig_id} -- fix the figure (or, if it must wait, add the line "
                   f"to {KNOWN.name} with a reason):\n" + "\n".join(new))
    if fixed:
        msg.append(f"{len(fixed)} listed finding(s) of {fig_id} no longer occur -- remove them from {KNOWN.name}:\n"
                   + "\n".join(fixed))
    assert not msg, "\n\n".join(msg)


def test_figure_lint_summary(capsys):
    """Every known entry names a figure that exists; prints the findings per rule and the time."""
    known = known_findings()
    stale = sorted({k[0] for k in known} - set(FIGURES))
    assert not stale, f"{KNOWN.name} lists figures that do not exist: {stale}"
    counts = collections.Counter(f.rule for fid in FIGURES for f in figure_findings(fid))
    with capsys.disabled():
        wall, cpu = (sum(t[i] for t in LINT_SECONDS.values()) for i in (0, 1))
        print(f"\nfigure lint over {len(STEPS)} steps of {len(FIGURES)} figures: "
              + ", ".join(f"{rule} {counts.get(rule, 0)}" for rule in RULES)
              + f" (known: {len(known)}); lint {wall:.1f} s wall, {cpu:.1f} s CPU (stages built outside)")
