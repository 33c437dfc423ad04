"""``roughdielectric`` (Mitsuba 3): rough glass, Beckmann or GGX microfacets, reflection and
transmission; kernels/scene/bsdf_roughdielectric.h."""
from ..bsdf_plugin import bsdf_plugin, microfacet_props, pack_microfacet
from ..registry import builder
from .dielectric import DIELECTRIC_PROPS, dielectric_props, pack_smooth_dielectric


@builder("bsdf", "roughdielectric", props=DIELECTRIC_PROPS + microfacet_props.PROPS)
def build(ld, node, p):
    b = dielectric_props(ld, node, p)
    microfacet_props(ld, node, p, b)
    p.check()
    return b


@bsdf_plugin("roughdielectric", code=6, header="scene/bsdf_roughdielectric.h")
def pack(b, m, pool):
    pack_smooth_dielectric(b, m, pool)
    pack_microfacet(b, m, pool)
