"""Shared host/kernel structs, declared once.

Each struct is a list of (field, ctype, count) with 4-byte scalars only (float, uint, int),
so the C layout is plain: no padding surprises, no float3, no bool. ``Struct.dtype`` is the
numpy dtype the host fills; ``generate_header()`` writes ``kernels/common/types.h``; the
device probe test (tests/unit/test_layout.py) checks sizeof/offsetof on each device.

    python -m mltcl.device.layout      # rewrite kernels/common/types.h
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from mltcl.device.paths import KERNELS_DIR

_NP = {"float": np.float32, "uint": np.uint32, "int": np.int32}

#: start alignment of host arrays a CPU device may read in place (Device.buffer(share=True)):
#: OpenCL's largest built-in type (long16), the CL_DEVICE_MEM_BASE_ADDR_ALIGN of PoCL's CPU
#: device; numpy aligns to 16 bytes only, and the kernels load float8 / float16 values
HOST_ALIGN = 128


def _aligned(shape, dtype, alloc) -> np.ndarray:
    dt = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dt.itemsize
    raw = alloc(nbytes + HOST_ALIGN, np.uint8)
    off = -raw.ctypes.data % HOST_ALIGN
    return raw[off:off + nbytes].view(dt).reshape(shape)


def aligned_empty(shape, dtype) -> np.ndarray:
    """An uninitialised array whose data starts on a HOST_ALIGN boundary."""
    return _aligned(shape, dtype, np.empty)


def aligned_zeros(shape, dtype) -> np.ndarray:
    """:func:`aligned_empty` filled with zeros (calloc'd: pages are zeroed as they are touched)."""
    return _aligned(shape, dtype, np.zeros)


@dataclass
class Struct:
    name: str
    fields: List[Tuple[str, str, int]]   # (name, ctype, count)
    doc: str = ""

    @property
    def dtype(self) -> np.dtype:
        spec = []
        for fname, ctype, count in self.fields:
            spec.append((fname, _NP[ctype], (count,)) if count > 1 else (fname, _NP[ctype]))
        dt = np.dtype(spec, align=False)
        assert dt.itemsize % 16 == 0, f"{self.name}: size {dt.itemsize} is not a multiple of 16"
        return dt

    @property
    def size(self) -> int:
        return self.dtype.itemsize

    def c_decl(self) -> str:
        lines = [f"/* {self.doc} */" if self.doc else "", "typedef struct {"]
        for fname, ctype, count in self.fields:
            lines.append(f"    {ctype} {fname}{f'[{count}]' if count > 1 else ''};")
        lines.append(f"}} {self.name};  /* sizeof == {self.size} */")
        return "\n".join(line for line in lines if line)

    def zeros(self, n: int) -> np.ndarray:
        return aligned_zeros(max(int(n), 0), self.dtype)


def _f(name, n=1):
    return (name, "float", n)


def _u(name, n=1):
    return (name, "uint", n)


CAMERA = Struct("Camera", [
    _f("pos", 3), _f("axis_x", 3), _f("axis_y", 3), _f("axis_z", 3),   # camera frame in world
    _f("tan_half_x"), _f("tan_half_y"),          # image-plane half extents at z = 1
    _f("near_clip"), _f("far_clip"),
    _f("aperture_radius"), _f("focus_distance"),
    _u("width"), _u("height"),
    _f("shutter_open"), _f("shutter_close"),
    _u("hide_emitters"), _u("_pad"),
], "pinhole / thin-lens camera; image x runs along -axis_x (Mitsuba)")

TRI_INFO = Struct("TriInfo", [
    _u("material"), _u("light"), _u("flags"), _u("_pad"),
], "per-triangle: material index, light index or NULL_INDEX, MLT_TRI_* flags")

SPHERE = Struct("Sphere", [
    _f("center", 3), _f("radius"), _f("center1", 3), _u("material"),
    _u("light"), _u("flags"), _u("_pad", 2),
], "analytic sphere; center1 = centre at shutter close (flags & MLT_PRIM_MOVING)")

BVH_NODE = Struct("BvhNode", [
    _f("bmin", 3), _u("left_first"), _f("bmax", 3), _u("count"),
], "leaf: count > 0, prims [left_first, +count); inner: count == 0, children left_first, +1")

#: Wide BVH widths the kernels support (-D MLT_BVH_WIDTH; 2 = the binary BvhNode tree above).
BVH_WIDTHS = (2, 4, 8)
#: Triangles (or spheres) per leaf block: one float4 Moller-Trumbore test covers a block.
TRI_BLOCK = 4
#: wide child encoding (mltcl/accel/wide.py builds it, kernels/geometry/bvh_wide.h reads it)
LEAF_BIT = 0x80000000
BLOCK_MASK = 0x07FFFFFF
LEAF_COUNT_SHIFT = 27
MAX_LEAF_BLOCKS = 16


def _wide_node(width: int) -> Struct:
    return Struct(f"BvhNode{width}", [
        _f("bounds", 6 * width),   # [min_x, max_x, min_y, max_y, min_z, max_z] x width (SoA)
        _u("child", width),
    ], f"{width}-wide node: child bounds as SoA rows (min_x[{width}], max_x[{width}], min_y, max_y, min_z, "
       f"max_z); child: NULL_INDEX empty, bit 31 clear: inner node index, set: leaf, bits 0-26 first "
       f"TriBlock, bits 27-30 block count - 1 (kernels/geometry/bvh_wide.h)")


BVH_NODE4 = _wide_node(4)
BVH_NODE8 = _wide_node(8)

TRI_BLOCK_S = Struct("TriBlock", [
    _f("v", 9 * TRI_BLOCK),
    _u("prim", TRI_BLOCK), _u("flags"), _u("_pad", 3),
], f"{TRI_BLOCK} primitives of a wide-BVH leaf, SoA: v row 3 * k + a holds coordinate a of vertex k "
   f"of each lane (exact float32 vertex positions, so shared edges give the watertight test the same "
   f"numbers); prim: primitive id (NULL_INDEX: empty lane, all zeros); flags bits 0-{TRI_BLOCK - 1}: "
   f"lane is a sphere (geometry zero), bit {TRI_BLOCK}: holds a moving triangle, bits {TRI_BLOCK + 1}-"
   f"{2 * TRI_BLOCK}: lane is a triangle")

MATERIAL = Struct("Material", [
    _u("type"), _u("flags"), _u("tex0"), _u("tex1"),
    _f("c0", 3), _f("c1", 3), _f("c2", 3),
    _f("eta", 3), _f("k", 3),
    _f("ior"), _f("alpha"), _u("distribution"), _f("spec_weight"), _f("fdr_int"),
    _f("alpha_v"), _u("tex_alpha"), _u("tex2"), _f("opacity"), _u("tex_opacity"),
    _u("tex_normal"), _f("bump_scale"), _u("sub0"),
    _u("sub1"), _f("weight"), _u("tex_weight"), _u("_pad"),
], "BSDF parameters, meaning per type in the BSDF's header kernels/scene/bsdf_<type>.h; every tex* "
   "NULL_INDEX unless set; alpha, alpha_v, tex_alpha: microfacet roughness (scene/microfacet.h); "
   "tex2: a BSDF's own table; sub0, sub1, weight, tex_weight: a composite's two Materials and its "
   "mix (blendbsdf); opacity, tex_opacity: Mitsuba's mask, tex_normal, bump_scale: its "
   "bumpmap / normalmap, for every type")

TEXTURE = Struct("Texture", [
    _u("type"), _u("offset"), _u("width"), _u("height"),
    _u("filter"), _u("wrap"), _f("to_uv", 6),
    _f("color0", 3), _f("color1", 3), _f("_pad", 2),
], "bitmap (texels at offset, RGB float) or checkerboard; to_uv: 2x3 affine")

LIGHT = Struct("Light", [
    _u("type"), _u("prim"), _u("env_w"), _u("env_h"), _u("env_tex"), _u("env_cdf"),
    _f("radiance", 3), _f("pos", 3), _f("area"), _f("scale"),
    _f("to_local", 9), _f("cutoff"),
], "area (triangle or sphere), point, spot, directional, constant, envmap; to_local: world->local rotation "
   "(envmap; spot: local +z the axis; directional: local +z the direction of travel); spot: cutoff angle "
   "(radians) and scale = 1 / (cutoff - beam width), the falloff's slope")

PATH_VERTEX = Struct("PathVertexStore", [
    _f("p", 3), _f("ng", 3), _f("ns", 3), _f("wi", 3), _f("beta", 3),
    _f("pdf_fwd"), _f("pdf_rev"), _f("uv", 2),
    _u("type"), _u("material"), _u("light"), _u("flags"), _u("_pad"),
], "a BDPT path vertex as stored in global memory (integrators/path_vertex.h: the private "
   "PathVertex of integrators/bdpt.h, packed; flags bit 0 delta, 1 infinite, 2 on_surface); "
   "per chain or work-item, vertex-major (AoS) or word-major (SoA) by a stride")

STRUCTS = [CAMERA, TRI_INFO, SPHERE, BVH_NODE, BVH_NODE4, BVH_NODE8, TRI_BLOCK_S, MATERIAL, TEXTURE, LIGHT,
           PATH_VERTEX]

#: (name, value, comment) written as #defines into the header
CONSTANTS = [
    ("MLT_TRI_BLOCK", TRI_BLOCK, "primitives per TriBlock"),
    ("MLT_BLOCK_MOVING", 1 << TRI_BLOCK, "TriBlock.flags: the block holds a moving triangle"),
    ("MLT_BLOCK_TRI_SHIFT", TRI_BLOCK + 1, "TriBlock.flags: triangle-lane bits start here"),
    ("MLT_BVH_LEAF_BIT", LEAF_BIT, "wide child: a leaf (else an inner node index)"),
    ("MLT_BVH_BLOCK_MASK", BLOCK_MASK, "wide leaf child: first TriBlock"),
    ("MLT_BVH_LEAF_SHIFT", LEAF_COUNT_SHIFT, "wide leaf child: block count - 1 above this bit"),
    ("MLT_BVH_LEAF_MAXB", MAX_LEAF_BLOCKS, "wide leaf: at most this many blocks"),
    ("MLT_PATH_VERTEX_WORDS", PATH_VERTEX.size // 4, "4-byte words of a PathVertexStore"),
]

BANNER = "/* GENERATED by mltcl/device/layout.py (python -m mltcl.device.layout); do not edit. */\n"


def generate_header() -> str:
    parts = [BANNER, "#ifndef MLT_TYPES_H\n#define MLT_TYPES_H\n"]
    parts.append("\n".join(f"#define {name} {value:#x}u  /* {doc} */" for name, value, doc in CONSTANTS) + "\n")
    for s in STRUCTS:
        parts.append(s.c_decl() + "\n")
    parts.append("#endif\n")
    return "\n".join(parts)


def header_path() -> str:
    return os.path.join(KERNELS_DIR, "common", "types.h")


if __name__ == "__main__":
    with open(header_path(), "w") as fh:
        fh.write(generate_header())
    print("wrote", header_path())
