"""Stage -> Mitsuba scene: the ONE place Mitsuba scene dicts are built.

Meshes go straight from trimesh arrays into `mi.Mesh` (docs/design.md §5; no temporary files).

The studio (one look for the whole deck), all placed relative to the camera and the scene's
bounding sphere (centre c, radius r) so every figure is lit alike at any scale:

* key: a large square soft box (side 1.6 r at 5 r from c), up 50 degrees, in front-left of the
  subject as seen by the camera, aimed at c.  Its irradiance at c is KEY_IRRADIANCE times the
  environment's, so soft, readable shadows fall back-right.  If it would show in the frame it
  is moved away and grown in proportion (same solid angle, same light on the subject).  It hides
  nothing: a null BSDF lets rays through to the sky behind it (docs/design.md §5).
* environment: a uniform, light-grey `constant` emitter: the visible background and a soft
  fill from every direction (the "white cyclorama" look).
* floor (stage.floor): a matte disc just under the scene's lowest point, 60 r wide.  Its
  per-vertex albedo is computed from the key's analytic irradiance so that, where nothing
  shadows it, the floor's radiance equals the background's: it fades seamlessly into the
  backdrop and only the soft contact and key shadows show (a physically rendered "shadow
  catcher").
* camera: pinhole `perspective`, fov_axis "x", from `stage.placed_camera(W/H)`; box filter;
  multijitter sampler (spp a count it keeps: presets.Preset; stock presets use powers of two).
* environment: a constant sky, reached by BSDF sampling only (ENV_SAMPLING_WEIGHT).
"""

from __future__ import annotations

import re

import numpy as np

from pipeline.geometry.shape import Shape
from pipeline.presets import Preset, get_preset
from pipeline.render.materials import VERTEX_COLOR, bsdf_dict, is_masked
from pipeline.render.variant import select_variant
from pipeline.stage import Camera, Stage

# Bump when the studio changes the pixels, so caches keyed on it re-render.
STUDIO_VERSION = 1

ENV_RADIANCE = 0.85  # linear grey of the background (sRGB ~0.93)
KEY_IRRADIANCE = 2.0  # at the subject, in units of the environment's irradiance pi * ENV_RADIANCE
KEY_DISTANCE = 5.0  # in units of the scene radius
KEY_SIZE = 1.6  # side of the square soft box, in scene radii
KEY_ELEVATION = 50.0  # degrees above the horizon
KEY_SIDE = 0.75  # share of "left" versus "towards the camera" in the key's heading
FLOOR_GAP = 0.01  # floor below the lowest point, in scene radii
FLOOR_RADIUS = 60.0  # in scene radii
FLOOR_MIN_ALBEDO = 0.3
# Light sampling picks the environment with this weight (the key's is 1).  0: the constant sky is
# reached by BSDF sampling only.  Its light samples are uniform on the whole sphere, so half of
# them point under the floor, and on the diffuse floor (most of every picture) a cosine-weighted
# BSDF sample of a constant sky has almost no variance: per-pixel variance halves on
# frame_evolution_motion and FLIP at 16 spp drops by 8-16% (README, Time to a clean slide).
ENV_SAMPLING_WEIGHT = 0.0


def _aov_spec() -> str:
    return "albedo:albedo,nn:sh_normal,dd:depth"


def sampler_dict(spp: int) -> dict:
    """Stratified `multijitter` (docs/design.md §5: best with OIDN).  It stratifies on an a x b grid,
    a = floor(sqrt(spp)), and rounds other counts up (32 -> 35): presets.Preset refuses those."""
    return {"type": "multijitter", "sample_count": int(spp)}


def path_integrator(preset: Preset, stage: Stage | None = None) -> dict:
    """Plain `path`; `seethrough` (pipeline/render/integrator.py) when the stage has see-through
    (mask) surfaces.

    Mitsuba's `path` treats masks as opaque for shadow rays (a shell casts a black, noisy
    shadow and its inside gets no direct key light).  `volpath` evaluates their null transmission
    but costs 1.6-2.2x `path` on the shell figures; `seethrough` gives the same light transport
    (tests/render/test_integrator.py) at ~1.7x less than `volpath`.
    """
    masked = stage is not None and any(is_masked(s.look) for s in stage.shapes)
    if masked:
        return {"type": "seethrough", "max_depth": int(preset.max_depth)}
    return {"type": "path", "max_depth": int(preset.max_depth), "hide_emitters": False}


def aov_integrator() -> dict:
    """Albedo (3), shading normal (3), depth (1): the only channels of the guide pass."""
    return {"type": "aov", "aovs": _aov_spec()}


def load_integrators(preset: Preset, stage: Stage | None = None):
    """(beauty, aov) integrator objects for `mi.render(..., integrator=...)`."""
    import mitsuba as mi

    from pipeline.render.integrator import register

    register()
    return mi.load_dict(path_integrator(preset, stage)), mi.load_dict(aov_integrator())


