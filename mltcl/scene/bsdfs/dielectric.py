"""``dielectric`` (Mitsuba 3): smooth glass, Fresnel reflection and refraction;
kernels/scene/bsdf_dielectric.h."""
from ...errors import SceneError
from ..bsdf_plugin import bsdf_plugin, ior, new_bsdf, spectrum_or_texture
from ..registry import builder


DIELECTRIC_PROPS = ("int_ior", "ext_ior", "specular_reflectance", "specular_transmittance")


def dielectric_props(ld, node, p):
    """The properties every dielectric reads: the two IORs and the two tints."""
    b = new_bsdf(node)
    b.int_ior = ior(p, "int_ior", "bk7")
    b.ext_ior = ior(p, "ext_ior", "air")
    b.specular_reflectance = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    b.specular_transmittance = spectrum_or_texture(ld, p, "specular_transmittance", 1.0)
    return b


@builder("bsdf", "dielectric", props=DIELECTRIC_PROPS)
def build(ld, node, p):
    b = dielectric_props(ld, node, p)
    p.check()
    return b


def pack_smooth_dielectric(b, m, pool):
    """ior = int/ext, c1/tex1 specular_reflectance, c2 specular_transmittance (a constant)."""
    m["ior"] = b.int_ior / b.ext_ior
    m["c1"], m["tex1"] = pool.spectrum(b.specular_reflectance, 1.0)
    c2, t2 = pool.spectrum(b.specular_transmittance, 1.0)
    if t2 != pool.NULL:
        raise SceneError("textured specular_transmittance is not supported", b.loc)
    m["c2"] = c2


bsdf_plugin("dielectric", code=1, header="scene/bsdf_dielectric.h", all_delta=True)(pack_smooth_dielectric)
