"""The studio around a stage (pipeline.render.scene.studio_layout) and Stage.studio_bounds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.geometry import sphere
from pipeline.render.scene import FLOOR_GAP, studio_layout
from pipeline.stage import Camera, Stage, steady_studio_bounds

CAM = Camera.looking_at(target=(0, 0, 0), azimuth=-60, elevation=20, distance=6.0, fov=35)


def ball(x):
    return Stage([sphere((x, 0.0, 0.0), 0.5, material="T")], camera=CAM)


def test_layout_follows_the_objects_without_a_studio_box():
    a, b = studio_layout(ball(0.0), CAM, 320, 180), studio_layout(ball(1.0), CAM, 320, 180)
    np.testing.assert_allclose(b["centre"] - a["centre"], [1.0, 0.0, 0.0], atol=1e-9)
    assert not np.allclose(a["key"]["position"], b["key"]["position"])
    v, f, albedo = a["floor"]
    # the floor lies FLOOR_GAP scene radii under the lowest point, its albedo in (0, 1]
    np.testing.assert_allclose(v[:, 2], -0.5 - FLOOR_GAP * a["radius"], atol=1e-6)
    assert f.max() < len(v) and np.all((albedo > 0) & (albedo <= 1))


def test_one_studio_box_keeps_the_light_and_floor_still_while_the_subject_moves():
    box = steady_studio_bounds(ball, samples=5, margin=0.1)
    layouts = [studio_layout(replace(ball(t), studio_bounds=box), CAM, 320, 180) for t in (0.0, 0.4, 1.0)]
    for lay in layouts[1:]:
        np.testing.assert_array_equal(lay["key"]["position"], layouts[0]["key"]["position"])
        np.testing.assert_array_equal(lay["floor"][0], layouts[0]["floor"][0])
        np.testing.assert_array_equal(lay["floor"][2], layouts[0]["floor"][2])


def test_steady_box_holds_every_sampled_frame_with_its_margin():
    lo, hi = steady_studio_bounds(ball, samples=3, margin=0.0)
    np.testing.assert_allclose(lo, [-0.5, -0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(hi, [1.5, 0.5, 0.5], atol=1e-6)
    lo2, hi2 = steady_studio_bounds(ball, samples=3, margin=0.1)
    pad = 0.1 * np.linalg.norm(hi - lo)
    np.testing.assert_allclose(lo2, lo - pad)
    np.testing.assert_allclose(hi2, hi + pad)


@pytest.mark.parametrize("bad, msg", [
    (((0, 0, 0),), "shape"),
    (((1, 0, 0), (0, 0, 0)), "lo <= hi"),
    (((0, 0, np.nan), (1, 1, 1)), "finite"),
])
def test_bad_studio_box_is_refused_naming_it(bad, msg):
    with pytest.raises(ValueError, match="studio_bounds") as err:
        replace(ball(0.0), studio_bounds=bad)
    assert msg in str(err.value)


def test_steady_box_arguments_are_checked():
    with pytest.raises(ValueError, match="samples"):
        steady_studio_bounds(ball, samples=1)
    with pytest.raises(ValueError, match="margin"):
        steady_studio_bounds(ball, margin=-0.1)
