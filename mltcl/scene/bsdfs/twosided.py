"""``twosided`` (Mitsuba 3): the wrapped BSDF on both faces (Material flag MLT_MAT_TWOSIDED,
applied in kernels/scene/bsdf.h); no kernel type of its own."""
import dataclasses

from ..bsdf_plugin import wrapped_bsdf
from ..nodes import scene_error
from ..registry import builder


@builder("bsdf", "twosided", nested=("bsdf", "ref"))
def build(ld, node, p):
    """The wrapped bsdf (nested or referenced) with ``twosided`` set, under this id."""
    p.check()
    src, c = wrapped_bsdf(ld, node, p)
    if src.twosided:
        raise scene_error(c, f"{node.what}: nested twosided bsdfs are not supported")
    return dataclasses.replace(src, twosided=True, id=node.attrs.get("id", ""), loc=node.loc)
