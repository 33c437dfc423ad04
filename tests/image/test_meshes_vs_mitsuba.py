"""Smooth meshes shade as in Mitsuba 3: file normals (PLY nx ny nz, OBJ vn), normals
recomputed when the file has none, flat shading with face_normals.

Scenes tests/data/scenes/meshes/*.xml (a lumpy sphere of 5120 faces from make_meshes.py
there, in a small room), references tests/refs/meshes/<scene>.exr and the mesh region
<scene>.mask.npy by `tests/refs/features/make_refs.py --set meshes` (Mitsuba 3.9.1,
llvm_ad_rgb, 16384 spp). Mitsuba is not needed at run time.

  ply_normals    copper (GGX), binary PLY with vertex normals (the surface's true normals)
  ply_bare       the same mesh, PLY without normals: recomputed (angle-weighted)
  obj_normals    smooth plastic, OBJ with vt + vn
  obj_bare       gold (Beckmann), OBJ with vt and no vn: recomputed on the seam-split vertices
  face_normals   the PLY with normals and face_normals=true: flat

Per scene, over the whole image and in the mesh region alike: the mean within MAX_BIAS of
the reference, or BIAS_SE standard errors where wider, and relMSE at SPP at
most RELMSE_FACTOR x Mitsuba's own relMSE at SPP against the same reference (MI_RELMSE).
Shading the wrong normals (flat for smooth, or recomputed for the file's) moves the
highlights: relMSE in the mesh region grows by a factor of 10 or more.
"""
import os

import numpy as np
import pytest

import mltcl
from mltcl.imageio import read_image

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.join(HERE, "..", "data", "scenes", "meshes")
REFS = os.path.join(HERE, "..", "refs", "meshes")

SPP = 1024
SEED = 11
# Mitsuba 3 llvm_ad_rgb at 1024 spp (seed 100003) against the 16384-spp references,
# (whole image, mesh region): printed by `make_refs.py --set meshes --noise-spp 1024`
MI_RELMSE = {
    "face_normals": (0.00060, 0.00078),
    "obj_bare": (0.00051, 0.00073),
    "obj_normals": (0.00032, 0.00053),
    "ply_bare": (0.00056, 0.00065),
    "ply_normals": (0.00056, 0.00068),
}
RELMSE_FACTOR = 1.3
# The mean of one 1024-spp render is noisy: its standard error in the mesh region is
# 0.12-0.27% here (Mitsuba's own 1024-spp renders are off by up to 0.22% there). The mean
# must be within MAX_BIAS, or within BIAS_SE standard errors where that is wider.
MAX_BIAS = 0.002
BIAS_SE = 3.0


def relmse(x, r):
    return (x - r) ** 2 / (r * r + 1e-2)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(MI_RELMSE))
def test_mesh_scene_matches_mitsuba(name):
    ref = np.asarray(read_image(os.path.join(REFS, name + ".exr")), np.float64)[..., :3]
    mask = np.load(os.path.join(REFS, name + ".mask.npy"))
    assert mask.shape == ref.shape[:2] and mask.sum() > 1000
    img = np.asarray(mltcl.render(os.path.join(SCENES, name + ".xml"), integrator="path",
                                  spp=SPP, seed=SEED), np.float64)[..., :3]
    assert img.shape == ref.shape and np.all(np.isfinite(img))
    err = relmse(img, ref)
    for region, sel, mi_rel in (("image", np.ones(mask.shape, bool), MI_RELMSE[name][0]),
                                ("mesh", mask, MI_RELMSE[name][1])):
        bias = img[sel].mean() / ref[sel].mean() - 1.0
        se = np.sqrt(np.mean((img[sel] - ref[sel]) ** 2) / sel.sum()) / ref[sel].mean()
        tol = max(MAX_BIAS, BIAS_SE * se)
        assert abs(bias) < tol, f"{name} ({region}): mean off by {bias:+.4%} (SE {se:.4%}, tolerance {tol:.4%})"
        rel = float(err[sel].mean())
        assert rel <= RELMSE_FACTOR * mi_rel, \
            f"{name} ({region}): relMSE {rel:.5f} > {RELMSE_FACTOR} x Mitsuba's {mi_rel:.5f}"
