"""``roughconductor`` (Mitsuba 3): a metal with Beckmann or GGX microfacets;
kernels/scene/bsdf_roughconductor.h."""
from ..bsdf_plugin import bsdf_plugin, microfacet_props, pack_microfacet
from ..registry import builder
from .conductor import CONDUCTOR_PROPS, conductor_props, pack_conductor


@builder("bsdf", "roughconductor", props=CONDUCTOR_PROPS + microfacet_props.PROPS)
def build(ld, node, p):
    b = conductor_props(ld, node, p)
    microfacet_props(ld, node, p, b)
    p.check()
    return b


@bsdf_plugin("roughconductor", code=3, header="scene/bsdf_roughconductor.h")
def pack(b, m, pool):
    pack_conductor(b, m, pool)
    pack_microfacet(b, m, pool)
