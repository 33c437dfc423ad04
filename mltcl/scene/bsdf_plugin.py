"""What a BSDF plug-in declares, and the helpers its builder and packing share.

A BSDF is one kernel header (``kernels/scene/bsdf_<name>.h``: ``<name>_sample`` and, when
it has a non-delta lobe, ``<name>_eval``; kernels/scene/bsdf.h gives the signatures) and one
module ``mltcl/scene/bsdfs/<name>.py`` that holds its XML builder (``@builder("bsdf", ...)``)
and its declaration::

    @bsdf_plugin("diffuse", code=0, header="scene/bsdf_diffuse.h")
    def pack(b, m, pool):                 # Bsdf -> the Material record m
        m["c0"], m["tex0"] = pool.spectrum(b.reflectance, 0.5)

The package ``mltcl.scene.bsdfs`` imports every module in its folder; the declarations
give the kernel's type codes and its dispatch (:func:`dispatch_header`, the generated
``scene/bsdf_dispatch.h``), and ``mltcl.compile`` packs each Bsdf through its plug-in.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Dict

import numpy as np

from mltcl.device.constants import MICROFACET

from .nodes import PY_VALUE_TAG, scene_error
from .tables import IOR_TABLE
from .types import Bsdf, Texture


@dataclass(frozen=True)
class BsdfPlugin:
    name: str             # the Mitsuba type (Bsdf.kind) and the kernel functions' prefix
    code: int             # Material.type, MLT_BSDF_<NAME>
    header: str           # kernels-relative header
    pack: Callable        # pack(bsdf, material_record, pool)
    all_delta: bool       # every lobe a delta: no <name>_eval, no connections or NEE
    composite: bool       # made of other Materials (sub0, sub1), which it evaluates through
                          # bsdf_eval_leaf / bsdf_sample_leaf (no composite of composites)


BSDF_PLUGINS: Dict[str, BsdfPlugin] = {}
#: what wrappers of any BSDF (mask, ...) add to its Material: modifier(bsdf, record, pool)
BSDF_MODIFIERS: list = []


def bsdf_modifier(fn):
    """Declare a packing step that every Material goes through after its type's packing."""
    BSDF_MODIFIERS.append(fn)
    return fn


def bsdf_plugin(name: str, code: int, header: str, all_delta: bool = False, composite: bool = False):
    """Declare BSDF ``name`` with the decorated packing function."""
    def register(pack):
        assert name not in BSDF_PLUGINS, f"two declarations of bsdf {name!r}"
        assert all(p.code != code for p in BSDF_PLUGINS.values()), f"bsdf code {code} used twice"
        assert 0 <= code < 32, "MLT_BSDF_ALL_DELTA is a 32-bit mask"
        BSDF_PLUGINS[name] = BsdfPlugin(name, code, header, pack, all_delta, composite)
        return pack
    return register


def _switches(plugins, suffix, fallback_eval, fallback_sample):
    """bsdf_eval_<suffix> / bsdf_sample_<suffix>: a switch over ``plugins``."""
    out = [f"MLT_INLINE float3 bsdf_eval_{suffix}(const SceneData* sc, __global const Material* m, float2 uv,",
           "                                 float3 wi, float3 wo, uint mode, float* pdf_fwd, float* pdf_rev)",
           "{", "    switch (m->type) {"]
    for p in plugins:
        if not p.all_delta:
            out.append(f"    case MLT_BSDF_{p.name.upper()}: return {p.name}_eval(sc, m, uv, wi, wo, mode, pdf_fwd, pdf_rev);")
    out += ["    default: " + fallback_eval, "    }", "}", "",
            f"MLT_INLINE BsdfSample bsdf_sample_{suffix}(const SceneData* sc, __global const Material* m, float2 uv,",
            "                                       float3 wi, float u_lobe, float2 u)",
            "{", "    switch (m->type) {"]
    for p in plugins:
        out.append(f"    case MLT_BSDF_{p.name.upper()}: return {p.name}_sample(sc, m, uv, wi, u_lobe, u);")
    out += ["    default: " + fallback_sample, "    }", "}", ""]
    return out


