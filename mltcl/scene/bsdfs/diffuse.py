"""``diffuse`` (Mitsuba 3): Lambertian reflection; kernels/scene/bsdf_diffuse.h."""
from ..bsdf_plugin import bsdf_plugin, new_bsdf, spectrum_or_texture
from ..registry import builder


@builder("bsdf", "diffuse", props=("reflectance",))
def build(ld, node, p):
    b = new_bsdf(node)
    b.reflectance = spectrum_or_texture(ld, p, "reflectance", 0.5)
    p.check()
    return b


@bsdf_plugin("diffuse", code=0, header="scene/bsdf_diffuse.h")
def pack(b, m, pool):
    m["c0"], m["tex0"] = pool.spectrum(b.reflectance, 0.5)
