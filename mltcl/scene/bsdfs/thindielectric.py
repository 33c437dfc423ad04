"""``thindielectric`` (Mitsuba 3): a thin glass sheet, reflection and straight pass-through;
kernels/scene/bsdf_thindielectric.h. The parameters are those of ``dielectric``."""
from ..bsdf_plugin import bsdf_plugin
from ..registry import builder
from .dielectric import DIELECTRIC_PROPS, dielectric_props, pack_smooth_dielectric


@builder("bsdf", "thindielectric", props=DIELECTRIC_PROPS)
def build(ld, node, p):
    b = dielectric_props(ld, node, p)
    p.check()
    return b


bsdf_plugin("thindielectric", code=5, header="scene/bsdf_thindielectric.h", all_delta=True)(pack_smooth_dielectric)
