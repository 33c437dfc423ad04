"""``roughdiffuse`` (Mitsuba 0.6): Oren-Nayar reflection, 0.6's full model or, with
``useFastApprox``, its fast approximation; kernels/scene/bsdf_roughdiffuse.h. ``alpha`` (a
number or a texture, default 0.2) is a Beckmann-style RMS roughness, as 0.6 reads it."""
from ..bsdf_plugin import bsdf_plugin, new_bsdf, spectrum_or_texture
from ..nodes import PY_VALUE_TAG
from ..registry import builder
from ..types import Texture


@builder("bsdf", "roughdiffuse", props=("reflectance", "diffuse_reflectance", "alpha", "use_fast_approx"))
def build(ld, node, p):
    b = new_bsdf(node)
    # 0.6 reads "reflectance", else "diffuseReflectance"
    b.reflectance = spectrum_or_texture(ld, p, "reflectance" if p.has("reflectance") else "diffuse_reflectance", 0.5)
    a = p.props.get("alpha")
    if a is not None and (a.tag in ("texture", "ref") or (a.tag == PY_VALUE_TAG and isinstance(a.py, Texture))):
        b.alpha = spectrum_or_texture(ld, p, "alpha", 0.2)
    else:
        b.alpha = p.float("alpha", 0.2, minimum=0.0)
    b.params["fast"] = p.bool("use_fast_approx", False)
    p.check()
    return b


@bsdf_plugin("roughdiffuse", code=11, header="scene/bsdf_roughdiffuse.h")
def pack(b, m, pool):
    m["c0"], m["tex0"] = pool.spectrum(b.reflectance, 0.5)
    if isinstance(b.alpha, Texture):
        m["tex_alpha"] = pool.texture(b.alpha)
    else:
        m["alpha"] = float(b.alpha)
    m["distribution"] = 1 if b.params["fast"] else 0
