"""Figure lint: four measurable ways a figure stops showing its claim (issue 15, part A).

``lint_figure(figure, stages)`` takes the Stage of every step of one figure (and, if
given, their placed cameras) and returns a list of :class:`Finding`; each names the
figure, the step (1-based, as in image ids ``part1/euler_axis#3``), the rule, the object
or label, and the measured number against its threshold.  Nothing is rendered: the
lint looks at the figure as geometry on the screen of a ``LINT_SIZE`` (960 x 540, the
draft preset) image.

Rules
-----
steady-camera
    The placed camera of a step differs from the figure's first step: the eight corners
    of the box around every step's geometry and labels move more than ``STEADY_PX``
    pixels between the two views.  A step whose Stage says ``moving_camera=True`` is left
    out (a figure that means to move its camera declares it).
foreshortening
    A *labelled* arrow or frame axis (Shape role "arrow"/"axis") whose projected length is
    under ``MIN_LENGTH_SHARE`` of its length: ``|P(tip) - P(start)| / (f L / z)``, with ``f``
    the focal length in pixels and ``z`` the depth of the arrow's midpoint (1 for an arrow
    square to the line of sight, about the sine of its angle to the line of sight
    otherwise).  And an angle arc (role "arc", labelled or not) whose projected area is
    under ``MIN_AREA_SHARE`` of its true area: the sector (centre, arc) as a fan of
    triangles, each projected area over its area times ``(f / z)**2`` (about the cosine of
    the angle between the arc's axis and the line of sight).
colour-on-colour
    An opaque arrow or axis whose visible silhouette touches (within ``TOUCH_PX`` pixels,
    outside the arrow's own footprint) an opaque plain surface (role "": tubes, ribbons,
    spheres, markers, plates; not other glyphs) over at least ``MIN_CONTACT_PX`` pixels
    where the median CIEDE2000 difference between the arrow's colour and the surface's is
    under ``MIN_DELTA_E``.  And a label whose drawn text (glyphs and halo, as laid out by
    ``pipeline.render.labels``) lies over an opaque shape on at least ``MIN_LABEL_SHARE``
    of its pixels with a median ΔE2000 to the label's colour under ``MIN_DELTA_E``.
    Colours are the materials' base colours (per-vertex colours where a shape has them),
    not lit pixels.
hidden-subject
    The object a label names is more than ``MAX_HIDDEN`` covered: of the pixels its own
    triangles cover, the share where another shape's opaque triangles are nearer the
    camera.  A named object that covers no
    pixel at all counts as wholly hidden.

Labels and what they name
-------------------------
``reach`` is ``ATTACH_LABELS`` label sizes (``label_px`` of the image height times the
label's size), measured on the screen from the centre of the label as drawn.
A label *names* a glyph (an arrow, axis or arc) when the glyph's label point (an
arrow's tip; any point of an arc) is drawn within reach: of several, the one whose point
is nearest the label's anchor in 3D.  With no glyph within reach, the label names the
opaque shape with the vertex nearest its anchor in 3D (a see-through one if no opaque
vertex qualifies), provided that vertex is drawn within reach; otherwise it names
nothing (a legend).  Shapes that tie (a frame drawn exactly over its ghost) resolve to
the most visible.  An arrow or axis is *labelled* when a label names it; a frame axis in
the T, N or B material is labelled by its colour alone (the palette names it: red T,
green N, blue B, docs/design.md §3), and a ghost axis is not.

Screen model
------------
Visibility is a z-buffer: every triangle is rasterised at pixel centres (a pixel centre
inside a projected triangle is a camera ray that hits it; the depth is interpolated
perspective-correctly), and each pixel keeps its nearest opaque triangle.  See-through
materials (glass, shell, opacity under 0.5: ghosts) never hide anything: the rendered
image shows what is behind them.  Triangles with a vertex behind the camera are dropped.
The tests check the rasteriser against a Möller–Trumbore ray cast.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, replace

import numpy as np

from pipeline.palette import MATERIALS, srgb_to_linear
from pipeline.render.labels import label_px, layout_overlay
from pipeline.stage import Camera, Stage

__all__ = [
    "Finding", "LINT_SIZE", "RULES", "delta_e2000", "lint_figure", "lint_stage", "linear_rgb_to_lab",
    "steady_camera",
]

LINT_SIZE = (960, 540)  # the draft preset: pixel thresholds below are at this size
RULES = ("steady-camera", "foreshortening", "colour-on-colour", "hidden-subject")

STEADY_PX = 1.0  # steady camera: largest allowed shift of the scene box between steps
MIN_LENGTH_SHARE = 0.40  # foreshortening: labelled arrow's projected / true length
MIN_AREA_SHARE = 0.25  # foreshortening: angle arc's projected / true area
MIN_DELTA_E = 15.0  # colour on colour: CIEDE2000 below this is "nearly the same colour"
TOUCH_PX = 2  # colour on colour: an arrow touches what lies within this many pixels of it
MIN_CONTACT_PX = 6  # ... over at least this many pixels (at LINT_SIZE)
MIN_LABEL_SHARE = 0.10  # ... a label: this share of its drawn pixels over the surface
MAX_HIDDEN = 0.5  # hidden subject: largest allowed covered share of a named object
ATTACH_LABELS = 2.0  # label sizes: how near a label must be drawn to what it names
_AXIS_COLOURS = ("T", "N", "B")  # a frame axis in one of these materials is named by its colour
_SEE_THROUGH = ("glass", "shell")
_MIN_OPACITY = 0.5
_MAX_FRAGMENTS = 3_000_000  # candidate fragments per rasterisation chunk (memory bound)


@dataclass(frozen=True)
class Finding:
    """One fault: ``rule`` fails for ``subject`` (a label's text, an object, "camera") in a step.

    ``measured`` is compared with ``threshold`` (see the module docstring for each rule's
    number and direction); ``detail`` says what was measured in words.
    """

    figure: str
    step: int  # 1-based
    rule: str
    subject: str
    measured: float
    threshold: float
    detail: str = ""

    @property
    def key(self) -> tuple[str, int, str, str]:
        """(figure, step, rule, subject): what a known-findings list records."""
        return (self.figure, self.step, self.rule, self.subject)

    def __str__(self) -> str:
        return (f"{self.figure} step {self.step} {self.rule} {self.subject}: {self.measured:.3g} vs "
                f"{self.threshold:.3g} ({self.detail})")


# --------------------------------------------------------------------------- colour

_SRGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                         [0.2126729, 0.7151522, 0.0721750],
                         [0.0193339, 0.1191920, 0.9503041]])
_D65 = np.array([0.95047, 1.0, 1.08883])


def linear_rgb_to_lab(rgb) -> np.ndarray:
    """CIE L*a*b* (D65) of linear sRGB colours, shape (..., 3) -> (..., 3).

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        Linear (not gamma-encoded) sRGB values in [0, 1], as in ``pipeline.palette``.

    Returns
    -------
    ndarray, shape (..., 3)
        (L*, a*, b*); white is (100, 0, 0).

    Examples
    --------
    >>> np.round(linear_rgb_to_lab([1.0, 0.0, 0.0]), 2).tolist()
    [53.24, 80.09, 67.2]
    """
    rgb = np.asarray(rgb, dtype=np.float64)
    if rgb.shape[-1:] != (3,):
        raise ValueError(f"rgb must have shape (..., 3), got {rgb.shape}")
    xyz = rgb @ _SRGB_TO_XYZ.T / _D65
    eps, kappa = 216 / 24389, 24389 / 27
    f = np.where(xyz > eps, np.cbrt(xyz), (kappa * xyz + 16) / 116)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], axis=-1)


def delta_e2000(lab1, lab2) -> np.ndarray:
    """CIEDE2000 colour difference (kL = kC = kH = 1) of L*a*b* colours, broadcasting (..., 3).

    Follows G. Sharma, W. Wu, E. N. Dalal, "The CIEDE2000 color-difference formula:
    implementation notes, supplementary test data, and mathematical observations",
    Color Res. Appl. 30 (2005) 21, whose test pairs the tests use.

    Parameters
    ----------
    lab1, lab2 : array_like, shape (..., 3)
        Colours as (L*, a*, b*).

    Returns
    -------
    ndarray, shape (...)
        ΔE00 >= 0; about 1 is a just noticeable difference.

    Examples
    --------
    >>> round(float(delta_e2000([50, 2.6772, -79.7751], [50, 0, -82.7485])), 4)
    2.0425
    """
    a1, a2 = np.asarray(lab1, dtype=np.float64), np.asarray(lab2, dtype=np.float64)
    for name, a in (("lab1", a1), ("lab2", a2)):
        if a.shape[-1:] != (3,):
            raise ValueError(f"{name} must have shape (..., 3), got {a.shape}")
    L1, A1, B1 = np.moveaxis(a1, -1, 0)
    L2, A2, B2 = np.moveaxis(a2, -1, 0)
    c_bar = (np.hypot(A1, B1) + np.hypot(A2, B2)) / 2
    g = 0.5 * (1 - np.sqrt(c_bar**7 / (c_bar**7 + 25.0**7)))
    ap1, ap2 = (1 + g) * A1, (1 + g) * A2
    cp1, cp2 = np.hypot(ap1, B1), np.hypot(ap2, B2)
    hp1 = np.where(cp1 == 0, 0.0, np.degrees(np.arctan2(B1, ap1)) % 360)
    hp2 = np.where(cp2 == 0, 0.0, np.degrees(np.arctan2(B2, ap2)) % 360)
    dl = L2 - L1
    dc = cp2 - cp1
    dh = hp2 - hp1
    dh = np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh))
    dh = np.where(cp1 * cp2 == 0, 0.0, dh)
    dH = 2 * np.sqrt(cp1 * cp2) * np.sin(np.radians(dh) / 2)
    l_bar = (L1 + L2) / 2
    cp_bar = (cp1 + cp2) / 2
    hsum = hp1 + hp2
    h_bar = np.where(np.abs(hp1 - hp2) <= 180, hsum / 2, np.where(hsum < 360, (hsum + 360) / 2, (hsum - 360) / 2))
    h_bar = np.where(cp1 * cp2 == 0, hsum, h_bar)
    t = (1 - 0.17 * np.cos(np.radians(h_bar - 30)) + 0.24 * np.cos(np.radians(2 * h_bar))
         + 0.32 * np.cos(np.radians(3 * h_bar + 6)) - 0.20 * np.cos(np.radians(4 * h_bar - 63)))
    d_theta = 30 * np.exp(-(((h_bar - 275) / 25) ** 2))
    rc = 2 * np.sqrt(cp_bar**7 / (cp_bar**7 + 25.0**7))
    sl = 1 + 0.015 * (l_bar - 50) ** 2 / np.sqrt(20 + (l_bar - 50) ** 2)
    sc = 1 + 0.045 * cp_bar
    sh = 1 + 0.015 * cp_bar * t
    rt = -np.sin(np.radians(2 * d_theta)) * rc
    return np.sqrt((dl / sl) ** 2 + (dc / sc) ** 2 + (dH / sh) ** 2 + rt * (dc / sc) * (dH / sh))


def _hex_lab(colour: str) -> np.ndarray:
    return linear_rgb_to_lab(srgb_to_linear(colour))


# --------------------------------------------------------------------------- screen

def _see_through(shape) -> bool:
    look = shape.look
    return look.kind in _SEE_THROUGH or look.opacity < _MIN_OPACITY


def _look_name(shape) -> str:
    """A short name for how a shape looks: its palette name, 'per-vertex', or the sRGB hex."""
    if shape.colours is not None:
        return "per-vertex"
    if isinstance(shape.material, str):
        return shape.material
    for name, m in MATERIALS.items():
        if m == shape.look:
            return name
    c = np.asarray(shape.look.colour)
    c = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return "#" + "".join(f"{int(round(255 * x)):02x}" for x in np.clip(c, 0, 1))


def _rasterise(uvz: np.ndarray, faces: np.ndarray, width: int, height: int):
    """Fragments (pixel index, depth, triangle index) of every triangle at pixel centres.

    uvz: (n, 3) projected vertices (pixel u, v and camera depth).  A pixel (i, j) has its
    centre at (i + 0.5, j + 0.5).  Scanline: each pixel row through a triangle covers the
    span between the triangle's edges on the row's centre line (a pixel centre on an edge
    counts for both triangles).  1/depth is affine on the screen over a flat triangle, so
    depth comes from that plane: perspective-correct.
    """
    tri = uvz[faces]  # (m, 3, 3)
    order = np.argsort(tri[..., 1], axis=1)  # vertices top (smallest v) to bottom
    tri = np.take_along_axis(tri, order[..., None], axis=1)
    (ut, um, ub), (vt, vm, vb), z = tri[..., 0].T, tri[..., 1].T, tri[..., 2]
    ok = np.all(z > 1e-9, axis=1) & np.all(np.isfinite(tri[..., :2]), axis=(1, 2))
    area = (um - ut) * (vb - vt) - (ub - ut) * (vm - vt)
    ok &= (area != 0) & (np.maximum(np.maximum(ut, um), ub) >= 0.5)
    ok &= np.minimum(np.minimum(ut, um), ub) <= width - 0.5
    with np.errstate(divide="ignore", invalid="ignore"):
        w = 1.0 / z
        ga = ((w[:, 1] - w[:, 0]) * (vb - vt) - (w[:, 2] - w[:, 0]) * (vm - vt)) / area  # d(1/z)/du
        gb = ((w[:, 2] - w[:, 0]) * (um - ut) - (w[:, 1] - w[:, 0]) * (ub - ut)) / area  # d(1/z)/dv
        gc = w[:, 0] - ga * ut - gb * vt
        s_long = np.where(vb != vt, (ub - ut) / (vb - vt), 0.0)
        s_top = np.where(vm != vt, (um - ut) / (vm - vt), 0.0)
        s_bot = np.where(vb != vm, (ub - um) / (vb - vm), 0.0)
    y0 = np.maximum(np.ceil(np.where(ok, vt, 0) - 0.5), 0).astype(np.int64)
    y1 = np.minimum(np.floor(np.where(ok, vb, -1) - 0.5), height - 1).astype(np.int64)
    rows = np.where(ok, y1 - y0 + 1, 0).clip(0)
    live = np.nonzero(rows)[0]
    csum = np.cumsum(rows[live])
    pix_out, dep_out, tri_out = [], [], []
    start = 0
    while start < len(live):
        base = csum[start - 1] if start else 0
        stop = max(int(np.searchsorted(csum, base + _MAX_FRAGMENTS // 8, side="right")), start + 1)
        idx = live[start:stop]
        start = stop
        cnt = rows[idx]
        t = np.repeat(idx, cnt)
        yc = y0[t] + np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt) + 0.5
        x_long = ut[t] + (yc - vt[t]) * s_long[t]
        upper = yc < vm[t]
        x_short = np.where(upper, ut[t] + (yc - vt[t]) * s_top[t], um[t] + (yc - vm[t]) * s_bot[t])
        c0 = np.maximum(np.ceil(np.minimum(x_long, x_short) - 0.5), 0).astype(np.int64)
        c1 = np.minimum(np.floor(np.maximum(x_long, x_short) - 0.5), width - 1).astype(np.int64)
        n = (c1 - c0 + 1).clip(0)
        tf = np.repeat(t, n)
        cx = np.repeat(c0, n) + np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
        cy = np.repeat(yc, n)
        inv = ga[tf] * (cx + 0.5) + gb[tf] * cy + gc[tf]
        pix_out.append((cy - 0.5).astype(np.int64) * width + cx)
        dep_out.append(1.0 / inv)
        tri_out.append(tf)
    if not pix_out:
        return np.empty(0, np.int64), np.empty(0), np.empty(0, np.int64)
    return np.concatenate(pix_out), np.concatenate(dep_out), np.concatenate(tri_out)


def _nearest_per_pixel(pix: np.ndarray, depth: np.ndarray):
    """Indices into (pix, depth) of the nearest fragment of each distinct pixel."""
    if len(pix) == 0:
        return np.empty(0, np.int64)
    order = np.lexsort((depth, pix))
    first = np.ones(len(order), bool)
    first[1:] = pix[order[1:]] != pix[order[:-1]]
    return order[first]


class ScreenView:
    """A Stage as seen by a placed camera on a ``size`` image: fragments and a z-buffer.

    Attributes used by the rules: ``shapes``; ``uvz`` (projected vertices);
    ``winner`` (h*w,) index of the nearest opaque triangle per pixel (-1: none), ``zbuf``
    its depth (inf: none); ``shape_of_tri``.
    """

    def __init__(self, stage: Stage, camera: Camera, size=LINT_SIZE):
        self.stage, self.camera = stage, camera
        self.width, self.height = int(size[0]), int(size[1])
        self.focal = (self.width / 2) / np.tan(np.radians(camera.fov) / 2)
        self.shapes = list(stage.objects)
        verts = [np.asarray(s.mesh.vertices, dtype=np.float64) for s in self.shapes]
        nv = np.cumsum([0] + [len(v) for v in verts])
        self.vertices = np.concatenate(verts)
        self.shape_of_vertex = np.repeat(np.arange(len(verts)), np.diff(nv))
        faces = [np.asarray(s.mesh.faces, dtype=np.int64) + o for s, o in zip(self.shapes, nv[:-1], strict=True)]
        nf = np.cumsum([0] + [len(f) for f in faces])
        self.faces = np.concatenate(faces)
        self.shape_of_tri = np.repeat(np.arange(len(faces)), np.diff(nf))
        self.uvz = camera.project(self.vertices, self.width, self.height)
        self.opaque = np.array([not _see_through(s) for s in self.shapes])
        # The z-buffer: the nearest opaque fragment per pixel.  See-through shapes are
        # rasterised only when asked for (their footprint), since they hide nothing.
        first_tri = np.searchsorted(self.shape_of_tri, np.arange(len(self.shapes) + 1))
        self._first_tri = first_tri
        opaque_tri = self.opaque[self.shape_of_tri]
        pix, depth, tri = _rasterise(self.uvz, self.faces[opaque_tri], self.width, self.height)
        tri = np.nonzero(opaque_tri)[0][tri]
        self.zbuf = np.full(self.width * self.height, np.inf)
        np.minimum.at(self.zbuf, pix, depth)
        self.winner = np.full(self.width * self.height, -1, np.int64)
        top = depth <= self.zbuf[pix]
        self.winner[pix[top]] = tri[top]
        # Fragments come out in triangle order, so grouped by shape.
        self._frags = (pix, depth, np.searchsorted(tri, first_tri))
        self._footprints: dict[int, tuple] = {}
        self._shape_lab = linear_rgb_to_lab(np.clip(np.array([
            s.look.colour if s.colours is None else np.asarray(s.colours).mean(axis=0) for s in self.shapes]), 0, 1))
        self._face_lab: dict[int, np.ndarray] = {}
        self._glyph_uvz: dict[int, np.ndarray] = {}

    def footprint(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(pixels shape k covers on its own, the subset where no opaque geometry is nearer)."""
        if k not in self._footprints:
            if self.opaque[k]:
                pix, depth, bounds = self._frags
                pix, depth = pix[bounds[k]:bounds[k + 1]], depth[bounds[k]:bounds[k + 1]]
            else:
                faces = self.faces[self._first_tri[k]:self._first_tri[k + 1]]
                pix, depth, _ = _rasterise(self.uvz, faces, self.width, self.height)
            near = _nearest_per_pixel(pix, depth)
            own, d = pix[near], depth[near]
            visible = d <= self.zbuf[own] * (1 + 1e-9) + 1e-12
            self._footprints[k] = (own, own[visible])
        return self._footprints[k]

    def winner_shape(self, pixels: np.ndarray) -> np.ndarray:
        """Shape index of the nearest opaque triangle at each pixel (-1: none)."""
        t = self.winner[pixels]
        return np.where(t >= 0, self.shape_of_tri[np.maximum(t, 0)], -1)

    def triangle_lab(self, tris: np.ndarray) -> np.ndarray:
        """L*a*b* of the given triangles' colours (material, or the mean of per-vertex colours)."""
        tris = np.asarray(tris)
        shapes = self.shape_of_tri[tris]
        out = self._shape_lab[shapes]
        for k in np.unique(shapes):
            s = self.shapes[k]
            if s.colours is None:
                continue
            if k not in self._face_lab:
                rgb = np.asarray(s.colours)[np.asarray(s.mesh.faces)].mean(axis=1)
                self._face_lab[k] = linear_rgb_to_lab(np.clip(rgb, 0, 1))
            sel = shapes == k
            out[sel] = self._face_lab[k][tris[sel] - self._first_tri[k]]
        return out

    def shape_lab(self, k: int) -> np.ndarray:
        """One L*a*b* colour for shape k (its material, or the mean of its per-vertex colours)."""
        return self._shape_lab[k]

    def glyph_uvz(self, k: int) -> np.ndarray:
        """Projected label points of glyph shape k (see ``_glyph_points``), cached."""
        if k not in self._glyph_uvz:
            self._glyph_uvz[k] = self.project_px(_glyph_points(self.shapes[k]))
        return self._glyph_uvz[k]

    def project_px(self, points) -> np.ndarray:
        return self.camera.project(np.asarray(points, dtype=np.float64), self.width, self.height)


# --------------------------------------------------------------------------- labels

_MATH = {r"^\circ": "°", r"\theta": "θ", r"\kappa": "κ", r"\tau": "τ", r"\phi": "φ", r"\psi": "ψ",
         r"\omega": "ω", r"\pi": "π", r"\alpha": "α", r"\beta": "β", r"\sigma": "σ", r"\Omega": "Ω",
         r"\Delta": "Δ", r"\rho": "ρ", r"\infty": "∞", r"\to": "→", r"\leftrightarrow": "↔", r"\cong": "≅",
         r"\geq": "≥", r"\leq": "≤", r"\pm": "±", r"\cdot": "·", r"\times": "×", r"\sqrt": "√",
         r"\mathbb{R}": "ℝ", r"\mathbb{C}": "ℂ", r"\mathbb{H}": "ℍ", r"\,": " ", r"\ ": " "}
_ACCENTS = {"hat": "\u0302", "bar": "\u0304", "overline": "\u0304", "tilde": "\u0303", "vec": "\u20d7"}


def label_name(text: str) -> str:
    """A readable plain form of a label's mathtext, for findings: r"$\\hat{\\mathbf{B}}$" -> "B̂".

    Examples
    --------
    >>> label_name(r"$\\hat{\\mathbf{T}}$"), label_name(r"$100^\\circ$")
    ('T̂', '100°')
    """
    s = text
    for k, v in _MATH.items():
        s = s.replace(k, v)
    for _ in range(3):
        s = re.sub(r"\\(?:mathbf|mathrm|mathit|boldsymbol|mathsf|operatorname)\{([^{}]*)\}", r"\1", s)
        s = re.sub(r"\\(hat|bar|overline|tilde|vec)\{([^{}]*)\}", lambda m: m.group(2) + _ACCENTS[m.group(1)], s)
        s = re.sub(r"\\frac\{([^{}]*)\}\{([^{}]*)\}", r"\1/\2", s)
    s = s.replace("$", "").replace("{", "").replace("}", "").replace("\\", "")
    return " ".join(s.split()) or text


@dataclass(frozen=True)
class _DrawnLabel:
    index: int
    name: str
    centre: np.ndarray  # (u, v) of the drawn box centre
    pixels: np.ndarray  # flat pixel indices of its glyphs and halo
    names: int  # index of the shape it names, -1 for none


def _drawn_labels(view: ScreenView, title: str | None) -> list[_DrawnLabel]:
    stage, W, H = view.stage, view.width, view.height
    if not stage.labels:
        return []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        items = [it for it in layout_overlay((W, H), stage, view.camera, title=title) if it.kind == "label"]
    names = [label_name(lab.text) for lab in stage.labels]
    seen: dict[str, int] = {}
    out, j = [], 0
    for i, lab in enumerate(stage.labels):
        name = names[i]
        if names.count(name) > 1:
            seen[name] = seen.get(name, 0) + 1
            name = f"{name} #{seen[name]}"
        if j >= len(items) or items[j].text != lab.text:
            continue  # skipped by the layout (behind the camera or off the frame)
        it = items[j]
        j += 1
        x0, y0, x1, y1 = it.box
        ys, xs = np.nonzero(it.patch[..., 3] >= 128)
        pixels = (ys + y0) * W + (xs + x0)
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        out.append(_DrawnLabel(i, name, centre, pixels, _named_shape(view, lab, centre)))
    return out


def _glyph_points(shape) -> np.ndarray:
    """The points a glyph's label sits by: an arrow's tip, an arc's points (not its centre)."""
    if shape.role in ("arrow", "axis"):
        return np.asarray(shape.anchor[-1:])
    return np.asarray(shape.anchor[1:])


def _named_shape(view: ScreenView, lab, centre: np.ndarray) -> int:
    """Index of the shape a label names, or -1 (see the module docstring)."""
    a = np.asarray(lab.at)
    reach = ATTACH_LABELS * label_px(view.height, lab.size)
    glyphs = []  # (3D distance, shape) of glyphs whose label point is drawn within reach
    for k, s in enumerate(view.shapes):
        if s.role:
            pts = _glyph_points(s)
            uvz = view.glyph_uvz(k)
            near = (np.linalg.norm(uvz[:, :2] - centre, axis=1) <= reach) & (uvz[:, 2] > 0)
            if near.any():
                glyphs.append((float(np.min(np.linalg.norm(pts[near] - a, axis=1))), k))
    if glyphs:
        dmin = min(glyphs)[0]
        ties = [k for dist, k in glyphs if dist <= dmin * (1 + 1e-6) + 1e-9]
    else:
        ties = []
        d = np.linalg.norm(view.vertices - a, axis=1)
        for pool in (view.opaque[view.shape_of_vertex], np.ones(len(d), bool)):
            dd = np.where(pool, d, np.inf)
            v = int(np.argmin(dd))
            if np.isfinite(dd[v]) and np.linalg.norm(view.uvz[v, :2] - centre) <= reach and view.uvz[v, 2] > 0:
                ties = list(np.unique(view.shape_of_vertex[dd <= dd[v] * (1 + 1e-6) + 1e-9]))
                break
    if not ties:
        return -1
    # Shapes that coincide where the label points (a frame drawn over its ghost): the most visible.
    return int(max(ties, key=lambda k: len(view.footprint(k)[1]))) if len(ties) > 1 else int(ties[0])


def _naming_label(labels: list[_DrawnLabel], k: int) -> _DrawnLabel | None:
    """The (first) label that names shape k, if any."""
    return next((lab for lab in labels if lab.names == k), None)


def _subject(view: ScreenView, labels: list[_DrawnLabel], k: int) -> str:
    """The name of the label that names shape k, else the shape's name and look."""
    lab = _naming_label(labels, k)
    if lab is not None:
        return lab.name
    s = view.shapes[k]
    return f"{s.name or 'shape'}[{_look_name(s)}]"


# --------------------------------------------------------------------------- rules

def steady_camera(figure: str, stages: list[Stage], cameras: list[Camera], size=LINT_SIZE) -> list[Finding]:
    """The steady-camera rule over all steps of one figure (see the module docstring).

    Parameters
    ----------
    figure : str
        Figure id, recorded in the findings.
    stages : list of Stage
        Every step, in order; a step with ``moving_camera=True`` is left out.
    cameras : list of Camera
        Their placed cameras.
    size : (int, int)
        Image size in pixels the shift is measured on.

    Returns
    -------
    list of Finding
        One per step whose view moved more than ``STEADY_PX`` from the first compared step.

    Examples
    --------
    >>> from pipeline.geometry import marker
    >>> st = Stage([marker((0, 0, 0), 0.5)])
    >>> a, b = Camera((0, 0, 0), (10, 0, 0)), Camera((0, 0.1, 0), (10, 0.1, 0))
    >>> [f.step for f in steady_camera("demo", [st, st], [a, b])]
    [2]
    """
    W, H = size
    steps = [k for k, st in enumerate(stages) if not st.moving_camera]
    if len(steps) < 2:
        return []
    pts = []
    for st in stages:
        lo, hi = st.bounds()
        pts += [lo, hi]
        if st.labels:
            pts.append(np.array([lab.at for lab in st.labels]))
    pts = np.vstack([np.atleast_2d(p) for p in pts])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    corners = np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]] for i in (0, 1) for j in (0, 1)
                        for k in (0, 1)])
    ref = cameras[steps[0]].project(corners, W, H)[:, :2]
    out = []
    for k in steps[1:]:
        shift = float(np.max(np.linalg.norm(cameras[k].project(corners, W, H)[:, :2] - ref, axis=1)))
        if shift > STEADY_PX:
            out.append(Finding(figure, k + 1, "steady-camera", "camera", shift, STEADY_PX,
                               f"the scene box moves {shift:.1f} px from step {steps[0] + 1}'s view; "
                               "declare Stage(moving_camera=True) if meant"))
    return out


