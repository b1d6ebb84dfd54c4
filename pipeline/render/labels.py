"""2D overlay: 3D-anchored labels, title and caption drawn crisply onto the rendered image.

Text (plain or matplotlib mathtext such as r"$\\hat{\\mathbf{T}}$"; no LaTeX install needed)
is rasterised with matplotlib's Agg backend into an RGBA patch with a light halo (a stroke
path effect), then alpha-composited with PIL.  Anchors are projected with the placed
camera's `project`, the same formula as Mitsuba's sensor (tests pin the two together).
Sizes scale with the image height, with pixel minimums so the ci preset stays legible.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np

MIN_FIT_PX = 7.0  # titles and captions shrink to fit the width, but not below this
LABEL_HEIGHT = 0.045  # label font size as a share of the image height
LABEL_MIN_PX = 13
TITLE_HEIGHT = 0.048
TITLE_MIN_PX = 12
CAPTION_HEIGHT = 0.040
CAPTION_MIN_PX = 11
HALO = (1.0, 1.0, 1.0, 0.85)  # light outline so text reads on dark tubes and on the floor
MARGIN = 0.025  # of the image height, around title and caption
MAX_NUDGE = 1.6  # a label makes way for others by at most this many label sizes
MATH_FONTSET = "dejavusans"


def _hex_rgb(colour: str) -> tuple[float, float, float]:
    h = str(colour).lstrip("#")
    if len(h) != 6:
        raise ValueError(f"label colour must be '#rrggbb', got {colour!r}")
    return tuple(int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4))


@functools.lru_cache(maxsize=256)
def text_patch(text: str, px: float, colour: str = "#1a1a1a", weight: str = "normal") -> np.ndarray:
    """Rasterise text at a font size of `px` pixels: (h, w, 4) uint8 straight-alpha RGBA, tight."""
    from matplotlib import patheffects, rc_context
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 100.0
    points = px * 72.0 / dpi
    halo = max(1.5, 0.16 * px)
    with rc_context({"mathtext.fontset": MATH_FONTSET, "text.antialiased": True}):
        lines = max(1, text.count("\n") + 1)
        w_in = max(1.0, (len(text) + 4) * px * 0.75 / dpi)
        h_in = max(0.5, lines * px * 2.6 / dpi)
        fig = Figure(figsize=(w_in, h_in), dpi=dpi)
        fig.patch.set_alpha(0.0)
        canvas = FigureCanvasAgg(fig)
        try:
            fig.text(0.5, 0.5, text, fontsize=points, color=_hex_rgb(colour), ha="center", va="center",
                     fontweight=weight,
                     path_effects=[patheffects.withStroke(linewidth=halo * 72.0 / dpi * 2, foreground=HALO)])
            canvas.draw()
        except ValueError as exc:  # mathtext syntax errors
            raise ValueError(f"cannot typeset label {text!r}: {exc}") from None
        rgba = np.asarray(canvas.buffer_rgba()).copy()
    ys, xs = np.nonzero(rgba[..., 3])
    if len(xs) == 0:
        return np.zeros((1, 1, 4), dtype=np.uint8)
    if xs.min() == 0 or ys.min() == 0 or xs.max() == rgba.shape[1] - 1 or ys.max() == rgba.shape[0] - 1:
        warnings.warn(f"label {text!r} may be clipped by its raster box", RuntimeWarning, stacklevel=3)
    patch = np.ascontiguousarray(rgba[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1])
    patch.flags.writeable = False  # cached: shared between calls
    return patch


def label_px(height: int, size: float = 1.0) -> float:
    """Font size in pixels for a label of relative `size` on an image `height` pixels tall."""
    return max(LABEL_MIN_PX, LABEL_HEIGHT * height) * float(size)


@dataclass(frozen=True)
class Placed:
    """One piece of overlay text as laid out: its raster ``patch`` (h, w, 4) with top-left (x, y).

    kind: "label", "title" or "caption".  ``box`` is (x0, y0, x1, y1) in pixels, exclusive end.
    """

    kind: str
    text: str
    patch: np.ndarray
    x: int
    y: int

    @property
    def box(self) -> tuple[int, int, int, int]:
        h, w = self.patch.shape[:2]
        return (self.x, self.y, self.x + w, self.y + h)


def _place(kind: str, text: str, patch: np.ndarray, x0: float, y0: float, W: int, H: int) -> Placed:
    """A patch with its top-left at (x0, y0), shifted to stay inside the W x H frame."""
    patch = patch[:H, :W]
    h, w = patch.shape[:2]
    x = min(max(int(round(x0)), 0), W - w)
    y = min(max(int(round(y0)), 0), H - h)
    return Placed(kind, text, patch, x, y)


def _fitting_patch(text: str, px: float, colour: str, weight: str, max_width: float) -> np.ndarray:
    """`text_patch`, shrunk (to no less than MIN_FIT_PX) so a long title or caption fits the width."""
    patch = text_patch(text, px, colour, weight)
    if patch.shape[1] > max_width:
        smaller = max(MIN_FIT_PX, px * max_width / patch.shape[1] * 0.98)
        patch = text_patch(text, round(smaller, 1), colour, weight)
        if patch.shape[1] > max_width:
            warnings.warn(f"text {text!r} is too long for a {max_width:.0f}px wide image", RuntimeWarning,
                          stacklevel=3)
    return patch


def layout_overlay(size: tuple[int, int], stage=None, camera=None, title: str | None = None,
                   caption: str | None = None) -> list[Placed]:
    """Where every label, the title (top-left) and the caption (bottom centre; default
    stage.caption) go on an image of ``size = (W, H)`` pixels, labels projected with ``camera``.

    Labels never cover the title, the caption or an earlier label when a free spot lies within
    MAX_NUDGE label sizes of where they were put; they move the least distance that clears.
    Labels behind the camera or outside the frame are skipped with a warning.
    """
    W, H = size
    fixed = []  # title and caption first: labels make way for them
    if caption is None and stage is not None:
        caption = getattr(stage, "caption", "") or None
    margin = MARGIN * H
    if title:
        patch = _fitting_patch(title, max(TITLE_MIN_PX, TITLE_HEIGHT * H), "#1a1a1a", "bold", W - 2.4 * margin)
        fixed.append(_place("title", title, patch, margin * 1.2, margin, W, H))
    if caption:
        patch = _fitting_patch(caption, max(CAPTION_MIN_PX, CAPTION_HEIGHT * H), "#333333", "normal",
                               W - 2.4 * margin)
        fixed.append(_place("caption", caption, patch, (W - patch.shape[1]) / 2, H - margin - patch.shape[0], W, H))
    placed = []
    labels = list(getattr(stage, "labels", []) or [])
    if labels:
        if camera is None:
            raise ValueError("draw_overlay needs the placed camera to project the stage's labels")
        anchors = camera.project(np.array([lab.at for lab in labels]), W, H)
        for lab, (u, v, z) in zip(labels, anchors, strict=True):
            where = np.round(np.asarray(lab.at, dtype=float), 3).tolist()
            if not (np.isfinite(u) and np.isfinite(v)) or z <= 0:
                warnings.warn(f"label {lab.text!r} at {where} is behind the camera; skipped", RuntimeWarning,
                              stacklevel=3)
                continue
            if not (0 <= u <= W and 0 <= v <= H):
                warnings.warn(f"label {lab.text!r} at {where} projects outside the frame "
                              f"({u:.0f}, {v:.0f}) of {W}x{H}; skipped", RuntimeWarning, stacklevel=3)
                continue
            px = label_px(H, lab.size)
            patch = text_patch(lab.text, px, lab.colour)
            dx, dy = lab.offset
            cx, cy = u + dx * px, v - dy * px
            item = _place("label", lab.text, patch, cx - patch.shape[1] / 2, cy - patch.shape[0] / 2, W, H)
            placed.append(_make_way(item, placed + fixed, px * MAX_NUDGE, W, H))
    return placed + fixed


def _overlap(a: tuple, b: tuple) -> int:
    """Area in pixels shared by two boxes (x0, y0, x1, y1)."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return max(w, 0) * max(h, 0)


