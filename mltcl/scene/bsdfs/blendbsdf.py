"""``blendbsdf`` (Mitsuba 3): (1 - weight) x the first nested BSDF + weight x the second
(weight a number or a texture's luminance); kernels/scene/bsdf_blendbsdf.h. The two are
packed as Materials of their own (sub0, sub1). Restricted to BSDFs without delta lobes
(BLENDABLE) and without masks or bump/normal maps of their own."""
from ..bsdf_plugin import bsdf_plugin, new_bsdf, scalar_texture, spectrum_or_texture
from ..nodes import scene_error
from ..registry import builder
from ..types import Texture

BLENDABLE = ("diffuse", "roughconductor", "roughdielectric", "roughplastic")


@builder("bsdf", "blendbsdf", props=("weight",), nested=("bsdf", "ref"))
def build(ld, node, p):
    w = spectrum_or_texture(ld, p, "weight", 0.5)
    p.check()
    return blend(ld, node, p, w)


def blend(ld, node, p, w):
    """The blendbsdf (1 - w) x the first of ``node``'s two nested BSDFs + w x the second."""
    b = new_bsdf(node)
    b.kind = "blendbsdf"
    if len(p.nested) != 2:
        raise scene_error(node, f"{node.what}: must hold exactly two nested <bsdf> (found {len(p.nested)})")
    subs = []
    for c in p.nested:
        sub = ld.scene.bsdfs[ld.resolve(c, ("bsdf",))[0]] if c.tag == "ref" else ld.build(c)
        if sub.kind not in BLENDABLE:
            raise scene_error(c, f"{node.what}: blending {sub.kind} is not supported (only BSDFs without "
                                 "delta lobes: " + ", ".join(BLENDABLE) + ")")
        if sub.opacity != 1.0 or "normal_tex" in sub.params:
            raise scene_error(c, f"{node.what}: a mask or bump/normal map inside a blendbsdf is not supported")
        subs.append(sub)
    if not isinstance(w, Texture):
        w = float(sum(w) / 3.0)
        if not 0.0 <= w <= 1.0:
            raise scene_error(p.node_of("weight"), f"{node.what}: weight {w} is not in [0, 1]")
    b.params = {"weight": w, "subs": subs}
    return b


@bsdf_plugin("blendbsdf", code=8, header="scene/bsdf_blendbsdf.h", composite=True)
def pack(b, m, pool):
    w = b.params["weight"]
    if isinstance(w, Texture):
        m["tex_weight"] = pool.texture(scalar_texture(w))
    else:
        m["weight"] = w
    m["sub0"], m["sub1"] = (pool.material(s) for s in b.params["subs"])
