#!/usr/bin/env python3
"""Generate the small assets of the feature scenes (run once; outputs are committed):
tex.png (8x8 sRGB colour ramp), env.exr (64x32 lat-long sky with a smooth sun blob),
quad.obj (a bent 2x2 quad strip with uvs and normals), wedge.serialized (below)."""
import os
import numpy as np
import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))

def write(path, img, fmt):
    spec = oiio.ImageSpec(img.shape[1], img.shape[0], img.shape[2], fmt)
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(img)
    out.close()

# texture: 8x8, smooth-ish colour ramp with a dark diagonal, 8-bit sRGB
y, x = np.mgrid[0:8, 0:8]
tex = np.stack([x / 7.0, y / 7.0, 0.3 + 0.5 * ((x + y) % 2)], -1) * 0.9 + 0.05
write(os.path.join(HERE, "tex.png"), np.round(tex * 255).astype(np.uint8), oiio.UINT8)

# envmap 64x32: sky gradient + smooth bright blob (sigma ~ 2.5 texels)
H, W = 32, 64
v, u = np.mgrid[0:H, 0:W]
sky = np.stack([0.3 + 0.2 * (v / H), 0.4 + 0.1 * (v / H), 0.6 - 0.3 * (v / H)], -1)
d2 = (u - 20.0) ** 2 + (v - 9.0) ** 2
blob = 40.0 * np.exp(-d2 / (2 * 2.5 ** 2))
env = sky + blob[..., None] * np.array([1.0, 0.85, 0.6])
write(os.path.join(HERE, "env.exr"), env.astype(np.float32), oiio.FLOAT)

# OBJ: a folded strip of 3 quads (uv 0..1 across), per-vertex normals
xs = np.array([-1.0, -0.33, 0.33, 1.0])
zs = np.array([0.0, -0.4, -0.4, 0.0])
lines = []
for i in range(4):
    for yy in (-1.0, 1.0):
        lines.append(f"v {xs[i]:.4f} {yy:.4f} {zs[i]:.4f}")
for i in range(4):
    for yy in (0.0, 1.0):
        lines.append(f"vt {i / 3:.4f} {yy:.4f}")
lines.append("vn 0 0 1")
for i in range(3):
    a, b, c, d = 2 * i + 1, 2 * i + 3, 2 * i + 4, 2 * i + 2
    lines.append(f"f {a}/{a}/1 {b}/{b}/1 {c}/{c}/1 {d}/{d}/1")
open(os.path.join(HERE, "quad.obj"), "w").write("\n".join(lines) + "\n")

# wedge.serialized: two meshes (Mitsuba's serialized format, tests/unit/serialized_writer.py):
# 0 a unit quad with normals and uvs, 1 a wedge (a triangular prism, float64, no normals:
# they are recomputed); the scenes use shape_index 1
import sys  # noqa: E402
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "unit"))
from serialized_writer import write_serialized  # noqa: E402
quad = dict(v=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], f=[[0, 1, 2], [2, 3, 0]], n=[[0, 0, 1]] * 4,
            uv=[[0, 0], [1, 0], [1, 1], [0, 1]], name="quad")
wv = [[-0.5, 0, -0.4], [0.5, 0, -0.4], [0, 0.7, -0.4], [-0.5, 0, 0.4], [0.5, 0, 0.4], [0, 0.7, 0.4]]
wf = [[0, 2, 1], [3, 4, 5], [0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3], [2, 3, 5]]
write_serialized(os.path.join(HERE, "wedge.serialized"), [quad, dict(v=wv, f=wf, double=True, name="wedge")])
