"""Files: a multi-layer EXR of a RenderResult, sRGB PNGs.  Every write is atomic.

EXR channels (ZIP): R G B (denoised colour, linear, float32), albedo.R/G/B and normal.X/Y/Z
(half floats: denoiser guides), depth.Z (float32), and raw.R/G/B (the noisy colour) when
include_raw=True.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pipeline.files import atomic_path
from pipeline.palette import linear_to_srgb

_LAYERS = {  # result attribute -> EXR channel names
    "color": ("R", "G", "B"),
    "albedo": ("albedo.R", "albedo.G", "albedo.B"),
    "normal": ("normal.X", "normal.Y", "normal.Z"),
    "depth": ("depth.Z",),
    "raw_color": ("raw.R", "raw.G", "raw.B"),
}

# The denoiser's guides need no more than half precision (and halve the file); colour and depth stay float.
HALF_LAYERS = ("albedo", "normal")
TONEMAP_KNEE = 0.9  # linear value where the soft shoulder starts (the studio background sits below it)
WHITEN_START = 1.6  # brightest channel above which colours blend towards white (highlights)
WHITEN_SPAN = 1.5
PNG_LEVEL = 3  # zlib level: 2x faster than the default 6 for ~20% larger slides
EXR_THREADS = max(1, os.cpu_count() or 1)


def _image(arr, channels: int, what: str) -> np.ndarray:
    a = np.asarray(arr, dtype=np.float32)
    if a.ndim == 2 and channels == 1:
        a = a[..., None]
    if a.ndim != 3 or a.shape[2] != channels:
        raise ValueError(f"{what} must have shape (H, W, {channels}), got {a.shape}")
    return a


def write_exr(path: str | os.PathLike, result, include_raw: bool = False, metadata: dict | None = None) -> Path:
    """Write colour, albedo, normal, depth (and optionally raw colour) as one multi-layer EXR.

    `result` is a RenderResult or any object/dict with those arrays.  `metadata`: extra
    string header attributes (e.g. preset, variant).  Returns the path.
    """
    import OpenEXR

    get = (lambda k: result.get(k)) if isinstance(result, dict) else (lambda k: getattr(result, k, None))
    channels: dict[str, np.ndarray] = {}
    shape = None
    for layer, names in _LAYERS.items():
        if layer == "raw_color" and not include_raw:
            continue
        arr = get(layer)
        if arr is None:
            if layer == "color":
                raise ValueError("write_exr needs at least a colour image")
            continue
        a = _image(arr, len(names), layer)
        if shape is None:
            shape = a.shape[:2]
        elif a.shape[:2] != shape:
            raise ValueError(f"{layer} is {a.shape[:2]}, but colour is {shape}")
        dtype = np.float16 if layer in HALF_LAYERS else np.float32
        for i, name in enumerate(names):
            channels[name] = np.ascontiguousarray(a[..., i], dtype=dtype)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    for k, v in (metadata or {}).items():
        header[str(k)] = str(v)
    path = Path(path)
    if OpenEXR.global_thread_count() < EXR_THREADS:
        OpenEXR.set_global_thread_count(EXR_THREADS)  # ZIP compression in parallel: ~2x faster
    with atomic_path(path, ".exr") as tmp:
        with OpenEXR.File(header, channels, num_threads=EXR_THREADS) as f:
            f.write(tmp)
    return path


def read_exr(path: str | os.PathLike) -> dict:
    """Read a write_exr file back: {'color', 'albedo', 'normal', 'depth', ['raw_color']} arrays
    (float32, (H, W, C)); also 'channels' (every channel by name) and 'header' (string attributes)."""
    import OpenEXR

    with OpenEXR.File(str(path), separate_channels=True) as f:
        part = f.parts[0]
        raw = {name: np.asarray(ch.pixels, dtype=np.float32) for name, ch in part.channels.items()}
        header = {k: v for k, v in part.header.items() if isinstance(v, str)}
    out: dict = {"channels": raw, "header": header}
    for layer, names in _LAYERS.items():
        if all(n in raw for n in names):
            out[layer] = np.stack([raw[n] for n in names], axis=-1)
    return out


def _soft_clip(x: np.ndarray, knee: float = TONEMAP_KNEE) -> np.ndarray:
    """Identity below the knee, then an exponential shoulder approaching 1 (C1-continuous)."""
    span = 1.0 - knee
    over = np.maximum(x - knee, 0.0)
    return np.where(x <= knee, x, knee + span * (1.0 - np.exp(-over / span)))


def tonemap(color: np.ndarray, knee: float = TONEMAP_KNEE) -> np.ndarray:
    """Hue-preserving soft clip into [0, 1] (float32).

    The brightest channel goes through the shoulder and the other channels are scaled with it,
    so a brightly lit red tube stays the palette's red instead of turning orange-pink (as a
    per-channel clip would); above WHITEN_START the colour is blended towards white, so
    specular highlights read as white.  Pixels below the knee (most of a slide) pass unchanged.
    """
    out = np.maximum(np.asarray(color, dtype=np.float32), np.float32(0.0))
    m = np.maximum(np.maximum(out[..., 0], out[..., 1]), out[..., 2])  # faster than max(axis=-1)
    hot = m > knee
    if np.any(hot):
        c, mh = out[hot], m[hot][:, None].astype(np.float64)
        mapped = c * (_soft_clip(mh, knee) / mh)
        w = 1.0 - np.exp(-np.maximum(mh - WHITEN_START, 0.0) / WHITEN_SPAN)
        peak = np.max(mapped, axis=-1, keepdims=True)
        out[hot] = np.clip(mapped + w * (peak - mapped), 0.0, 1.0)
    return out


_LUT_SIZE = 1 << 16
_SRGB_LUT = np.round(linear_to_srgb(np.arange(_LUT_SIZE, dtype=np.float64) / (_LUT_SIZE - 1)) * 255.0).astype(np.uint8)


def to_srgb(color: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Linear (H, W, 3) -> sRGB uint8: scale by 2**exposure, hue-preserving soft shoulder
    (`tonemap`), sRGB curve (a 16-bit lookup table), rounding."""
    c = _image(color, 3, "colour")
    if not np.isfinite(c).all():
        c = np.nan_to_num(c, nan=0.0, posinf=1.0, neginf=0.0)
    if exposure:
        c = c * np.float32(2.0 ** float(exposure))
    mapped = tonemap(c)
    idx = (mapped * np.float32(_LUT_SIZE - 1) + np.float32(0.5)).astype(np.uint16)
    return _SRGB_LUT[idx]


def write_png(path: str | os.PathLike, rgb8: np.ndarray) -> Path:
    """Write an sRGB (H, W, 3) uint8 image as PNG, atomically.  Returns the path."""
    from PIL import Image

    a = np.asarray(rgb8)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError(f"write_png needs an (H, W, 3) uint8 image, got {a.dtype} {a.shape}")
    path = Path(path)
    with atomic_path(path, ".png") as tmp:
        Image.fromarray(np.ascontiguousarray(a), "RGB" if a.shape[2] == 3 else "RGBA").save(
            tmp, format="PNG", compress_level=PNG_LEVEL
        )
    return path