def dispatch_header() -> str:
    """scene/bsdf_dispatch.h: the type codes, the all-delta mask, every BSDF header and the
    switches of bsdf_eval_dispatch / bsdf_sample_dispatch (kernels/scene/bsdf.h): the leaf
    types' (bsdf_eval_leaf, bsdf_sample_leaf), then the composites' headers, which use them."""
    plugins = sorted(BSDF_PLUGINS.values(), key=lambda p: p.code)
    leaves = [p for p in plugins if not p.composite]
    composites = [p for p in plugins if p.composite]
    w = max(len(p.name) for p in plugins)
    out = ["/* GENERATED from mltcl/scene/bsdfs/ (mltcl/scene/bsdf_plugin.py) at kernel assembly. */",
           "#ifndef MLT_BSDF_DISPATCH_H", "#define MLT_BSDF_DISPATCH_H", "",
           "/* Material.type */"]
    out += [f"#define MLT_BSDF_{p.name.upper():<{w}} {p.code}u" for p in plugins]
    mask = " | ".join(f"(1u << MLT_BSDF_{p.name.upper()})" for p in plugins if p.all_delta) or "0u"
    out += ["", "/* types whose every lobe is a delta */", f"#define MLT_BSDF_ALL_DELTA ({mask})", ""]
    out += [f'#include "{p.header}"' for p in leaves] + [""]
    out += _switches(leaves, "leaf",
                     "bsdf_set_pdfs(pdf_fwd, pdf_rev, 0.0f, 0.0f); return (float3)(0.0f);   /* delta lobes */",
                     "return bsdf_sample_none();")
    out += [f'#include "{p.header}"' for p in composites] + [""]
    out += _switches(composites, "dispatch",
                     "return bsdf_eval_leaf(sc, m, uv, wi, wo, mode, pdf_fwd, pdf_rev);",
                     "return bsdf_sample_leaf(sc, m, uv, wi, u_lobe, u);")
    out += ["#endif", ""]
    return "\n".join(out)


# ----------------------------------------------------------------------------- builder helpers
def new_bsdf(node) -> Bsdf:
    return Bsdf(kind=node.attrs["type"], id=node.attrs.get("id", ""), loc=node.loc)


def wrapped_bsdf(ld, node, p):
    """The one nested (or referenced) bsdf of a wrapper element, and its element."""
    inner = p.nested
    if len(inner) != 1:
        raise scene_error(node, f"{node.what}: must wrap exactly one nested <bsdf> (found {len(inner)})")
    c = inner[0]
    if c.tag == "ref":
        idx, _ = ld.resolve(c, ("bsdf",))
        return ld.scene.bsdfs[idx], c
    return ld.build(c), c


def color_extremes(v):
    """(max over texels and channels, mean RGB over texels) of a colour or texture."""
    if isinstance(v, Texture):
        px = (np.stack([v.color0, v.color1]) if v.kind == "checkerboard" else np.asarray(v.data)).reshape(-1, 3)
        return px.max(axis=0), px.mean(axis=0)
    v = np.asarray(v, float)
    return v, v


def color_scaled(v, s):
    """A colour or texture times s."""
    if isinstance(v, Texture):
        if v.kind == "checkerboard":
            return dataclasses.replace(v, color0=np.asarray(v.color0) * s, color1=np.asarray(v.color1) * s)
        return dataclasses.replace(v, data=(np.asarray(v.data) * s).astype(np.float32))
    return np.asarray(v, float) * s


def spectrum_or_texture(ld, p, name, default):
    """A reflectance: a colour (default: ``default``), a nested named ``<texture>``, a
    ``<ref>`` to one, or (dict form) a Texture object."""
    c = p.props.get(name)
    if c is None:
        return p.color(name, default)
    if c.tag == "texture":
        return ld.build(c)
    if c.tag == "ref":
        val, _ = ld.resolve(c, ("texture",))
        return val
    if c.tag == PY_VALUE_TAG and isinstance(c.py, Texture):
        return c.py
    return p.color(name, default)


