"""Write a multi-step figure as a video: each step held, cross-faded into the next, looping.

H.264 in MP4 (yuv420p, +faststart): every current browser plays it, Debian's Chromium included.
The encoder is the ffmpeg that the `imageio-ffmpeg` wheel ships, so nothing is installed
system-wide.  Videos are cached by a hash of the step images and the settings
(`figures/.deck-cache/video/`), so a deck rebuild after a text edit encodes nothing.

    python -m pipeline video part1/belt_trick -q ci -o belt.mp4 [--hold 1 --fade .5]
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from pipeline import executor

FPS = 24
SCHEMA = "video-1"
CRF = executor.CRF


def _load(paths: list[Path]) -> list[np.ndarray]:
    from PIL import Image

    frames = []
    for p in paths:
        with Image.open(p) as im:
            frames.append(np.asarray(im.convert("RGB")))
    h, w = frames[0].shape[:2]
    for p, f in zip(paths, frames, strict=True):
        if f.shape[:2] != (h, w):
            raise ValueError(f"step images differ in size: {p} is {f.shape[1]}x{f.shape[0]}, not {w}x{h}")
    # yuv420p needs even sizes
    return [f[: h - h % 2, : w - w % 2] for f in frames]


def frame_sequence(stills: list[np.ndarray], hold: float, fade: float, fps: int = FPS):
    """Yield uint8 frames: hold each still, cross-fade to the next, and back to the first to loop."""
    n_hold = max(1, round(hold * fps))
    n_fade = max(0, round(fade * fps))
    k = len(stills)
    for i in range(k):
        a = stills[i]
        for _ in range(n_hold):
            yield a
        if k == 1:
            break
        b = stills[(i + 1) % k]
        if n_fade:
            fa, fb = a.astype(np.float32), b.astype(np.float32)
            for j in range(1, n_fade + 1):
                t = j / (n_fade + 1)
                t = t * t * (3 - 2 * t)  # smoothstep
                yield np.clip(fa + (fb - fa) * t + 0.5, 0, 255).astype(np.uint8)


def video_key(paths: list[Path], hold: float, fade: float) -> str:
    import imageio_ffmpeg

    h = hashlib.sha256()
    h.update(f"{SCHEMA};fps={FPS};crf={CRF};hold={hold};fade={fade};imageio-ffmpeg={imageio_ffmpeg.__version__}".encode())
    for p in paths:
        h.update(Path(p).read_bytes())
    return h.hexdigest()[:32]


def write_video(paths: list[Path], out: Path, hold: float = 1.0, fade: float = 0.5) -> Path:
    """Encode the step images `paths` to `out` (.mp4), written atomically (the animations' encoder,
    `executor.encode_mp4`)."""
    stills = _load([Path(p) for p in paths])
    return executor.encode_mp4(frame_sequence(stills, hold, fade), Path(out), FPS)


def cached_video(paths: list[Path], cache_dir: Path, hold: float = 1.0, fade: float = 0.5) -> tuple[Path, bool]:
    """The video of these steps from the cache, encoding it first if needed; (path, encoded?)."""
    target = Path(cache_dir) / f"{video_key(paths, hold, fade)}.mp4"
    if target.exists():
        return target, False
    return write_video(paths, target, hold, fade), True