def _foreshortening(view, labels, figure, step) -> list[Finding]:
    out = []
    for k, s in enumerate(view.shapes):
        if s.role in ("arrow", "axis"):
            lab = _naming_label(labels, k)
            if lab is None and not (s.role == "axis" and s.material in _AXIS_COLOURS):
                continue
            name = lab.name if lab is not None else f"{s.name}[{s.material}]"
            a, b = np.asarray(s.anchor[0]), np.asarray(s.anchor[-1])
            uvz = view.project_px([a, b, (a + b) / 2])
            if np.any(uvz[:, 2] <= 0):
                continue
            true_px = view.focal * np.linalg.norm(b - a) / uvz[2, 2]
            share = float(np.linalg.norm(uvz[1, :2] - uvz[0, :2]) / true_px)
            if share < MIN_LENGTH_SHARE:
                how = "labelled" if lab is not None else f"unlabelled, its colour names it {s.material}"
                out.append(Finding(figure, step, "foreshortening", name, share, MIN_LENGTH_SHARE,
                                   f"{s.name} ({s.role}, {how}) projects to {share:.0%} of its length: it points "
                                   "at the camera"))
        elif s.role == "arc":
            p = np.asarray(s.anchor)
            c, rim = p[0], p[1:]
            e1, e2 = rim[:-1] - c, rim[1:] - c
            area3 = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
            uvz = view.project_px(np.vstack([c[None], rim]))
            if np.any(uvz[:, 2] <= 0) or area3.sum() == 0:
                continue
            zc = view.project_px(c + (e1 + e2) / 3)[:, 2]
            uc, ur = uvz[0, :2], uvz[1:, :2]
            f1, f2 = ur[:-1] - uc, ur[1:] - uc
            area2 = 0.5 * np.abs(f1[:, 0] * f2[:, 1] - f1[:, 1] * f2[:, 0])
            share = float(area2.sum() / np.sum(area3 * (view.focal / zc) ** 2))
            if share < MIN_AREA_SHARE:
                out.append(Finding(figure, step, "foreshortening", _subject(view, labels, k), share,
                                   MIN_AREA_SHARE, f"{s.name} (arc) projects to {share:.0%} of its area: seen "
                                   "nearly edge-on"))
    return out


