"""Render a Stage: beauty pass (plain `path`), guide pass (AOV-only), OIDN denoise on the CPU.

docs/design.md §5: wrapping `path` in `aov` costs ~2.4x in Mitsuba 3.9.1, so the beauty image is a plain
`path` render and albedo / normal / depth come from an AOV-only integrator at a few spp.
Determinism: fixed seed, box filter, power-of-two spp (multijitter) and a fixed Dr.Jit thread
count (variant.select_variant) give identical pixels run to run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from pipeline.presets import DENOISE_QUALITIES, Preset, get_preset
from pipeline.render.scene import build_scene, load_integrators
from pipeline.render.variant import select_variant
from pipeline.stage import Camera, Stage


@dataclass
class RenderResult:
    """color: (H, W, 3) float32 linear, denoised (== raw_color when the preset does not denoise);
    raw_color: the noisy path-traced image; albedo (H, W, 3); normal (H, W, 3) world-space shading
    normals (zero where nothing was hit); depth (H, W, 1) distance along the ray (0 = background);
    alpha: None (the studio background is opaque); camera: the placed Camera;
    timings: seconds for 'convert', 'load', 'render', 'aov', 'denoise' (and 'total')."""

    color: np.ndarray
    raw_color: np.ndarray
    albedo: np.ndarray
    normal: np.ndarray
    depth: np.ndarray
    camera: Camera
    preset: Preset
    seed: int
    variant: str
    alpha: np.ndarray | None = None
    timings: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int]:
        return self.color.shape[:2]


def denoise(color: np.ndarray, albedo: np.ndarray | None = None, normal: np.ndarray | None = None,
            quality: str = "high") -> np.ndarray:
    """Intel Open Image Denoise (pyoidn, CPU), HDR mode, albedo+normal guided, at OIDN's `quality`."""
    import pyoidn

    c = np.ascontiguousarray(np.maximum(color, 0.0), dtype=np.float32)
    a = None if albedo is None else np.ascontiguousarray(np.clip(albedo, 0.0, 1.0), dtype=np.float32)
    n = None if normal is None else np.ascontiguousarray(np.clip(normal, -1.0, 1.0), dtype=np.float32)
    out = pyoidn.denoise(c, a, n, hdr=True, quality=quality)
    return np.maximum(np.asarray(out, dtype=np.float32), 0.0)


def _guides(aov: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split the AOV tensor (albedo RGB, normal XYZ, depth) and return denoiser guides.

    Returns (albedo, normal, depth) as stored in the result.  The OIDN-specific fixes are
    applied by `_oidn_guides`.
    """
    albedo = np.ascontiguousarray(aov[..., 0:3], dtype=np.float32)
    normal = np.ascontiguousarray(aov[..., 3:6], dtype=np.float32)
    depth = np.ascontiguousarray(aov[..., 6:7], dtype=np.float32)
    return albedo, normal, depth


def _oidn_guides(albedo: np.ndarray, normal: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Guides as OIDN wants them.

    * Mitsuba reports albedo 0 for smooth dielectrics (glass); OIDN wants ~1 for perfect
      specular surfaces ("keep the refracted detail"): hit pixels with a black albedo get 1.
    * Background pixels (no hit) get the guides of the far studio floor (albedo 1, normal +z):
      the floor fades into the backdrop in colour, and matching guides let OIDN fade it too
      instead of keeping noise along the horizon as if it were an edge.
    """
    albedo = albedo.copy()
    normal = normal.copy()
    hit = depth[..., 0] > 0
    specular = hit & (np.max(albedo, axis=-1) < 1e-4)
    albedo[specular] = 1.0
    albedo[~hit] = 1.0
    normal[~hit] = (0.0, 0.0, 1.0)
    return albedo, normal


def render_stage(stage: Stage, preset: Preset | str = "ci", seed: int = 0, *,
                 denoise_quality: str = "high") -> RenderResult:
    """Render a Stage at a preset: denoised colour plus raw colour and guide layers.

    denoise_quality: OIDN's filter quality ("high" for stills; animation frames pass their preset's
    `frame_denoise`)."""
    import mitsuba as mi

    preset = get_preset(preset)
    if denoise_quality not in DENOISE_QUALITIES:
        raise ValueError(f"denoise_quality must be one of {', '.join(DENOISE_QUALITIES)}, got {denoise_quality!r}")
    if not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**31:
        raise ValueError(f"seed must be an integer in [0, 2**31), got {seed!r}")
    variant = select_variant()
    t_start = time.perf_counter()
    timings: dict = {}
    scene, camera = build_scene(stage, preset, timings)
    beauty, aov = load_integrators(preset, stage)

    t0 = time.perf_counter()
    raw = mi.render(scene, integrator=beauty, seed=int(seed), spp=int(preset.spp))
    raw = np.array(raw, dtype=np.float32)
    t1 = time.perf_counter()
    # The guide pass uses a seed stream of its own (it does not matter for determinism).
    guides = mi.render(scene, integrator=aov, seed=int(seed) + 0x5EED, spp=int(preset.aov_spp))
    guides = np.array(guides, dtype=np.float32)
    t2 = time.perf_counter()
    albedo, normal, depth = _guides(guides)
    raw = np.nan_to_num(raw[..., :3], nan=0.0, posinf=0.0, neginf=0.0)
    if preset.denoise:
        color = denoise(raw, *_oidn_guides(albedo, normal, depth), quality=denoise_quality)
    else:
        color = raw.copy()
    t3 = time.perf_counter()
    timings.update(render=t1 - t0, aov=t2 - t1, denoise=t3 - t2)
    timings["total"] = time.perf_counter() - t_start
    return RenderResult(color=color, raw_color=raw, albedo=albedo, normal=normal, depth=depth,
                        camera=camera, preset=preset, seed=int(seed), variant=variant, timings=timings)