def ior(p, name, default):
    """An index of refraction: a positive number or a name from IOR_TABLE (any case);
    ``default`` is a table name."""
    c = p.props.get(name)
    if c is None:
        return IOR_TABLE[default]
    if c.tag == "string" or (c.tag == PY_VALUE_TAG and isinstance(c.py, str)):
        s = p.string(name, default)
        if s.lower() not in IOR_TABLE:
            raise scene_error(c, f'{p.what}: unknown {name} material "{s}"; known: '
                                 + ", ".join(sorted(IOR_TABLE)))
        return IOR_TABLE[s.lower()]
    return p.float(name, IOR_TABLE[default], positive=True)


def scalar_texture(t: Texture) -> Texture:
    """A texture read as one number (an opacity, a roughness) as Mitsuba 3 reads it
    (Texture::eval_1): the same, except that Mitsuba 3's checkerboard eval_1 gives color1
    where its eval gives color0 and the reverse (measured: Mitsuba 3.9.1, uv (0.25, 0.25):
    eval 0.1 = color0, eval_1 0.9 = color1), so a checkerboard's colours are swapped."""
    if t.kind == "checkerboard":
        return dataclasses.replace(t, color0=t.color1, color1=t.color0)
    return t


def microfacet_props(ld, node, p, b):
    """The microfacet BSDFs' roughness: ``distribution``, ``alpha`` (a number or a texture)
    or ``alpha_u``/``alpha_v`` (anisotropic), ``sample_visible`` (accepted: GGX always
    samples visible normals, Beckmann its distribution)."""
    # Mitsuba 0.6's Ashikhmin-Shirley ("as") only as 0.6 had it: a roughconductor's, in a 0.5/0.6 file
    allowed = ("beckmann", "ggx", "as") if node.legacy and b.kind == "roughconductor" else ("beckmann", "ggx")
    b.distribution = p.string("distribution", b.distribution, allowed)
    p.bool("sample_visible", True)
    if p.has("alpha_u") or p.has("alpha_v"):
        if p.has("alpha"):
            raise scene_error(p.node_of("alpha"), f"{node.what}: give alpha or alpha_u/alpha_v, not both")
        for name in ("alpha_u", "alpha_v"):
            if p.has(name) and p.props[name].tag in ("texture", "ref"):
                raise scene_error(p.node_of(name), f"{node.what}: a textured {name} is not supported "
                                                    "(a textured isotropic alpha is)")
        b.alpha = p.float("alpha_u", b.alpha, minimum=0.0)
        b.alpha_v = p.float("alpha_v", b.alpha, minimum=0.0)
    elif p.has("alpha") and (p.props["alpha"].tag in ("texture", "ref")
                             or (p.props["alpha"].tag == PY_VALUE_TAG and isinstance(p.props["alpha"].py, Texture))):
        b.alpha = spectrum_or_texture(ld, p, "alpha", b.alpha)
    else:
        b.alpha = p.float("alpha", b.alpha, minimum=0.0)
    return b


microfacet_props.PROPS = ("distribution", "alpha", "alpha_u", "alpha_v", "sample_visible")


def pack_microfacet(b, m, pool):
    """alpha, alpha_v (or tex_alpha), distribution; roughness at least 1e-4, as Mitsuba
    clamps it."""
    if isinstance(b.alpha, Texture):
        m["alpha"] = m["alpha_v"] = 0.0
        m["tex_alpha"] = pool.texture(scalar_texture(b.alpha))
    else:
        m["alpha"] = max(b.alpha, 1e-4)
        m["alpha_v"] = max(b.alpha if b.alpha_v is None else b.alpha_v, 1e-4)
    m["distribution"] = MICROFACET[b.distribution]


def fresnel_diffuse_reflectance(eta: float, n: int = 4096) -> float:
    """Hemispherical average of the dielectric Fresnel reflectance, 2 * int F(mu) mu dmu,
    by midpoint quadrature (Mitsuba approximates the same integral with fitted formulas)."""
    mu = (np.arange(n) + 0.5) / n
    sin_t2 = (1.0 - mu * mu) / (eta * eta)
    cos_t = np.sqrt(np.clip(1.0 - sin_t2, 0.0, 1.0))
    rs = (mu - eta * cos_t) / (mu + eta * cos_t)
    rp = (eta * mu - cos_t) / (eta * mu + cos_t)
    F = np.where(sin_t2 >= 1.0, 1.0, 0.5 * (rs * rs + rp * rp))
    return float(2.0 * np.mean(F * mu))
