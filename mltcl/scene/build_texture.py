"""``<texture>``: bitmap images and the checkerboard, each with a ``to_uv`` transform.

A texture stands wherever a bsdf takes a reflectance (``build_bsdf.spectrum_or_texture``):
nested with a ``name``, or referenced with ``<ref name=... id=...>``.
"""
from __future__ import annotations

import numpy as np

from .images import image_path, load_rgb_image
from .nodes import scene_error
from .registry import builder
from .types import Texture
from .values import check_magnitude

_BITMAP_FILTERS = ("bilinear", "nearest")
#: Mitsuba 0.6's mipmapped filters: the lookups here are not mipmapped (no ray footprints),
#: so they read as bilinear, the nearest filter mltcl has, noted as such
_MIPMAP_FILTERS = ("trilinear", "ewa")
_BITMAP_WRAP_MODES = ("repeat", "clamp", "mirror")


def _texture(node, p) -> Texture:
    """A Texture of the element's kind with its ``to_uv``: the 2D affine part of the
    4x4 transform (rows and columns x, y and the translation)."""
    tex = Texture(kind=node.attrs["type"], loc=node.loc)
    M = p.transform("to_uv")
    if M is not None:
        tex.to_uv = M[np.ix_([0, 1, 3], [0, 1, 3])].copy()
        check_magnitude(p.node_of("to_uv"), node.what, "to_uv", tex.to_uv)
    return tex


@builder("texture", "bitmap", props=("filename", "filter_type", "wrap_mode", "raw", "to_uv",
                                     "wrap_mode_u", "wrap_mode_v", "max_anisotropy", "gamma"))
def build_bitmap(ld, node, p):
    """A bitmap; Mitsuba 0.6's ``filter_type`` trilinear/ewa read as bilinear and its
    ``max_anisotropy`` is ignored (both noted), ``wrap_mode_u``/``wrap_mode_v`` must agree,
    ``gamma`` 1 reads the file raw and -1 (sRGB) is the default."""
    tex = _texture(node, p)
    w = node.what
    path = image_path(node, p)
    f = p.string("filter_type", tex.filter_type, _BITMAP_FILTERS + _MIPMAP_FILTERS)
    if f in _MIPMAP_FILTERS:
        ld.ignored(p.node_of("filter_type"), f'{w}: filter_type "{f}" read as "bilinear" (no mipmaps)')
        f = "bilinear"
    tex.filter_type = f
    tex.wrap_mode = p.string("wrap_mode", tex.wrap_mode, _BITMAP_WRAP_MODES)
    uv_modes = [p.string(n, None, _BITMAP_WRAP_MODES) for n in ("wrap_mode_u", "wrap_mode_v")]
    given = [m for m in uv_modes if m is not None]
    if given:
        if p.has("wrap_mode") or len(set(given)) != 1 or len(given) != 2:
            raise scene_error(p.node_of("wrap_mode_v" if p.has("wrap_mode_v") else "wrap_mode_u"),
                              f"{w}: wrap_mode_u and wrap_mode_v must be given together and agree "
                              f"(one wrap mode for both axes), without wrap_mode")
        tex.wrap_mode = given[0]
    if p.float("max_anisotropy", None) is not None:
        ld.ignored(p.node_of("max_anisotropy"), f"{w}: max_anisotropy ignored (no mipmaps)")
    raw = p.bool("raw", False)
    gamma = p.float("gamma", None)
    if gamma is not None and gamma not in (1.0, -1.0):
        raise scene_error(p.node_of("gamma"), f"{w}: gamma {gamma:g} is not supported: 1 (raw values) or "
                                              f"-1 (sRGB, the default)")
    raw = raw or gamma == 1.0
    p.check()
    tex.data = load_rgb_image(path, raw, p.node_of("filename"), w)
    return tex


@builder("texture", "checkerboard", props=("color0", "color1", "to_uv"))
def build_checkerboard(ld, node, p):
    tex = _texture(node, p)
    tex.color0 = p.color("color0", tex.color0)
    tex.color1 = p.color("color1", tex.color1)
    p.check()
    return tex
