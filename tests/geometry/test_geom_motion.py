"""pipeline/geometry/motion.py: animated pieces keep their vertex counts and end where the motion is."""

from __future__ import annotations

import numpy as np

from pipeline.geometry.motion import arc_points, steady_arc

ARC = dict(radius=0.36, start=(1.0, 0.0, 0.0), center=(0.0, 0.0, 0.0), pitch=0.0)


def test_steady_arc_keeps_its_vertex_count_and_ends_at_the_angle():
    counts = set()
    for angle in (0.0, 0.05, 0.4, 1.0, 3.0, 6.0):
        (arc,) = steady_arc((0.0, 0.0, 1.0), angle, **ARC)
        counts.add(len(arc.mesh.vertices))
        tip = arc_points((0.0, 0.0, 1.0), max(angle, 1e-3), samples=2, **ARC)[-1]
        assert np.linalg.norm(np.asarray(arc.mesh.vertices) - tip, axis=1).min() < 1e-6  # the head's tip
    assert len(counts) == 1


def test_steady_arc_vanishes_at_angle_zero_and_has_full_thickness_once_long():
    def thickness(angle):
        (arc,) = steady_arc((0.0, 0.0, 1.0), angle, **ARC)
        return np.ptp(np.asarray(arc.mesh.vertices)[:, 2])  # the arc lies in z = 0: its extent in z

    assert thickness(0.0) < 1e-3  # no speck at the start of a motion
    full = 2 * 2.5 * 0.012  # the arrowhead's diameter at the default tube radius
    assert thickness(1.0) > 0.9 * full and thickness(3.0) > 0.9 * full
    assert thickness(0.1) < thickness(0.3) < thickness(1.0)
