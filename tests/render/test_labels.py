"""Overlay layout: labels make way for the title, the caption and each other (no renderer needed)."""

import itertools

import numpy as np
import pytest

from pipeline.render.labels import MAX_NUDGE, label_px, layout_overlay
from pipeline.stage import Camera, Label

W, H = 960, 540
CAM = Camera(target=(0.0, 0.0, 0.0), origin=(10.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov=30.0)


class _Stage:  # the overlay reads only `labels` and `caption`
    def __init__(self, labels, caption=None):
        self.labels, self.caption = labels, caption


def _overlap(a, b):
    return max(min(a[2], b[2]) - max(a[0], b[0]), 0) * max(min(a[3], b[3]) - max(a[1], b[1]), 0)


def _centre(item):
    x0, y0, x1, y1 = item.box
    return np.array([(x0 + x1) / 2, (y0 + y1) / 2])


def test_a_label_with_room_stays_centred_on_its_anchor():
    (item,) = layout_overlay((W, H), _Stage([Label("alone", at=(0.0, 0.5, 0.5))]), CAM)
    u, v, _ = CAM.project([(0.0, 0.5, 0.5)], W, H)[0]
    np.testing.assert_allclose(_centre(item), [u, v], atol=1.0)


def test_labels_at_one_anchor_make_way_for_each_other_by_a_bounded_nudge():
    labs = [Label(t, at=(0.0, 0.3, 0.2)) for t in ("first", "second", r"$\hat{\mathbf{T}}$")]
    items = layout_overlay((W, H), _Stage(labs), CAM)
    assert [i.text for i in items] == ["first", "second", r"$\hat{\mathbf{T}}$"]
    for a, b in itertools.combinations(items, 2):
        assert _overlap(a.box, b.box) == 0, (a.text, b.text)
    u, v, _ = CAM.project([(0.0, 0.3, 0.2)], W, H)[0]
    np.testing.assert_allclose(_centre(items[0]), [u, v], atol=1.0)  # the first keeps its place
    reach = MAX_NUDGE * label_px(H)
    for it in items[1:]:
        assert 0 < np.linalg.norm(_centre(it) - [u, v]) <= reach + 1.5


def _at_pixel(u, v):
    """The point on the plane x = 0 that CAM projects to pixel (u, v) (the map is affine there)."""
    o, ey, ez = CAM.project([(0, 0, 0), (0, 1, 0), (0, 0, 1)], W, H)[:, :2]
    y, z = np.linalg.solve(np.column_stack([ey - o, ez - o]), np.array([u, v]) - o)
    return (0.0, y, z)


def test_labels_keep_off_the_title_and_the_caption():
    low = Label("low", at=_at_pixel(W / 2, H - 25))  # in the caption's band
    high = Label("high", at=_at_pixel(60, 35))  # in the title's band
    np.testing.assert_allclose(CAM.project([low.at], W, H)[0, :2], [W / 2, H - 25], atol=1e-6)
    items = layout_overlay((W, H), _Stage([low, high], caption="a caption across the bottom"), CAM,
                           title="A title at the top left")
    assert [i.kind for i in items] == ["label", "label", "title", "caption"]
    labels, fixed = items[:2], items[2:]
    for lab, other in itertools.product(labels, fixed):
        assert _overlap(lab.box, other.box) == 0, (lab.text, other.kind)
    assert labels[0].box[3] <= fixed[1].box[1] and labels[1].box[1] >= fixed[0].box[3]  # above / below


def test_crowding_beyond_the_reach_still_places_every_label():
    labs = [Label(f"crowded label {k}", at=(0.0, 0.0, 0.0)) for k in range(30)]
    items = layout_overlay((W, H), _Stage(labs), CAM)
    assert len(items) == 30
    for it in items:  # inside the frame, whatever the clash
        x0, y0, x1, y1 = it.box
        assert 0 <= x0 and 0 <= y0 and x1 <= W and y1 <= H


def test_labels_need_the_camera():
    with pytest.raises(ValueError, match="placed camera"):
        layout_overlay((W, H), _Stage([Label("x", at=(0, 0, 0))]), None)
