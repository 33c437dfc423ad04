"""``conductor`` (Mitsuba 3): a smooth metal; kernels/scene/bsdf_conductor.h."""
import numpy as np

from ..bsdf_plugin import bsdf_plugin, ior, new_bsdf, spectrum_or_texture
from ..nodes import scene_error
from ..registry import builder
from ..tables import CONDUCTOR_TABLE

CONDUCTOR_PROPS = ("material", "eta", "k", "ext_eta", "specular_reflectance")


def conductor_props(ld, node, p):
    """The properties conductor and roughconductor share: (eta, k) and the tint.
    Negative eta or k (RGB fits of measured data) count as their magnitudes: the conductor
    Fresnel term depends on eta^2 and k^2 only, so Mitsuba 3 renders them so too. Mitsuba
    0.6's ``extEta`` (a number or an IOR name; upgraded to ``ext_eta``) divides both, as
    its conductors did."""
    b = new_bsdf(node)
    mat = p.string("material", "none", tuple(CONDUCTOR_TABLE))
    if (p.has("eta") or p.has("k")) and p.has("material"):
        raise scene_error(p.node_of("material"), f"{node.what}: give either material or eta/k, not both")
    eta, k = CONDUCTOR_TABLE[mat]
    if p.has("eta") or p.has("k"):
        # one of them given: the other is that of the perfect mirror
        eta, k = CONDUCTOR_TABLE["none"]
        if p.has("eta"):
            eta = np.abs(p.color("eta", None, signed=True))
        if p.has("k"):
            k = np.abs(p.color("k", None, signed=True))
    ext = ior(p, "ext_eta", "air") if p.has("ext_eta") else 1.0
    b.eta = np.array(eta, dtype=np.float64) / ext
    b.k = np.array(k, dtype=np.float64) / ext
    b.specular_reflectance = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    return b


def pack_conductor(b, m, pool):
    """eta, k, c1/tex1 specular_reflectance."""
    m["eta"] = np.zeros(3) if b.eta is None else b.eta
    m["k"] = np.ones(3) if b.k is None else b.k
    m["c1"], m["tex1"] = pool.spectrum(b.specular_reflectance, 1.0)


@builder("bsdf", "conductor", props=CONDUCTOR_PROPS)
def build(ld, node, p):
    b = conductor_props(ld, node, p)
    p.check()
    return b


bsdf_plugin("conductor", code=2, header="scene/bsdf_conductor.h", all_delta=True)(pack_conductor)
