"""Quality presets: image size and sample budget, chosen from bench/bench_render.py's measurements.

A preset's `key` is its identity for caches and manifests: the name plus any override
(e.g. "ci+spp=32"), so an overridden render never collides with the stock preset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace


def _kept(n: int) -> bool:
    """Whether Mitsuba's multijitter keeps n samples: it stratifies on an a x b grid with
    a = floor(sqrt(n)) and rounds other counts up (32 -> 35).  Kept: 1, 2, 4, 6, 8, 9, 12, 16, 25, 36, 64, ..."""
    if not isinstance(n, int) or isinstance(n, bool) or n <= 0:
        return False
    a = math.isqrt(n)
    return a * -(-n // a) == n


def is_bit_identical(n: int) -> bool:
    """Power-of-two counts give bit-identical pixels run to run; others differ in the last bits (at 9
    spp one pixel in 57,600 differed by 1/255 between two processes).  Stock presets use only these."""
    return n > 0 and n & (n - 1) == 0


MIN_SIDE, MAX_SIDE = 8, 16384  # pixels a side
MAX_SPP = 1 << 16
DENOISE_QUALITIES = ("high", "balanced", "fast")  # OIDN's filter qualities (pyoidn.denoise quality=)


@dataclass(frozen=True)
class Preset:
    """name; width x height pixels; spp (a still's beauty pass; see `_kept`); aov_spp (albedo/normal/depth
    guide pass); max_depth (path length, >= 8 so glass reads); denoise (OIDN on the CPU);
    frame_spp and frame_denoise (an animation frame's beauty samples and OIDN quality; stills
    always use `spp` and "high")."""

    name: str
    width: int
    height: int
    spp: int
    aov_spp: int
    max_depth: int
    denoise: bool = True
    overrides: tuple = field(default=(), compare=True)
    # Animations: how many frames a build at this preset renders (None: all; 0: none; k: k frames
    # evenly spread, first and last kept), and whether it renders the figures' stills at all.
    # Neither changes a pixel of any image, so neither is in the cache keys (`as_dict`).
    max_frames: int | None = None
    stills: bool = True
    # Animation frames: 8 spp with OIDN "high" is cleaner than 16 spp with "fast" and cheaper (draft,
    # part3/frame_evolution_motion frame 119: FLIP 0.0191 against 0.0196, render 8/16 of the time; the
    # numbers: README, Animations).  Both are in the frames' cache keys only
    # (executor.ImageMaker.frame_content_key): they change no still.
    frame_spp: int = 8
    frame_denoise: str = "high"

    def __post_init__(self):
        for what in ("width", "height"):
            n = getattr(self, what)
            if not isinstance(n, int) or not MIN_SIDE <= n <= MAX_SIDE:
                raise ValueError(f"preset {self.name!r}: {what} must be a whole number of pixels from {MIN_SIDE} "
                                 f"to {MAX_SIDE}, got {n!r}")
        for what in ("spp", "aov_spp", "frame_spp"):
            n = getattr(self, what)
            if not _kept(n) or n > MAX_SPP:
                raise ValueError(
                    f"preset {self.name!r}: {what} must be a count the multijitter sampler keeps (a x b with "
                    f"a = floor(sqrt(n)): 1, 2, 4, 8, 9, 16, 25, 36, 64, ...; powers of two give bit-identical "
                    f"pixels) up to {MAX_SPP}, got {n!r}"
                )
        if self.max_frames is not None and (not isinstance(self.max_frames, int) or self.max_frames < 0):
            raise ValueError(f"preset {self.name!r}: max_frames must be None or an integer >= 0, "
                             f"got {self.max_frames!r}")
        if self.frame_denoise not in DENOISE_QUALITIES:
            raise ValueError(f"preset {self.name!r}: frame_denoise must be one of {', '.join(DENOISE_QUALITIES)}, "
                             f"got {self.frame_denoise!r}")
        if self.max_depth < 2:
            raise ValueError(f"preset {self.name!r}: max_depth must be >= 2, got {self.max_depth}")

    @property
    def key(self) -> str:
        """Identity string: 'final', or 'ci+spp=32' / 'ci+width=64+height=48' when overridden."""
        return "+".join([self.name, *(f"{k}={v}" for k, v in self.overrides)])

    def for_frames(self) -> Preset:
        """The preset an animation frame renders at: `spp` replaced by `frame_spp` (same key)."""
        return self if self.frame_spp == self.spp else replace(self, spp=self.frame_spp)

    @property
    def aspect(self) -> float:
        return self.width / self.height

    def override(self, width: int | None = None, height: int | None = None, spp: int | None = None,
                 aov_spp: int | None = None, max_depth: int | None = None,
                 denoise: bool | None = None) -> Preset:
        """A new preset with some values changed; the changes become part of its key.  An `spp`
        override sets the frames' samples too (`frame_spp`), and is kept even when it equals the preset's
        `spp`: it also replaces the figures' own budgets (`FigureSpec.still_preset`), so `--spp 16` at `draft`
        renders a 64 spp figure at 16."""
        changes = {k: v for k, v in dict(width=width, height=height, spp=spp, aov_spp=aov_spp,
                                           max_depth=max_depth, denoise=denoise).items()
                   if v is not None and (v != getattr(self, k) or k == "spp")}
        if not changes:
            return self
        merged = dict(self.overrides)
        merged.update(changes)
        order = ("width", "height", "spp", "aov_spp", "max_depth", "denoise")
        overrides = tuple((k, merged[k]) for k in order if k in merged)
        frames = {"frame_spp": changes["spp"]} if "spp" in changes else {}
        return replace(self, **changes, **frames, overrides=overrides)

    def as_dict(self) -> dict:
        return {"name": self.name, "key": self.key, "width": self.width, "height": self.height,
                "spp": self.spp, "aov_spp": self.aov_spp, "max_depth": self.max_depth,
                "denoise": self.denoise}


# From bench/bench_render.py (tube scene: helix tube, triad, glass ball; 2 shared cores, llvm_ad_rgb).
# FLIP (LDR, after the deck tonemap) of OIDN-denoised images vs a 1024 spp denoised reference:
#   480x270:    1 spp 0.069, 4 spp 0.037, 16 spp 0.024, 64 spp 0.016, 256 spp 0.010 (raw 16 spp: 0.033)
#   1920x1080:  4 spp 0.026, 16 spp 0.018, 64 spp 0.013  (raw 16 spp: 0.032)
#   shell scene (volpath), 480x270: 16 spp 0.022, 64 spp 0.016
# final: the smallest power of four reaching FLIP <= 0.02 at 1920x1080 is 16; render ~5 s on two
# idle cores (13 s under load), a shell figure ~2-3x that.
# ci: 16 spp costs ~0.3 s at 320x180 and keeps the noise floor of CI image diffs low.
# max_depth is the same everywhere so a ci image looks like its final image (glass needs >= 8).
# anim_ci: the animations' CI check: 320x180 (the ci size: at 160x90 the pixel minimums of titles, captions and labels
# made them overflow the frame), 8 frames of each animation (the first, the last and six
# evenly between, the same t as in the full animation), no stills (the ci preset checks those; it
# renders no animation frames).
PRESETS: dict[str, Preset] = {
    "ci": Preset("ci", 320, 180, spp=16, aov_spp=4, max_depth=12, max_frames=0),
    "anim_ci": Preset("anim_ci", 320, 180, spp=16, aov_spp=4, max_depth=12, max_frames=8, stills=False),
    "draft": Preset("draft", 960, 540, spp=16, aov_spp=4, max_depth=12),
    "final": Preset("final", 1920, 1080, spp=16, aov_spp=4, max_depth=12),
}


def get_preset(name: str | Preset) -> Preset:
    """A preset by name (a Preset passes through); unknown names list the known ones."""
    if isinstance(name, Preset):
        return name
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(
            f"unknown render preset {name!r}; known presets: "
            + ", ".join(f"{p.name} ({p.width}x{p.height}, {p.spp} spp)" for p in PRESETS.values())
        ) from None
