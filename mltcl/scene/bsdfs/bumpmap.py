"""``bumpmap`` (Mitsuba 3): the nested BSDF with its shading normal from a height texture's
gradient (times ``scale``); no kernel type of its own: Material.tex_normal and bump_scale on
the wrapped BSDF's record, applied where a ray hit is made (kernels/scene/surface.h
surface_perturb_normal)."""
import dataclasses

from ..bsdf_plugin import bsdf_modifier
from ..nodes import scene_error
from ..registry import builder
from ..types import Texture


def texture_and_bsdf(ld, node, p, texture_name=None):
    """The one texture (named ``texture_name``, or nested without a name) and the one BSDF
    a map adapter wraps."""
    tex, bsdf, bsdf_node = None, None, None
    if texture_name and p.has(texture_name):
        c = p.props[texture_name]
        tex = ld.build(c) if c.tag == "texture" else ld.resolve(c, ("texture",))[0]
    for c in p.nested:
        kind = c.tag if c.tag != "ref" else ld.ids[c.attrs["id"]].tag if c.attrs.get("id") in ld.ids else "bsdf"
        if kind == "texture":
            if tex is not None:
                raise scene_error(c, f"{node.what}: only one texture may be given")
            tex = ld.build(c) if c.tag == "texture" else ld.resolve(c, ("texture",))[0]
        else:
            if bsdf is not None:
                raise scene_error(c, f"{node.what}: only one nested <bsdf> may be given")
            bsdf_node = c
            bsdf = ld.build(c) if c.tag == "bsdf" else ld.scene.bsdfs[ld.resolve(c, ("bsdf",))[0]]
    if tex is None:
        raise scene_error(node, f"{node.what}: needs a texture")
    if bsdf is None:
        raise scene_error(node, f"{node.what}: must wrap one nested <bsdf>")
    if not isinstance(tex, Texture):
        raise scene_error(node, f"{node.what}: the texture must be a bitmap or checkerboard")
    if "normal_tex" in bsdf.params:
        raise scene_error(bsdf_node, f"{node.what}: a bump or normal map around another is not supported")
    return tex, bsdf


@builder("bsdf", "bumpmap", props=("scale",), nested=("texture", "bsdf", "ref"))
def build(ld, node, p):
    scale = p.float("scale", 1.0)
    # Mitsuba takes the nested texture whatever its name (0.5/0.6 files name it "map")
    named = [n for n, c in p.props.items() if n != "scale" and c.tag in ("texture", "ref")]
    p.check(also_known=named[:1])
    tex, src = texture_and_bsdf(ld, node, p, named[0] if named else None)
    params = dict(src.params, normal_tex=tex, bump_scale=scale, normalmap=False)
    return dataclasses.replace(src, params=params, id=node.attrs.get("id", ""), loc=node.loc)


@bsdf_modifier
def pack(b, m, pool):
    if "normal_tex" in b.params:
        m["tex_normal"] = pool.texture(b.params["normal_tex"])
        m["bump_scale"] = b.params.get("bump_scale", 1.0)
        if b.params["normalmap"]:
            m["flags"] = m["flags"] | pool.MAT_NORMALMAP
