"""``<texture>``: bitmap images and the checkerboard, each with a ``to_uv`` transform.

A texture stands wherever a bsdf takes a reflectance (``build_bsdf.spectrum_or_texture``):
nested with a ``name``, or referenced with ``<ref name=... id=...>``.
"""
from __future__ import annotations

import numpy as np

from .images import image_path, load_rgb_image
from .registry import builder
from .types import Texture

_BITMAP_FILTERS = ("bilinear", "nearest")
_BITMAP_WRAP_MODES = ("repeat", "clamp", "mirror")


def _texture(node, p) -> Texture:
    """A Texture of the element's kind with its ``to_uv``: the 2D affine part of the
    4x4 transform (rows and columns x, y and the translation)."""
    tex = Texture(kind=node.attrs["type"], loc=node.loc)
    M = p.transform("to_uv")
    if M is not None:
        tex.to_uv = M[np.ix_([0, 1, 3], [0, 1, 3])].copy()
    return tex


@builder("texture", "bitmap", props=("filename", "filter_type", "wrap_mode", "raw", "to_uv"))
def build_bitmap(ld, node, p):
    tex = _texture(node, p)
    path = image_path(node, p)
    tex.filter_type = p.string("filter_type", tex.filter_type, _BITMAP_FILTERS)
    tex.wrap_mode = p.string("wrap_mode", tex.wrap_mode, _BITMAP_WRAP_MODES)
    raw = p.bool("raw", False)
    p.check()
    tex.data = load_rgb_image(path, raw, p.node_of("filename"), node.what)
    return tex


@builder("texture", "checkerboard", props=("color0", "color1", "to_uv"))
def build_checkerboard(ld, node, p):
    tex = _texture(node, p)
    tex.color0 = p.color("color0", tex.color0)
    tex.color1 = p.color("color1", tex.color1)
    p.check()
    return tex
