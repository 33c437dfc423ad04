"""``phong`` (Mitsuba 0.6): the energy-conserving modified Phong model, a diffuse lobe plus
the lobe (n + 2) / 2pi cos^n of the angle to the mirror direction; kernels/scene/bsdf_phong.h.
Its reflectances and sampling weight are made as 0.6 makes them (shared with ``ward``):
when max over channels of max(specular) + max(diffuse) exceeds 1 both are scaled by 1 / that
(0.6's ensureEnergyConservation), and the glossy lobe is sampled with probability
lum(specular) / (lum(specular) + lum(diffuse)) of their averages (for a texture, its
mean)."""
import numpy as np

from ..bsdf_plugin import bsdf_plugin, color_extremes, color_scaled, new_bsdf, spectrum_or_texture
from ..nodes import PY_VALUE_TAG, scene_error
from ..registry import builder
from ..types import Texture

LOBE_PROPS = ("diffuse_reflectance", "specular_reflectance")
_LUM = np.array([0.212671, 0.715160, 0.072169])


def lobe_props(ld, node, p):
    """A Bsdf with 0.6's diffuse (default 0.5) and specular (default 0.2) reflectances, scaled
    to conserve energy, and its glossy sampling weight (params["spec_weight"])."""
    b = new_bsdf(node)
    d = spectrum_or_texture(ld, p, "diffuse_reflectance", 0.5)
    s = spectrum_or_texture(ld, p, "specular_reflectance", 0.2)
    (dmax, davg), (smax, savg) = color_extremes(d), color_extremes(s)
    total = float(np.max(dmax + smax))
    if total > 1.0:
        ld.ignored(node, f"{node.what}: specular + diffuse reflectance reaches {total:.3g} > 1; both scaled "
                         f"by {1.0 / total:.3g} (as Mitsuba 0.6 does)")
        d, s, davg, savg = color_scaled(d, 1.0 / total), color_scaled(s, 1.0 / total), davg / total, savg / total
    b.diffuse_reflectance, b.specular_reflectance = d, s
    ls, ldf = float(_LUM @ savg), float(_LUM @ davg)
    b.params["spec_weight"] = ls / (ls + ldf) if ls + ldf > 0 else 0.0
    return b


def pack_lobes(b, m, pool):
    m["c0"], m["tex0"] = pool.spectrum(b.diffuse_reflectance, 0.5)
    m["c1"], m["tex1"] = pool.spectrum(b.specular_reflectance, 0.2)
    m["spec_weight"] = b.params["spec_weight"]


@builder("bsdf", "phong", props=LOBE_PROPS + ("exponent",))
def build(ld, node, p):
    b = lobe_props(ld, node, p)
    e = p.props.get("exponent")
    if e is not None and (e.tag in ("texture", "ref") or (e.tag == PY_VALUE_TAG and isinstance(e.py, Texture))):
        b.params["exponent"] = spectrum_or_texture(ld, p, "exponent", 30.0)
    else:
        b.params["exponent"] = p.float("exponent", 30.0, minimum=0.0)
    p.check()
    return b


@bsdf_plugin("phong", code=9, header="scene/bsdf_phong.h")
def pack(b, m, pool):
    pack_lobes(b, m, pool)
    e = b.params["exponent"]
    if isinstance(e, Texture):
        m["tex_alpha"] = pool.texture(e)
    else:
        m["alpha"] = float(e)
