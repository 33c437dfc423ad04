"""``mask`` and ``null`` (Mitsuba 3): an opacity a (a number or a texture's luminance) on any
BSDF: the BSDF scaled by a plus a pass-through of probability 1 - a (kernels/scene/bsdf.h
bsdf_opacity); ``null`` is a = 0. No kernel type of their own: Material.opacity /
tex_opacity on the wrapped BSDF's record."""
import dataclasses

import numpy as np

from ..bsdf_plugin import bsdf_modifier, scalar_texture, spectrum_or_texture, wrapped_bsdf
from ..nodes import scene_error
from ..registry import builder
from ..types import Bsdf, Texture


@builder("bsdf", "mask", props=("opacity",), nested=("bsdf", "ref"))
def build(ld, node, p):
    a = spectrum_or_texture(ld, p, "opacity", 0.5)
    p.check()
    src, c = wrapped_bsdf(ld, node, p)
    if not isinstance(a, Texture):
        a = float(np.mean(a))
        if not 0.0 <= a <= 1.0:
            raise scene_error(p.node_of("opacity"), f"{node.what}: opacity {a} is not in [0, 1]")
    if isinstance(a, Texture) or isinstance(src.opacity, Texture):
        if src.opacity != 1.0:
            raise scene_error(c, f"{node.what}: a textured mask around another mask is not supported")
    else:
        a *= src.opacity
    return dataclasses.replace(src, opacity=a, id=node.attrs.get("id", ""), loc=node.loc)


@builder("bsdf", "null")
def build_null(ld, node, p):
    p.check()
    return Bsdf(kind="diffuse", opacity=0.0, id=node.attrs.get("id", ""), loc=node.loc)


@bsdf_modifier
def pack(b, m, pool):
    if isinstance(b.opacity, Texture):
        m["tex_opacity"] = pool.texture(scalar_texture(b.opacity))
    else:
        m["opacity"] = b.opacity
