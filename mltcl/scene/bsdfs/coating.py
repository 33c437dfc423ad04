"""``coating`` (Mitsuba 0.6): a smooth dielectric layer (``intIOR``, default bk7, over
``extIOR``, default air) of ``thickness`` (default 1) and absorption ``sigmaA`` (colour or
texture, default 0) over one nested BSDF, with ``specularReflectance`` (default 1) scaling
its specular reflection; kernels/scene/bsdf_coating.h. The nested BSDF is packed as a
Material of its own (sub0); it must have no delta lobe (COATABLE) and no mask or bump map
of its own. The sampling weight of the specular lobe is 0.6's 1 / (1 + mean exp(-2 tau))."""
import numpy as np

from ..bsdf_plugin import bsdf_plugin, color_extremes, color_scaled, ior, new_bsdf, spectrum_or_texture, wrapped_bsdf
from ..nodes import scene_error
from ..registry import builder
from ..types import Texture

COATABLE = ("diffuse", "roughconductor", "roughplastic", "roughdiffuse", "phong", "ward")


@builder("bsdf", "coating", props=("int_ior", "ext_ior", "thickness", "sigma_a", "specular_reflectance"),
         nested=("bsdf", "ref"))
def build(ld, node, p):
    b = new_bsdf(node)
    b.int_ior = ior(p, "int_ior", "bk7")
    b.ext_ior = ior(p, "ext_ior", "air")
    thickness = p.float("thickness", 1.0, minimum=0.0)
    sigma = spectrum_or_texture(ld, p, "sigma_a", 0.0)
    b.params["tau"] = color_scaled(sigma, thickness)
    ks = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    kmax = float(np.max(color_extremes(ks)[0]))
    b.specular_reflectance = color_scaled(ks, 1.0 / kmax) if kmax > 1.0 else ks    # 0.6's energy conservation
    p.check()
    sub, c = wrapped_bsdf(ld, node, p)
    if sub.kind not in COATABLE:
        raise scene_error(c, f"{node.what}: coating {sub.kind} is not supported (only BSDFs without delta "
                             "lobes: " + ", ".join(COATABLE) + ")")
    if sub.opacity != 1.0 or "normal_tex" in sub.params:
        raise scene_error(c, f"{node.what}: a mask or bump/normal map inside a coating is not supported")
    b.params["nested"] = sub
    return b


@bsdf_plugin("coating", code=12, header="scene/bsdf_coating.h", composite=True)
def pack(b, m, pool):
    m["ior"] = b.int_ior / b.ext_ior
    m["c1"], m["tex1"] = pool.spectrum(b.specular_reflectance, 1.0)
    tau = b.params["tau"]
    m["c2"], m["tex2"] = pool.spectrum(tau, 0.0)
    mean_tau = color_extremes(tau)[1] if isinstance(tau, Texture) else np.asarray(tau, float)
    m["spec_weight"] = 1.0 / (1.0 + float(np.mean(np.exp(-2.0 * mean_tau))))
    m["sub0"] = pool.material(b.params["nested"])
