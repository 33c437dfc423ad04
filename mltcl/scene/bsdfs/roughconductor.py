"""``roughconductor`` (Mitsuba 3): a metal with Beckmann or GGX microfacets;
kernels/scene/bsdf_roughconductor.h."""
from mltcl.device.constants import MICROFACET

from ..bsdf_plugin import bsdf_plugin
from ..nodes import scene_error
from ..registry import builder
from .conductor import CONDUCTOR_PROPS, conductor_props, pack_conductor


@builder("bsdf", "roughconductor",
         props=CONDUCTOR_PROPS + ("distribution", "alpha", "alpha_u", "alpha_v", "sample_visible"))
def build(ld, node, p):
    b = conductor_props(ld, node, p)
    b.distribution = p.string("distribution", b.distribution, ("beckmann", "ggx"))
    p.bool("sample_visible", True)
    if p.has("alpha_u") or p.has("alpha_v"):
        if p.has("alpha"):
            raise scene_error(p.node_of("alpha"), f"{node.what}: give alpha or alpha_u/alpha_v, not both")
        au = p.float("alpha_u", b.alpha, minimum=0.0)
        av = p.float("alpha_v", b.alpha, minimum=0.0)
        if au != av:
            raise scene_error(p.node_of("alpha_v"), f"{node.what}: alpha_u != alpha_v: anisotropic not supported")
        b.alpha = au
    else:
        b.alpha = p.float("alpha", b.alpha, minimum=0.0)
    p.check()
    return b


@bsdf_plugin("roughconductor", code=3, header="scene/bsdf_roughconductor.h")
def pack(b, m, pool):
    pack_conductor(b, m, pool)
    m["alpha"] = b.alpha
    m["distribution"] = MICROFACET[b.distribution]
