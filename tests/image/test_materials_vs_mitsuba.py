"""mltcl path tracer vs a Mitsuba 3 reference for the rough-conductor and plastic BSDFs.

Scene tests/data/scenes/materials.xml (Cornell box, GGX gold alpha 0.2, Beckmann copper
alpha 0.3, red plastic), reference tests/refs/materials.exr made by
tests/refs/make_materials_ref.py (Mitsuba 3 llvm_ad_rgb, 8192 spp). Measured when written:
Mitsuba itself at 64 spp has relMSE 0.0033 and bias +0.1% against the reference; mltcl at
64 spp had relMSE 0.0038 and bias -0.01% (sphere crops within +-0.6%)."""
import os

import numpy as np
import pytest

import mltcl
from mltcl.imageio import read_image

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "data", "scenes", "materials.xml")
REF = os.path.join(HERE, "..", "refs", "materials.exr")

MAX_BIAS = 0.015            # image mean, all channels pooled
MAX_CROP_BIAS = 0.03        # 30 x 34 pixel crops around each sphere (noise at 64 spp ~0.5%)
MAX_RELMSE = 0.0070         # ~2x the 64-spp Mitsuba noise floor (0.0033)
CROPS = {"left": (78, 112, 15, 45), "middle": (78, 112, 50, 78), "right": (78, 112, 83, 113)}


@pytest.mark.slow
def test_materials_match_mitsuba():
    ref = np.asarray(read_image(REF), np.float64)[..., :3]
    img = np.asarray(mltcl.render(mltcl.load_scene(SCENE), integrator="path", spp=64, seed=7),
                     np.float64)[..., :3]
    assert img.shape == ref.shape
    assert np.all(np.isfinite(img))
    bias = img.mean() / ref.mean() - 1.0
    relmse = float(np.mean((img - ref) ** 2 / (ref * ref + 1e-2)))
    assert abs(bias) < MAX_BIAS, f"image-mean bias {bias:+.4f}"
    assert relmse < MAX_RELMSE, f"relMSE {relmse:.5f}"
    for name, (y0, y1, x0, x1) in CROPS.items():
        b = img[y0:y1, x0:x1].mean() / ref[y0:y1, x0:x1].mean() - 1.0
        assert abs(b) < MAX_CROP_BIAS, f"{name} sphere crop bias {b:+.4f}"
