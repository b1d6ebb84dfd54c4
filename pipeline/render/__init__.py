"""Render layer: Stage -> physically lit, denoised image files (docs/design.md §2, §5).

Importing this package first decides the libLLVM behind Mitsuba's `llvm_ad_rgb` (a cached
subprocess probe) and sets DRJIT_LIBLLVM_PATH: import `pipeline.render` BEFORE anything
imports mitsuba or drjit.  The variant itself is set lazily by `select_variant()` (called by
`render_stage`).
"""

from pipeline.render import variant as _variant

_variant.prepare_environment()

# The heavy modules (mitsuba, drjit, trimesh, OpenEXR, matplotlib) load on first use, so
# a no-op build that only needs `planned_variant` stays fast.
_LAZY = {
    "draw_overlay": "labels", "layout_overlay": "labels", "paste_overlay": "labels",
    "read_exr": "output", "to_srgb": "output", "write_exr": "output", "write_png": "output",
    "RenderResult": "render", "render_stage": "render", "render_image": "image",
    "STUDIO_VERSION": "scene", "build_scene": "scene",
    "select_variant": "variant", "variant_info": "variant", "planned_variant": "variant",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'pipeline.render' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"pipeline.render.{module}"), name)
    globals()[name] = value
    return value


__all__ = [
    "STUDIO_VERSION",
    "RenderResult",
    "build_scene",
    "draw_overlay",
    "layout_overlay",
    "paste_overlay",
    "planned_variant",
    "read_exr",
    "render_image",
    "render_stage",
    "select_variant",
    "to_srgb",
    "variant_info",
    "write_exr",
    "write_png",
]
