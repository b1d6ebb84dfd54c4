"""Small stages and figure specs shared by the registry, cache, executor and CLI tests."""

from __future__ import annotations

from pathlib import Path

from pipeline.figures import FigureSpec
from pipeline.geometry import arrow, marker
from pipeline.presets import get_preset
from pipeline.stage import Camera, Label, Stage

ROOT = Path(__file__).resolve().parents[1]
TINY = get_preset("ci").override(width=64, height=36, spp=4)


def small_stage(x=0.0, colour="T", label="p"):
    return Stage(
        objects=[arrow((0, 0, 0), (1, 0, 0), material=colour), marker((x, 0.5, 0), 0.1)],
        labels=[Label(label, at=(x, 0.5, 0.2))],
        camera=Camera.looking_at(target=(0.5, 0.2, 0), azimuth=-60, elevation=30),
    )


def spec(tmp_path, name, func, steps=1):
    src = tmp_path / f"{name}.py"
    if not src.exists():
        src.write_text(f"# scene {name}\n")
    return FigureSpec(f"part9/{name}", name.title(), steps, func, "tests", str(src))