def _make_way(item: Placed, others: list[Placed], reach: float, W: int, H: int) -> Placed:
    """``item`` moved to the nearest spot tried (rings of up to 24 radii out to ``reach`` px, in
    ``_DIRECTIONS``) that clears every box in ``others``; failing that, the spot that overlaps least."""

    def clash(cand: Placed) -> int:
        return sum(_overlap(cand.box, o.box) for o in others)

    best, best_clash = item, clash(item)
    rings = min(24, max(1, int(reach)))
    for k in range(1, rings + 1):
        if best_clash == 0:
            break
        r = reach * k / rings
        for ax, ay in _DIRECTIONS:
            cand = _place(item.kind, item.text, item.patch, item.x + ax * r, item.y + ay * r, W, H)
            c = clash(cand)
            if c < best_clash:
                best, best_clash = cand, c
                if c == 0:
                    break
    return best


#: Directions tried when a label makes way: vertical first (labels are wide and short).
_DIRECTIONS = [(0, -1), (0, 1), (1, 0), (-1, 0), (0.7, -0.7), (-0.7, -0.7), (0.7, 0.7), (-0.7, 0.7)]


def draw_overlay(rgb8: np.ndarray, stage=None, camera=None, title: str | None = None,
                 caption: str | None = None) -> np.ndarray:
    """Draw the stage's labels, a title and a caption (see :func:`layout_overlay`) onto an
    (H, W, 3) uint8 image; returns a new image."""
    img = _check_image(rgb8)
    return paste_overlay(img, layout_overlay((img.shape[1], img.shape[0]), stage, camera, title, caption))


def paste_overlay(rgb8: np.ndarray, items: list[Placed]) -> np.ndarray:
    """Alpha-composite laid-out text (from :func:`layout_overlay`) onto an (H, W, 3) uint8 image."""
    from PIL import Image

    img = _check_image(rgb8)
    canvas = Image.fromarray(img, "RGB").convert("RGBA")
    for item in items:
        canvas.alpha_composite(Image.fromarray(np.ascontiguousarray(item.patch), "RGBA"), dest=(item.x, item.y))
    return np.asarray(canvas.convert("RGB"))


def _check_image(rgb8) -> np.ndarray:
    img = np.asarray(rgb8)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"draw_overlay needs an (H, W, 3) uint8 image, got {img.dtype} {img.shape}")
    return img