# --------------------------------------------------------------------------- meshes


def _flat(values, dtype) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(values, dtype=dtype)).ravel()


def _unit_normals(normals: np.ndarray, name: str) -> np.ndarray:
    n = np.asarray(normals, dtype=np.float64)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    bad = ~np.isfinite(length[:, 0]) | (length[:, 0] < 1e-12)
    if np.all(bad):
        raise ValueError(f"shape {name!r}: vertex normals are all zero or not finite")
    n = np.where(bad[:, None], np.array([0.0, 0.0, 1.0]), n / np.where(bad[:, None], 1.0, length))
    return n


def mesh_from_arrays(name: str, vertices, faces, normals, bsdf: dict, colours=None):
    """An in-memory `mi.Mesh` with positions, faces and vertex normals set in one update()."""
    import mitsuba as mi

    v = _flat(vertices, np.float32)
    f = _flat(faces, np.uint32)
    n = _flat(_unit_normals(normals, name), np.float32)
    nv, nf = v.size // 3, f.size // 3
    if nv == 0 or nf == 0:
        raise ValueError(f"shape {name!r} has an empty mesh")
    if f.max() >= nv:
        raise ValueError(f"shape {name!r}: a face index ({int(f.max())}) is out of range for {nv} vertices")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"shape {name!r}: vertex positions are not finite")
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf)
    mesh = mi.Mesh(name, nv, nf, props=props, has_vertex_normals=True)
    params = mi.traverse(mesh)
    fl, ui = type(params["vertex_positions"]), type(params["faces"])
    params["vertex_positions"] = fl(v)
    params["faces"] = ui(f)
    params["vertex_normals"] = fl(n)
    if colours is not None:
        c = _flat(np.clip(np.asarray(colours, dtype=np.float64), 0.0, 1.0), np.float32)
        mesh.add_attribute(VERTEX_COLOR, 3, fl(c))
    params.update()
    return mesh


def shape_to_mesh(shape: Shape, name: str):
    """Shape -> mi.Mesh with its BSDF (per-vertex colours through a `mesh_attribute`)."""
    bsdf = bsdf_dict(shape.look, vertex_colours=shape.colours is not None)
    try:
        return mesh_from_arrays(name, shape.mesh.vertices, shape.mesh.faces, shape.vertex_normals(),
                                bsdf, shape.colours)
    except ValueError as exc:
        raise ValueError(f"{exc} (stage object {name})") from None


# --------------------------------------------------------------------------- studio


def _bounds_sphere(stage: Stage) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
    lo, hi = (np.asarray(b, dtype=np.float64) for b in stage.studio_box())
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("stage bounds are not finite (a mesh has NaN/inf vertices)")
    c = (lo + hi) / 2
    r = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
    return c, r, lo, hi


def _horizontal(v: np.ndarray) -> np.ndarray:
    h = np.array([v[0], v[1], 0.0])
    n = np.linalg.norm(h)
    return h / n if n > 1e-9 else h


def key_light(camera: Camera, c: np.ndarray, r: float, width: int | None = None, height: int | None = None) -> dict:
    """Key soft box: position, size, aim and radiance, from the camera's view of the subject."""
    right, up, fwd = camera.basis()
    left = -_horizontal(right)
    front = -_horizontal(_horizontal(fwd) + _horizontal(up))  # towards the camera / the image bottom
    if np.linalg.norm(front) < 1e-9:
        front = -_horizontal(up)
    heading = KEY_SIDE * left + (1 - KEY_SIDE) * front
    if np.linalg.norm(heading) < 1e-9:
        heading = np.array([-1.0, -1.0, 0.0])
    heading = heading / np.linalg.norm(heading)
    el = np.radians(KEY_ELEVATION)
    direction = np.cos(el) * heading + np.array([0.0, 0.0, np.sin(el)])
    # Exact irradiance of a square of half-size a at distance 1 on its axis (unit radiance):
    # E = 4 * a / sqrt(1 + a^2) * atan(a / sqrt(1 + a^2)).
    half = KEY_SIZE / 2 / KEY_DISTANCE
    e_unit = 4 * half / np.sqrt(1 + half**2) * np.arctan(half / np.sqrt(1 + half**2))
    radiance = KEY_IRRADIANCE * np.pi * ENV_RADIANCE / e_unit
    # Keep the box out of the frame: move it away along `direction` while growing it, which
    # keeps its solid angle (so the subject's light and shadows) unchanged.  It heads towards
    # the camera side, so far enough it passes behind the camera.
    scale = 1.0
    for _ in range(12):
        key = {"position": c + KEY_DISTANCE * r * scale * direction, "target": c,
               "side": KEY_SIZE * r * scale, "radiance": float(radiance)}
        if width is None or not _in_frame(camera, key, width, height):
            break
        scale *= 1.6
    return key


