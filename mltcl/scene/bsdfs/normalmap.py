"""``normalmap`` (Mitsuba 3): the nested BSDF with its shading normal 2 rgb - 1 of the
``normalmap`` texture in the frame of the shading normal and dp/du; packed as bumpmap's
(kernels/scene/surface.h surface_perturb_normal, flags & MLT_MAT_NORMALMAP)."""
import dataclasses

from ..registry import builder
from .bumpmap import texture_and_bsdf


@builder("bsdf", "normalmap", props=("normalmap",), nested=("texture", "bsdf", "ref"))
def build(ld, node, p):
    p.check()
    tex, src = texture_and_bsdf(ld, node, p, texture_name="normalmap")
    params = dict(src.params, normal_tex=tex, normalmap=True)
    return dataclasses.replace(src, params=params, id=node.attrs.get("id", ""), loc=node.loc)