def _dilate(mask: np.ndarray, r: int) -> np.ndarray:
    out = mask.copy()
    h, w = mask.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx == 0 and dy == 0:
                continue
            ys, yd = (slice(0, h - dy), slice(dy, h)) if dy >= 0 else (slice(-dy, h), slice(0, h + dy))
            xs, xd = (slice(0, w - dx), slice(dx, w)) if dx >= 0 else (slice(-dx, w), slice(0, w + dx))
            out[yd, xd] |= mask[ys, xs]
    return out


def _colour_on_colour(view, labels, figure, step) -> list[Finding]:
    W, H = view.width, view.height
    groups: dict[str, list] = {}  # subject -> [(median dE, contact px, count of arrows)]
    for k, s in enumerate(view.shapes):
        if s.role not in ("arrow", "axis") or not view.opaque[k]:
            continue
        own, visible = view.footprint(k)
        if len(visible) == 0:
            continue
        ys, xs = np.divmod(visible, W)
        y0, y1 = max(ys.min() - TOUCH_PX, 0), min(ys.max() + TOUCH_PX + 1, H)
        x0, x1 = max(xs.min() - TOUCH_PX, 0), min(xs.max() + TOUCH_PX + 1, W)
        mask = np.zeros((y1 - y0, x1 - x0), bool)
        mask[ys - y0, xs - x0] = True
        ring_y, ring_x = np.nonzero(_dilate(mask, TOUCH_PX) & ~mask)
        ring = (ring_y + y0) * W + (ring_x + x0)
        ring = np.setdiff1d(ring, own)
        who = view.winner_shape(ring)
        lab_k = view.shape_lab(k)
        for j in np.unique(who[who >= 0]):
            if view.shapes[j].role:
                continue  # arrows on arrows, arcs: not a surface
            on = ring[who == j]
            if len(on) < MIN_CONTACT_PX:
                continue
            de = float(np.median(delta_e2000(lab_k, view.triangle_lab(view.winner[on]))))
            if de < MIN_DELTA_E:
                t = view.shapes[j]
                subject = f"{s.name}[{_look_name(s)}] on {t.name}[{_look_name(t)}]"
                groups.setdefault(subject, []).append((de, len(on)))
    out = [Finding(figure, step, "colour-on-colour", subj,
                   min(d for d, _ in v), MIN_DELTA_E,
                   f"{len(v)} arrow(s) touch a surface of their colour over {sum(n for _, n in v)} px; "
                   f"median ΔE2000 {min(d for d, _ in v):.1f}")
           for subj, v in groups.items()]
    for lab in labels:
        if len(lab.pixels) == 0:
            continue
        who = view.winner_shape(lab.pixels)
        lab_l = _hex_lab(view.stage.labels[lab.index].colour)
        for j in np.unique(who[who >= 0]):
            on = lab.pixels[who == j]
            share = len(on) / len(lab.pixels)
            if share < MIN_LABEL_SHARE:
                continue
            de = float(np.median(delta_e2000(lab_l, view.triangle_lab(view.winner[on]))))
            if de < MIN_DELTA_E:
                t = view.shapes[j]
                out.append(Finding(figure, step, "colour-on-colour", f"{lab.name} on {t.name}[{_look_name(t)}]",
                                   de, MIN_DELTA_E, f"{share:.0%} of the label lies on it; median ΔE2000 {de:.1f}"))
    return out


