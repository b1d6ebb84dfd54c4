"""What a figure shows: objects, labels, a camera.  Pure data; the pipeline does the rest.

Camera convention (matches Mitsuba's `perspective` sensor with `fov_axis="x"` and
`look_at(origin, target, up)`): the image x axis points right, y down; `fov` is the
horizontal field of view in degrees; a point p projects to

    u = W/2 + f * (p·right)/(p·forward),   v = H/2 - f * (p·up)/(p·forward),
    f = (W/2) / tan(fov/2),

with p taken relative to the camera origin.  World is right-handed, z up.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from pipeline.checks import as_vec3
from pipeline.geometry.shape import Shape, flatten
from pipeline.palette import text_colour

#: Fit points above this many are reduced to their convex hull's vertices (`_hull_points`).
HULL_ABOVE = 4096


def _hull_points(pts: np.ndarray) -> np.ndarray:
    """The points of `pts` (n, 3) that are vertices of its convex hull, in their order (all of them when
    n <= HULL_ABOVE or the set is flat).

    The camera fit only ever takes maxima and minima of linear and linear-fractional functions of the
    points and of their distance to the target, which a convex set attains at its hull's vertices: the
    same fit from a few hundred points instead of an animation's 10⁵-10⁶ (and a small cache key).
    """
    if len(pts) <= HULL_ABOVE:
        return pts
    from scipy.spatial import ConvexHull, QhullError

    try:
        return pts[np.sort(ConvexHull(pts).vertices)]
    except QhullError:  # flat or degenerate: keep every point
        return pts


@dataclass(frozen=True)
class Camera:
    """A pinhole camera aimed at `target` from `origin`.

    Build it with `Camera.looking_at(...)` (orbit angles) or directly with an origin.
    `origin=None` means "fit": the pipeline places the camera along `direction` at the
    distance where every object fits in the frame with `margin` to spare.
    """

    target: tuple = (0.0, 0.0, 0.0)
    origin: tuple | None = None
    direction: tuple = (1.0, 0.0, 0.0)  # from target towards the camera, used when fitting
    up: tuple = (0.0, 0.0, 1.0)
    fov: float = 30.0
    margin: float = 1.1
    frame: tuple | None = None  # points to fit instead of the stage's own (one view for all steps)

    @staticmethod
    def looking_at(
        target=0.0,
        azimuth: float = 35.0,
        elevation: float = 25.0,
        distance: float | None = None,
        fov: float = 30.0,
        margin: float = 1.1,
        frame=None,
    ) -> Camera:
        """Orbit camera: azimuth from +x towards +y and elevation above the xy plane, in degrees.

        distance=None fits the subject: the stage's vertices and label anchors, or, when
        `frame` ((n, 3) points) is given, those points -- pass the union of every step's
        points so that all steps of a figure share one view.  Straight down (|elevation|
        near 90) keeps +y up in the image for azimuth -90.
        """
        t = as_vec3(target, "camera target", allow_scalar=True)
        az, el = np.radians(azimuth), np.radians(elevation)
        d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        up = np.array([0.0, 0.0, 1.0])
        if abs(d[2]) > 0.999:
            up = np.array([-np.cos(az), -np.sin(az), 0.0])
        if not 1.0 <= fov <= 150.0:
            raise ValueError(f"fov must be in [1, 150] degrees, got {fov}")
        origin = None if distance is None else tuple(t + float(distance) * d)
        if frame is not None:
            pts = np.atleast_2d(np.asarray(frame, dtype=np.float64))
            if pts.ndim != 2 or pts.shape[1] != 3 or not np.all(np.isfinite(pts)):
                raise ValueError(f"camera frame must be finite (n, 3) points, got shape {pts.shape}")
            frame = tuple(map(tuple, _hull_points(pts)))
        return Camera(tuple(t), origin, tuple(d), tuple(up), float(fov), float(margin), frame)

    def fitted(self, points, aspect: float, top: float = 0.13, bottom: float = 0.11) -> Camera:
        """The camera with an origin: unchanged if it has one, else placed to fit `points`.

        points: (n, 3) world points that must be in view (the objects' vertices).  The
        camera keeps its direction, slides its target sideways so the subject is centred
        in the free part of the frame (the top and bottom bands, as fractions of the
        height, are kept for the title and caption), and backs off until every point
        projects inside, with `margin` to spare.
        """
        if self.origin is not None:
            return self
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        d = np.asarray(self.direction, dtype=np.float64)
        d = d / np.linalg.norm(d)
        fwd = -d
        right, up = _basis(fwd, np.asarray(self.up, dtype=np.float64))
        tx = np.tan(np.radians(self.fov) / 2) / self.margin
        ty_full = np.tan(np.radians(self.fov) / 2) / aspect
        free = 1.0 - top - bottom
        ty = ty_full * free / self.margin
        shift_y = ty_full * (bottom - top)  # centre of the free band, in tan units (up is +)
        target = np.asarray(self.target, dtype=np.float64)
        dist = 1.0
        for _ in range(4):  # fit the distance, then centre the subject; repeat until settled
            rel = pts - target
            x, y, z = rel @ right, rel @ up, rel @ fwd
            dist = max(np.max(np.abs(x) / tx - z), np.max(np.abs(y) / ty - z), 1e-3)
            u, v = x / (z + dist), y / (z + dist)
            target = target + dist * ((u.max() + u.min()) / 2 * right + (v.max() + v.min()) / 2 * up)
        dist = max(dist, float(np.max(np.linalg.norm(pts - target, axis=1))) * 1.02)
        # Slide the camera so the subject sits in the middle of the free band.
        target = target - shift_y * dist * up
        return replace(self, target=tuple(target), origin=tuple(target + dist * d))

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, up, forward) unit vectors of a placed camera."""
        if self.origin is None:
            raise ValueError("camera has no origin yet; call fitted() first")
        fwd = np.asarray(self.target, float) - np.asarray(self.origin, float)
        norm = np.linalg.norm(fwd)
        if norm < 1e-12:
            raise ValueError("camera origin equals its target")
        fwd = fwd / norm
        right, up = _basis(fwd, np.asarray(self.up, dtype=np.float64))
        return right, up, fwd

    def project(self, points, width: int, height: int) -> np.ndarray:
        """(n, 3) world points -> (n, 3) pixel (u, v, depth); depth <= 0 means behind the camera."""
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        right, up, fwd = self.basis()
        rel = p - np.asarray(self.origin, float)
        z = rel @ fwd
        f = (width / 2) / np.tan(np.radians(self.fov) / 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = width / 2 + f * (rel @ right) / z
            v = height / 2 - f * (rel @ up) / z
        return np.stack([u, v, z], axis=-1)


def _basis(fwd: np.ndarray, up_hint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    right = np.cross(fwd, up_hint)
    n = np.linalg.norm(right)
    if n < 1e-9:
        raise ValueError("camera up vector is parallel to the viewing direction")
    right /= n
    return right, np.cross(right, fwd)


@dataclass(frozen=True)
class Label:
    """Text anchored at a 3D point, drawn crisply on the image after rendering.

    text:   plain text or matplotlib mathtext such as r"$\\hat{\\mathbf{T}}$".
    at:     3D anchor point (world units).
    colour: a palette text name ("T", "N", "B", "axis", "angle", "north", ...: `palette.TEXT`)
            or an sRGB '#rrggbb'; stored as '#rrggbb'.
    size:   relative size; 1.0 is the deck's label size at any resolution.
    offset: (dx, dy) shift in units of the label size (x right, y up).
    """

    text: str
    at: tuple = (0.0, 0.0, 0.0)
    colour: str = "ink"
    size: float = 1.0
    offset: tuple = (0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "at", tuple(as_vec3(self.at, f"label {self.text!r} position", allow_scalar=True)))
        if not self.text:
            raise ValueError("a label needs text")
        object.__setattr__(self, "colour", text_colour(self.colour))
        if self.size <= 0:
            raise ValueError(f"label {self.text!r}: size must be positive")


@dataclass(frozen=True)
class Stage:
    """One image: what a scene function returns.

    objects: Shapes (nested lists allowed); labels: Labels; camera: Camera.
    caption: one line under the image for this step (e.g. "θ = 120°").
    floor:   draw the studio floor under the objects.
    moving_camera: this step's view is meant to differ from the figure's other steps
             (a camera flight); ``pipeline.lint``'s steady-camera rule then leaves the
             step out.  Changes no pixel and no cache key.
    studio_bounds: the (lo, hi) box the renderer places the key light and the floor from
             (docs/design.md §5); None: the objects' bounds.  An animation gives every frame
             one box (`steady_studio_bounds`) so the studio does not follow the moving subject.
    """

    objects: list = field(default_factory=list)
    labels: list = field(default_factory=list)
    camera: Camera = field(default_factory=Camera.looking_at)
    caption: str = ""
    floor: bool = True
    moving_camera: bool = False
    studio_bounds: tuple | None = None

    def __post_init__(self):
        shapes = flatten(self.objects)
        if not shapes:
            raise ValueError("a stage needs at least one object")
        object.__setattr__(self, "objects", shapes)
        labels = list(self.labels)
        for lab in labels:
            if not isinstance(lab, Label):
                raise TypeError(f"stage labels must be Label objects, got {type(lab).__name__}")
        object.__setattr__(self, "labels", labels)
        if not isinstance(self.camera, Camera):
            raise TypeError(f"stage camera must be a Camera, got {type(self.camera).__name__}")
        if self.studio_bounds is not None:
            box = np.asarray(self.studio_bounds, dtype=np.float64)
            if box.shape != (2, 3):
                raise ValueError(f"studio_bounds must be a (lo, hi) pair of 3-vectors, shape (2, 3); "
                                 f"got shape {box.shape}")
            if not np.all(np.isfinite(box)):
                raise ValueError(f"studio_bounds must be finite, got {box.tolist()}")
            if np.any(box[0] > box[1]):
                raise ValueError(f"studio_bounds needs lo <= hi on every axis, got lo {box[0]} and hi {box[1]}")
            object.__setattr__(self, "studio_bounds", (box[0].copy(), box[1].copy()))

    @property
    def shapes(self) -> list[Shape]:
        return self.objects

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds (lo, hi) of every object."""
        lo = np.min([s.mesh.bounds[0] for s in self.objects], axis=0)
        hi = np.max([s.mesh.bounds[1] for s in self.objects], axis=0)
        return lo, hi

    def studio_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The (lo, hi) box the studio is placed from: `studio_bounds`, else `bounds()`."""
        return self.studio_bounds if self.studio_bounds is not None else self.bounds()

    def fit_points(self, limit: int = 20000) -> np.ndarray:
        """(n, 3) points the camera must keep in view: vertices (subsampled) and label anchors."""
        pts = np.concatenate([np.asarray(s.mesh.vertices) for s in self.objects])
        pts = pts[:: max(1, len(pts) // limit)]
        if self.labels:
            pts = np.concatenate([pts, np.array([lab.at for lab in self.labels])])
        return pts

    def placed_camera(self, aspect: float) -> Camera:
        pts = self.fit_points() if self.camera.frame is None else np.asarray(self.camera.frame)
        return self.camera.fitted(pts, aspect)


def steady_studio_bounds(stage_at, samples: int = 9, margin: float = 0.08) -> tuple[np.ndarray, np.ndarray]:
    """One studio box for every frame of an animation: the box holding the objects of `stage_at(t)` at
    `samples` values of t in [0, 1], grown by `margin` of its diagonal on every side.

    Pass it as ``Stage(..., studio_bounds=box)`` in every frame, so the key light and the floor
    (placed from the box, docs/design.md §5) stay put while the subject moves: no flicker over the
    still regions, and the same values in every frame's kernels.

    Parameters
    ----------
    stage_at : callable
        t -> Stage, the animation's frame at parameter t.
    samples : int
        How many values of t (evenly spread, both ends included) to take the box over; at least 2.
    margin : float
        Growth on every side, as a fraction of the box's diagonal; >= 0.

    Returns
    -------
    (lo, hi) : tuple of (3,) arrays

    Examples
    --------
    >>> from pipeline.geometry import sphere
    >>> box = steady_studio_bounds(lambda t: Stage([sphere((t, 0, 0), 0.5)]), samples=3, margin=0.0)
    >>> [float(x) for x in box[1]]
    [1.5, 0.5, 0.5]
    """
    if int(samples) < 2:
        raise ValueError(f"samples must be at least 2, got {samples}")
    if not (np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin must be finite and >= 0, got {margin}")
    boxes = [stage_at(float(t)).bounds() for t in np.linspace(0.0, 1.0, int(samples))]
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    pad = margin * float(np.linalg.norm(hi - lo))
    return lo - pad, hi + pad
