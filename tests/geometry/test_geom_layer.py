"""The geometry layer's public API (the import rules of every layer are in tests/test_structure.py)."""

from __future__ import annotations

import pipeline.geometry as geometry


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
