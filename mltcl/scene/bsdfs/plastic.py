"""``plastic`` (Mitsuba 3): a diffuse base under a smooth dielectric coating;
kernels/scene/bsdf_plastic.h."""
from ..bsdf_plugin import bsdf_plugin, fresnel_diffuse_reflectance, ior, new_bsdf, spectrum_or_texture
from ..registry import builder


PLASTIC_PROPS = ("diffuse_reflectance", "specular_reflectance", "int_ior", "ext_ior", "nonlinear")


def plastic_props(ld, node, p):
    """The properties plastic and roughplastic share."""
    b = new_bsdf(node)
    b.diffuse_reflectance = spectrum_or_texture(ld, p, "diffuse_reflectance", 0.5)
    b.specular_reflectance = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    b.int_ior = ior(p, "int_ior", "polypropylene")
    b.ext_ior = ior(p, "ext_ior", "air")
    b.nonlinear = p.bool("nonlinear", b.nonlinear)
    return b


@builder("bsdf", "plastic", props=PLASTIC_PROPS)
def build(ld, node, p):
    b = plastic_props(ld, node, p)
    p.check()
    return b


def pack_coating(b, m, pool):
    """What plastic and roughplastic share: ior, c0/tex0 diffuse, c1/tex1 specular,
    spec_weight (Mitsuba's specular sampling weight), fdr_int, the nonlinear flag."""
    eta = b.int_ior / b.ext_ior
    m["ior"] = eta
    m["c0"], m["tex0"] = pool.spectrum(b.diffuse_reflectance, 0.5)
    m["c1"], m["tex1"] = pool.spectrum(b.specular_reflectance, 1.0)
    s_mean = pool.mean_rgb(b.specular_reflectance, 1.0)
    d_mean = pool.mean_rgb(b.diffuse_reflectance, 0.5)
    m["spec_weight"] = s_mean / (d_mean + s_mean) if d_mean + s_mean > 0 else 1.0
    m["fdr_int"] = fresnel_diffuse_reflectance(1.0 / eta)
    if b.nonlinear:
        m["flags"] = m["flags"] | pool.MAT_NONLINEAR


bsdf_plugin("plastic", code=4, header="scene/bsdf_plastic.h")(pack_coating)