def _key_corners(key: dict) -> np.ndarray:
    pos, target, side = key["position"], key["target"], key["side"]
    axis = (target - pos) / np.linalg.norm(target - pos)
    a = np.cross(axis, [0.0, 0.0, 1.0])
    if np.linalg.norm(a) < 1e-9:
        a = np.cross(axis, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(axis, a)
    t = np.linspace(-0.5, 0.5, 5)
    return np.array([pos + side * (x * a + y * b) for x in t for y in t])


def _in_frame(camera: Camera, key: dict, width: int, height: int, pad: float = 0.05) -> bool:
    """Whether any part of the key soft box would show in the image (with a margin)."""
    uvz = camera.project(_key_corners(key), width, height)
    u, v, z = uvz[:, 0], uvz[:, 1], uvz[:, 2]
    ok = z > 0
    inside = (u > -pad * width) & (u < (1 + pad) * width) & (v > -pad * height) & (v < (1 + pad) * height)
    return bool(np.any(ok & inside))


def _key_irradiance(points: np.ndarray, normal: np.ndarray, key: dict, n: int = 8) -> np.ndarray:
    """Irradiance at `points` (facing `normal`) from the key soft box, by an n x n quadrature."""
    pos, target, side, radiance = key["position"], key["target"], key["side"], key["radiance"]
    axis = (target - pos) / np.linalg.norm(target - pos)  # emission direction (box normal)
    a = np.cross(axis, [0.0, 0.0, 1.0])
    if np.linalg.norm(a) < 1e-9:
        a = np.cross(axis, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(axis, a)
    t = (np.arange(n) + 0.5) / n - 0.5
    grid = pos + side * (t[:, None, None] * a + t[None, :, None] * b)
    samples = grid.reshape(-1, 3)
    d = samples[None, :, :] - points[:, None, :]  # point -> light sample
    dist2 = np.sum(d * d, axis=-1)
    dirs = d / np.sqrt(dist2)[..., None]
    cos_p = np.clip(dirs @ normal, 0.0, None)
    cos_l = np.clip(-(dirs @ axis), 0.0, None)
    da = side * side / (n * n)
    return radiance * np.sum(cos_p * cos_l / dist2, axis=1) * da


_FLOORS: dict = {}  # floor_arrays by its arguments: every frame of an animation has the same studio


def floor_arrays(c: np.ndarray, r: float, z: float, key: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The studio floor as plain arrays: vertices (n, 3), faces (m, 3) and a per-vertex albedo (n,).

    A disc at height z around c, out to FLOOR_RADIUS scene radii, whose albedo makes its unshadowed
    radiance equal the background's (so it fades into the backdrop and only shadows show).  The
    arrays are read-only and shared between calls with the same arguments (an animation's frames
    share one studio box: 0.08 s a draft frame saved).
    """
    memo = (*np.asarray(c, float).tolist(), float(r), float(z), *np.asarray(key["position"], float).tolist(),
            *np.asarray(key["target"], float).tolist(), float(key["side"]), float(key["radiance"]))
    if memo not in _FLOORS:
        if len(_FLOORS) >= 8:
            _FLOORS.pop(next(iter(_FLOORS)))
        arrays = _floor_arrays(c, r, z, key)
        for a in arrays:
            a.flags.writeable = False
        _FLOORS[memo] = arrays
    return _FLOORS[memo]


def _floor_arrays(c: np.ndarray, r: float, z: float, key: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    inner = np.linspace(0.0, 4.0 * r, 41)
    outer = np.geomspace(4.0 * r, FLOOR_RADIUS * r, 31)[1:]
    radii = np.concatenate([inner, outer])
    seg = 128
    phi = np.linspace(0.0, 2 * np.pi, seg, endpoint=False)
    ring = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    pts = [np.array([[c[0], c[1], z]])]
    for rad in radii[1:]:
        xy = c[:2] + rad * ring
        pts.append(np.column_stack([xy, np.full(seg, z)]))
    vertices = np.concatenate(pts)
    k = np.arange(seg)
    k1 = (k + 1) % seg
    fan = np.stack([np.zeros(seg, dtype=np.int64), 1 + k, 1 + k1], axis=-1)
    base0 = 1 + seg * np.arange(len(radii) - 2)[:, None]
    base1 = base0 + seg
    quads_a = np.stack([base0 + k, base1 + k, base1 + k1], axis=-1).reshape(-1, 3)
    quads_b = np.stack([base0 + k, base1 + k1, base0 + k1], axis=-1).reshape(-1, 3)
    faces = np.concatenate([fan, quads_a, quads_b])
    e_key = _key_irradiance(vertices, np.array([0.0, 0.0, 1.0]), key)
    # Unshadowed floor radiance = albedo * (L_env + E_key / pi); make it equal L_env.
    albedo = np.clip(ENV_RADIANCE / (ENV_RADIANCE + e_key / np.pi), FLOOR_MIN_ALBEDO, 1.0)
    return vertices, faces, albedo


def studio_layout(stage: Stage, camera: Camera, width: int, height: int) -> dict:
    """The studio around a stage as plain numbers and arrays, renderer-neutral (docs/design.md §5).

    Returns a dict: ``centre`` (3,) and ``radius`` of the stage's studio box (`Stage.studio_box`);
    ``key``, the square soft box (``position``, ``target``, ``side``, ``radiance``: see `key_light`);
    ``env_radiance``, the constant grey environment; ``floor``, None or ``(vertices, faces, albedo)``
    (`floor_arrays`).  `studio_dict` turns it into Mitsuba's dict; other renderers (the Cycles peer
    bench, exports) read it as it is.
    """
    c, r, lo, hi = _bounds_sphere(stage)
    key = key_light(camera, c, r, width, height)
    floor = floor_arrays(c, r, float(lo[2]) - FLOOR_GAP * r, key) if stage.floor else None
    return {"centre": c, "radius": r, "key": key, "env_radiance": ENV_RADIANCE, "floor": floor}


def studio_dict(stage: Stage, camera: Camera, preset: Preset) -> dict:
    """Sensor, lights and floor (everything but the stage's own shapes)."""
    import mitsuba as mi

    studio = studio_layout(stage, camera, preset.width, preset.height)
    c, r, key = studio["centre"], studio["radius"], studio["key"]
    T = mi.ScalarTransform4f
    origin = np.asarray(camera.origin, dtype=np.float64)
    dist = float(np.linalg.norm(origin - c)) + r
    out = {
        "sensor": {
            "type": "perspective",
            "fov": float(camera.fov),
            "fov_axis": "x",
            "near_clip": max(1e-4, 1e-3 * dist),
            "far_clip": 10.0 * (dist + FLOOR_RADIUS * r),
            "to_world": T().look_at(origin=origin.tolist(), target=list(map(float, camera.target)),
                                    up=list(map(float, camera.up))),
            "film": {"type": "hdrfilm", "width": int(preset.width), "height": int(preset.height),
                     "rfilter": {"type": "box"}, "pixel_format": "rgb", "component_format": "float32"},
            "sampler": sampler_dict(preset.spp),
        },
        "environment": {"type": "constant", "radiance": {"type": "rgb", "value": [ENV_RADIANCE] * 3},
                        "sampling_weight": ENV_SAMPLING_WEIGHT},
        "key": {
            "type": "rectangle",
            "to_world": T().look_at(origin=key["position"].tolist(), target=key["target"].tolist(),
                                    up=[0.0, 0.0, 1.0]) @ T().scale([key["side"] / 2, key["side"] / 2, 1.0]),
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [key["radiance"]] * 3}},
            # The soft box lights the set but is not part of it: rays pass through (null BSDF) and see
            # the sky behind it.  As an opaque board its grey back hid up to 4% of the sky from the floor
            # near it, and that hit-or-miss was most of the open floor's noise (README, Where the samples go).
            "bsdf": {"type": "null"},
        },
    }
    if studio["floor"] is not None:
        vertices, faces, albedo = studio["floor"]
        bsdf = {"type": "diffuse", "reflectance": {"type": "mesh_attribute", "name": VERTEX_COLOR}}
        out["floor"] = mesh_from_arrays("studio_floor", vertices, faces, np.tile([0.0, 0.0, 1.0], (len(vertices), 1)),
                                        bsdf, np.repeat(albedo[:, None], 3, axis=1))
    return out


def build_scene(stage: Stage, preset: Preset | str, timings: dict | None = None):
    """(mi.Scene, placed Camera) for a Stage at a preset; `timings` gets 'convert' and 'load' seconds."""
    import time

    if not isinstance(stage, Stage):
        raise TypeError(f"build_scene needs a Stage, got {type(stage).__name__}")
    preset = get_preset(preset)
    select_variant()
    import mitsuba as mi

    t0 = time.perf_counter()
    camera = stage.placed_camera(preset.width / preset.height)
    scene: dict = {"type": "scene"}
    for i, shape in enumerate(stage.shapes):
        label = f"obj{i:03d}" + (f"_{re.sub(r'[^A-Za-z0-9_]', '_', shape.name)}" if shape.name else "")
        scene[label] = shape_to_mesh(shape, label)
    scene.update(studio_dict(stage, camera, preset))
    t1 = time.perf_counter()
    loaded = mi.load_dict(scene)
    t2 = time.perf_counter()
    if timings is not None:
        timings["convert"] = t1 - t0
        timings["load"] = t2 - t1
    return loaded, camera
