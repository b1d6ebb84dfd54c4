"""Layer rule (DESIGN.md §2): geometry imports numpy, trimesh, palette, geometry, algebra only."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import pipeline.geometry as geometry

ROOT = Path(__file__).resolve().parents[2] / "pipeline"
GEOMETRY_OK = ("numpy", "trimesh", "pipeline.palette", "pipeline.geometry", "pipeline.algebra", "__future__")
STDLIB_OK = ("os", "tempfile", "pathlib", "dataclasses")


def imported(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names.add(node.module)
    return names


@pytest.mark.parametrize("path", sorted((ROOT / "geometry").glob("*.py")), ids=lambda p: p.name)
def test_geometry_imports_stay_in_layer(path):
    bad = {m for m in imported(path) if not m.startswith(GEOMETRY_OK + STDLIB_OK)}
    assert not bad, f"{path.name} imports {bad}"


def test_frames_is_numpy_only():
    assert imported(ROOT / "algebra" / "frames.py") <= {"numpy", "__future__"}


def test_public_api():
    want = {
        "frame_tube",
        "curve_tube",
        "ribbon",
        "arrow",
        "triad",
        "angle_arc",
        "arc_midpoint",
        "marker",
        "sphere",
        "shell",
        "disc",
        "great_circle",
        "sphere_curve",
        "export",
        "Shape",
    }
    assert want <= set(geometry.__all__)
    for name in geometry.__all__:
        assert callable(getattr(geometry, name)), name