def _hidden_subject(view, labels, figure, step) -> list[Finding]:
    out = []
    for lab in labels:
        if lab.names < 0:
            continue
        own, visible = view.footprint(lab.names)
        s = view.shapes[lab.names]
        if len(own) == 0:
            out.append(Finding(figure, step, "hidden-subject", lab.name, 1.0, MAX_HIDDEN,
                               f"{s.name} covers no pixel"))
            continue
        hidden = 1.0 - len(visible) / len(own)
        if hidden > MAX_HIDDEN:
            out.append(Finding(figure, step, "hidden-subject", lab.name, hidden, MAX_HIDDEN,
                               f"{s.name}[{_look_name(s)}] is {hidden:.0%} covered ({len(visible)} of {len(own)} px "
                               "visible)"))
    return out


def lint_stage(stage: Stage, camera: Camera | None = None, figure: str = "", step: int = 1,
               size=LINT_SIZE, title: str | None = None) -> list[Finding]:
    """The per-step rules (foreshortening, colour on colour, hidden subject) on one Stage.

    Parameters
    ----------
    stage : Stage
    camera : Camera, optional
        The placed camera; default ``stage.placed_camera(width / height)``.
    figure, step : str, int
        Recorded in the findings (step is 1-based).
    size : (int, int)
        Image size the pixel thresholds refer to; keep the default.
    title : str, optional
        The image title, which labels make way for when they are laid out.

    Returns
    -------
    list of Finding

    Examples
    --------
    >>> from pipeline.geometry import triad
    >>> from pipeline.stage import Label
    >>> st = Stage([triad(np.eye(3))], [Label("z", at=(0, 0, 1.15))],
    ...            Camera.looking_at(azimuth=30, elevation=88))
    >>> [f.rule for f in lint_stage(st)]
    ['foreshortening']
    """
    if not isinstance(stage, Stage):
        raise TypeError(f"stage must be a Stage, got {type(stage).__name__}")
    W, H = int(size[0]), int(size[1])
    cam = stage.placed_camera(W / H) if camera is None else camera
    if cam.origin is None:
        raise ValueError("camera must be placed (have an origin); pass stage.placed_camera(aspect)")
    view = ScreenView(stage, cam, (W, H))
    labels = _drawn_labels(view, title)
    found = (_foreshortening(view, labels, figure, step) + _colour_on_colour(view, labels, figure, step)
             + _hidden_subject(view, labels, figure, step))
    return _numbered(found)


