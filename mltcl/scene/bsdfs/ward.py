"""``ward`` (Mitsuba 0.6): Ward's anisotropic model, variant ``ward``, ``ward-duer`` or
``balanced`` (the default), roughness ``alpha`` or ``alphaU``/``alphaV`` (numbers; default
0.1), a diffuse lobe; kernels/scene/bsdf_ward.h. Reflectances and sampling weight as for
``phong`` (phong.py)."""
from ..bsdf_plugin import bsdf_plugin
from ..nodes import scene_error
from ..registry import builder
from .phong import LOBE_PROPS, lobe_props, pack_lobes

VARIANTS = ("ward", "ward-duer", "balanced")


@builder("bsdf", "ward", props=LOBE_PROPS + ("variant", "alpha", "alpha_u", "alpha_v"))
def build(ld, node, p):
    b = lobe_props(ld, node, p)
    v = p.string("variant", "balanced").lower()      # 0.6 reads it in any case
    if v not in VARIANTS:
        raise scene_error(p.node_of("variant"), f'{node.what}: variant "{v}" is not supported; supported: '
                                                 + ", ".join(VARIANTS))
    b.params["variant"] = v
    for name in ("alpha", "alpha_u", "alpha_v"):
        if p.has(name) and p.props[name].tag in ("texture", "ref"):
            raise scene_error(p.node_of(name), f"{node.what}: a textured {name} is not supported by ward")
    a = p.float("alpha", 0.1, positive=True)
    b.alpha = p.float("alpha_u", a, positive=True)
    b.alpha_v = p.float("alpha_v", a, positive=True)
    p.check()
    return b


@bsdf_plugin("ward", code=10, header="scene/bsdf_ward.h")
def pack(b, m, pool):
    pack_lobes(b, m, pool)
    m["alpha"], m["alpha_v"] = float(b.alpha), float(b.alpha_v)
    m["distribution"] = VARIANTS.index(b.params["variant"])
