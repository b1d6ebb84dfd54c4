"""Render layer: Stage -> physically lit, denoised image files (DESIGN §2, §5).

Importing this package first decides the libLLVM behind Mitsuba's `llvm_ad_rgb` (a cached
subprocess probe) and sets DRJIT_LIBLLVM_PATH: import `pipeline.render` BEFORE anything
imports mitsuba or drjit.  The variant itself is set lazily by `select_variant()` (called by
`render_stage`).
"""

from pipeline.render import variant as _variant

_variant.prepare_environment()

from pipeline.render.labels import draw_overlay  # noqa: E402
from pipeline.render.output import read_exr, to_srgb, write_exr, write_png  # noqa: E402
from pipeline.render.presets import PRESETS, Preset, get_preset  # noqa: E402
from pipeline.render.render import RenderResult, render_stage  # noqa: E402
from pipeline.render.scene import STUDIO_VERSION, build_scene  # noqa: E402
from pipeline.render.variant import select_variant, variant_info  # noqa: E402

__all__ = [
    "PRESETS",
    "STUDIO_VERSION",
    "Preset",
    "RenderResult",
    "build_scene",
    "draw_overlay",
    "get_preset",
    "read_exr",
    "render_stage",
    "select_variant",
    "to_srgb",
    "variant_info",
    "write_exr",
    "write_png",
]