def _numbered(found: list[Finding]) -> list[Finding]:
    """Findings with a repeated (rule, subject) numbered " #1", " #2", ... in order, so keys are unique."""
    seen: dict[tuple, int] = {}
    total: dict[tuple, int] = {}
    for f in found:
        total[(f.rule, f.subject)] = total.get((f.rule, f.subject), 0) + 1
    out = []
    for f in found:
        key = (f.rule, f.subject)
        if total[key] > 1:
            seen[key] = seen.get(key, 0) + 1
            f = replace(f, subject=f"{f.subject} #{seen[key]}")
        out.append(f)
    return out


def lint_figure(figure: str, stages: list[Stage], cameras: list[Camera] | None = None, size=LINT_SIZE,
                titles: list[str] | None = None) -> list[Finding]:
    """Every rule over every step of one figure.

    Parameters
    ----------
    figure : str
        The figure id, e.g. "part1/euler_axis" (recorded in the findings).
    stages : list of Stage
        One per step, in order.
    cameras : list of Camera, optional
        Their placed cameras; default ``stage.placed_camera(width / height)`` for each.
    size : (int, int)
        Image size the pixel thresholds refer to; keep the default.
    titles : list of str, optional
        The image title of each step (labels make way for it).

    Returns
    -------
    list of Finding
        Sorted by step, rule and subject.
    """
    stages = list(stages)
    if not stages:
        raise ValueError(f"{figure}: lint_figure needs at least one stage")
    W, H = int(size[0]), int(size[1])
    cams = [st.placed_camera(W / H) for st in stages] if cameras is None else list(cameras)
    if len(cams) != len(stages):
        raise ValueError(f"{figure}: {len(stages)} stages but {len(cams)} cameras")
    titles = [None] * len(stages) if titles is None else list(titles)
    out = steady_camera(figure, stages, cams, (W, H))
    for k, (st, cam, title) in enumerate(zip(stages, cams, titles, strict=True)):
        out += lint_stage(st, cam, figure, k + 1, (W, H), title)
    return sorted(out, key=lambda f: (f.step, RULES.index(f.rule), f.subject))
