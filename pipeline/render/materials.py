"""Palette Material -> Mitsuba BSDF dict.  Colours are linear RGB already (pipeline.palette).

    plastic -> principled (dielectric, specular 0.5 ~ IOR 1.5, GGX alpha = roughness; base colour
               = the palette colour).  Not roughplastic: it needs Texture::mean(), which the
               per-vertex `mesh_attribute` texture does not implement, and every plastic must
               look the same whether coloured per vertex or not.
    matte   -> diffuse
    glass   -> dielectric (a solid ball; roughdielectric if roughness > 0)
    shell   -> mask(opacity) around a two-sided glossy principled with a darkened tint: a
               see-through sphere whose shading and soft-box highlights (front and inner
               back face) outline it on the white studio while everything inside stays
               readable.  Masks need an integrator with see-through shadows (`seethrough`,
               scene.py picks it);
               thindielectric looked nicer but blocks shadow rays, so curves inside shells
               would be lit only by BSDF sampling (noisy key light, black-ish shadows).
    metal   -> roughconductor with a tinted perfect mirror (material "none")
    opacity < 1 on any kind (except shell, already masked) -> mask around it.

With per-vertex colours the colour slot becomes a `mesh_attribute` texture reading
"vertex_color" (the mesh must carry that attribute; scene.py adds it).
"""

from __future__ import annotations

import numpy as np

from pipeline.palette import Material, material

VERTEX_COLOR = "vertex_color"
SHELL_SHADE = 0.55  # shell tint multiplier (see bsdf_dict)
SHELL_ALPHA_SCALE = 0.4  # shells are glossier than their nominal roughness
_MIN_ALPHA = 0.02  # GGX roughness floor: exactly-0 microfacets are a mirror, use the smooth plugins


def _rgb(colour) -> dict:
    return {"type": "rgb", "value": [float(c) for c in colour]}


def _plastic(colour: dict, alpha: float) -> dict:
    # principled's roughness is perceptual: GGX alpha = roughness^2.
    return {"type": "principled", "base_color": colour, "roughness": float(np.sqrt(alpha)),
            "metallic": 0.0, "specular": 0.5, "spec_tint": 0.0}


def bsdf_dict(spec: str | Material, vertex_colours: bool = False) -> dict:
    """The Mitsuba BSDF description for a palette name or Material."""
    m = material(spec)
    colour = {"type": "mesh_attribute", "name": VERTEX_COLOR} if vertex_colours else _rgb(m.colour)
    alpha = max(float(m.roughness), _MIN_ALPHA)
    opacity = float(m.opacity)
    if m.kind == "plastic":
        bsdf = _plastic(colour, alpha)
    elif m.kind == "matte":
        bsdf = {"type": "diffuse", "reflectance": colour}
    elif m.kind == "glass":
        if m.roughness > 0:
            bsdf = {"type": "roughdielectric", "distribution": "ggx", "alpha": alpha, "int_ior": 1.5,
                    "specular_transmittance": colour}
        else:
            bsdf = {"type": "dielectric", "int_ior": 1.5, "specular_transmittance": colour}
    elif m.kind == "shell":
        # Darkened tint so both the lit and the shadowed side read against the light studio;
        # a strong, fairly sharp specular shows the soft box on the front and the inner back
        # face, which is what makes it read as a hollow shell.
        tint = colour if vertex_colours else _rgb([SHELL_SHADE * c for c in m.colour])
        inner = {"type": "principled", "base_color": tint, "roughness": float(np.sqrt(SHELL_ALPHA_SCALE * alpha)),
                 "metallic": 0.0, "specular": 1.0, "spec_tint": 0.0}
        return {"type": "mask", "opacity": opacity, "bsdf": {"type": "twosided", "bsdf": inner}}
    elif m.kind == "metal":
        bsdf = {"type": "roughconductor", "distribution": "ggx", "alpha": alpha, "material": "none",
                "specular_reflectance": colour}
    else:  # Material.__post_init__ already rejects other kinds
        raise ValueError(f"unknown material kind {m.kind!r}")
    if m.kind in ("plastic", "matte", "metal"):
        # Tubes seen from inside through an open end, ribbons: shade both faces alike.
        bsdf = {"type": "twosided", "bsdf": bsdf}
    if opacity < 1.0:
        bsdf = {"type": "mask", "opacity": opacity, "bsdf": bsdf}
    return bsdf


def is_masked(spec: str | Material) -> bool:
    """See-through (mask) surfaces: the scene needs `seethrough` so shadow rays pass through them."""
    m = material(spec)
    return m.kind == "shell" or m.opacity < 1.0
