"""The BSDF plug-ins in every integrator against Mitsuba 3.

Scenes tests/data/scenes/bsdfs/<name>.xml (the Cornell box of box.xml plus objects made of
the BSDF <name>), references tests/refs/bsdfs/<name>.exr and Mitsuba's own noise at
NOISE_SPP samples (<name>.json), both made by tests/refs/bsdfs/make_refs.py (Mitsuba 3
llvm_ad_rgb path tracer). Mitsuba is not needed at run time.

  path                every scene, at the reference's noise spp: relMSE at most
                      RELMSE_FACTOR x Mitsuba's own at the same spp, image mean within MAX_BIAS
  bdpt, pssmlt,       scene ``all`` (every new BSDF together) at half resolution (the
  mmlt, mlt           reference box-filtered 2 x 2, which a box pixel filter makes the same
                      expectation): image mean within MAX_BIAS (mmlt: MEAN_BOUND, below)
"""
import glob
import json
import os

import numpy as np
import pytest

import mltcl
from mltcl.imageio import read_image

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.join(HERE, "..", "data", "scenes", "bsdfs")
REFS = os.path.join(HERE, "..", "refs", "bsdfs")
NAMES = sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(REFS, "*.json")))

SEED = 7
RELMSE_FACTOR = 1.3
MAX_BIAS = 0.01
# the other integrators at half resolution: mutations (samples) per pixel and settings
# that keep the image mean's own noise well below MAX_BIAS (measured when written)
OTHERS = {
    "bdpt": dict(spp=32),
    "pssmlt": dict(spp=128, bootstrap=1 << 21),
    "mmlt": dict(spp=128, bootstrap=1 << 21, direct_spp=256),
    "mlt": dict(spp=256, bootstrap=1 << 21),
}
# mmlt's image mean is its b (which the chains' splats sum to exactly) plus the part of one
# segment it renders apart at direct_spp, 54% of this scene's mean (the emitter seen
# directly): neither shrinks with more mutations. At the settings above the mean's standard
# deviation over seeds 7..14 is 0.56% (mean -0.07%; at direct_spp 16: 1.08%), so its bound
# is 3.5 of those: a factor 1.05 is still 5 of them outside it.
MEAN_BOUND = {"mmlt": 0.02}


def _relmse(x, r):
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def _ref(name):
    with open(os.path.join(REFS, name + ".json")) as fh:
        info = json.load(fh)
    return np.asarray(read_image(os.path.join(REFS, name + ".exr")), np.float64)[..., :3], info


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_path_matches_mitsuba(name):
    ref, info = _ref(name)
    img = np.asarray(mltcl.render(mltcl.load_scene(os.path.join(SCENES, name + ".xml")), integrator="path",
                                  spp=info["noise_spp"], seed=SEED), np.float64)[..., :3]
    assert img.shape == ref.shape and np.all(np.isfinite(img))
    bias = img.mean() / ref.mean() - 1.0
    e = _relmse(img, ref)
    assert abs(bias) < MAX_BIAS, f"{name}: image-mean bias {bias:+.4f}"
    assert e < RELMSE_FACTOR * info["relmse"], f"{name}: relMSE {e:.5f}, Mitsuba's {info['relmse']:.5f}"


@pytest.mark.slow
@pytest.mark.parametrize("integrator", sorted(OTHERS))
@pytest.mark.parametrize("name", ["all"])
def test_other_integrators_mean(name, integrator):
    ref, _ = _ref(name)
    ref = ref.reshape(ref.shape[0] // 2, 2, ref.shape[1] // 2, 2, 3).mean(axis=(1, 3))
    scene = mltcl.load_scene(os.path.join(SCENES, name + ".xml"))
    scene.camera.width //= 2
    scene.camera.height //= 2
    img = np.asarray(mltcl.render(scene, integrator=integrator, seed=SEED, **OTHERS[integrator]),
                     np.float64)[..., :3]
    assert img.shape == ref.shape and np.all(np.isfinite(img))
    bias = img.mean() / ref.mean() - 1.0
    bound = MEAN_BOUND.get(integrator, MAX_BIAS)
    assert abs(bias) < bound, f"{name} {integrator}: image-mean bias {bias:+.4f}"
