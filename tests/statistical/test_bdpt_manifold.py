"""BDPT with manifold next-event estimation (manifold_nee, kernels/integrators/bdpt_manifold.h):
its image means match the references and plain BDPT's on the scenes lit through glass, its
weighted strategy images still add up to the image, and it pays where the camera path is
BDPT's only way to the light through the glass. Seeds are fixed; each bound is stated next
to its assertion."""
import os

import numpy as np
import pytest

import mltcl
from mltcl.imageio import read_image
from stats import REFS, ROOT, block_mean, check_strategy_images

RES, R = 64, 4


def scene(name, **options):
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", f"{name}.xml"))
    sc.camera.width = sc.camera.height = RES
    sc.defaults.options.update(options)
    return sc


def relmse(x, ref):
    return float(np.mean((x - ref) ** 2 / (ref ** 2 + 1e-2)))


# (scene, spp, relMSE of bdpt + manifold_nee over plain bdpt's at the same spp: at most)
# measured at 64 x 64, 4 seeds (64 spp; glass-lamp 16): glass-ball 0.46, glass-enclosed 0.16,
# glass-lamp 0.49 (where light tracing had most of the weight: the power heuristic over all
# strategies and the manifold one, docs/manifold.md)
CASES = [("glass-ball", 64, 0.6), ("glass-enclosed", 64, 0.3), ("glass-lamp", 16, 0.7)]


@pytest.mark.parametrize("name,spp,gain", CASES)
def test_bdpt_manifold_nee_matches_reference_and_plain_bdpt(device, name, spp, gain):
    ref = read_image(os.path.join(REFS, f"{name}.exr")).astype(np.float64)[..., :3]
    ref_small = block_mean(ref, ref.shape[0] // RES)
    sc = scene(name)
    plain, mnee = [], []
    for r in range(R):
        plain.append(np.asarray(mltcl.render(sc, integrator="bdpt", spp=spp, seed=30 + r, device=device),
                                np.float64)[..., :3])
        mnee.append(np.asarray(mltcl.render(sc, integrator="bdpt", spp=spp, seed=30 + r, device=device,
                                            manifold_nee=True), np.float64)[..., :3])
    assert all(np.isfinite(x).all() and (x >= 0).all() for x in mnee)
    bias = np.array([x.mean() for x in mnee]) / ref.mean() - 1
    se = bias.std(ddof=1) / np.sqrt(R)
    info = f"{name}: bias per seed {np.round(bias, 4)} (SE of the mean {se:.4f})"
    # the replicate mean's SE is 0.1-0.3% here: the 1% bound fails a factor 1.05 by >15 SE
    assert se < 0.004, info
    assert abs(bias.mean()) < 0.01, info
    # the same random numbers as plain BDPT: the paired difference of the image means has
    # expectation 0 exactly when every path's weights sum to 1 (measured SE 0.07-0.2%)
    d = np.array([(m.mean() - p.mean()) / ref.mean() for m, p in zip(mnee, plain)])
    se_d = d.std(ddof=1) / np.sqrt(R)
    assert abs(d.mean()) < max(4 * se_d, 1e-4) and abs(d.mean()) < 0.01, f"{info}; paired differences {np.round(d, 5)}"
    rm = np.mean([relmse(x, ref_small) for x in mnee])
    rp = np.mean([relmse(x, ref_small) for x in plain])
    assert rm <= gain * rp, f"{info}; relMSE {rm:.4g} vs plain bdpt {rp:.4g} (bound {gain} x)"


def test_weighted_strategy_images_sum_to_the_image_with_manifold_nee(device, tmp_path):
    # the manifold strategy is recorded with s = 1's images (weighted and unweighted); the
    # weighted images add up to the bdpt image, and each unweighted one carries at least its
    # weighted share (max_depth 4: every strategy is imaged; glass-ball's chains of 2
    # refractions from the first camera vertex have 4 segments)
    sc = scene("glass-ball", max_depth=4)
    sc.camera.width = sc.camera.height = 32
    res = mltcl.render(sc, integrator="bdpt", spp=4, seed=5, device=device, manifold_nee=True,
                       strategies=str(tmp_path), return_result=True)
    check_strategy_images(tmp_path, res.image)
    # the manifold strategy made some of s = 1's length-4 image: without it, (1, 4) of
    # glass-ball sees no light through the ball's two refractions
    plain = mltcl.render(sc, integrator="bdpt", spp=4, seed=5, device=device, strategies=str(tmp_path / "plain"),
                         return_result=True)
    assert plain.stats["strategy_images"] == res.stats["strategy_images"]
    s1 = read_image(str(tmp_path / "bdpt_s1_t4_unweighted.exr")).astype(np.float64).sum()
    s1_plain = read_image(str(tmp_path / "plain" / "bdpt_s1_t4_unweighted.exr")).astype(np.float64).sum()
    assert s1 > 1.05 * s1_plain, (s1, s1_plain)


def test_manifold_nee_changes_nothing_without_glass(device):
    # cbox has no dielectric: no seed chain exists, every BDPT weight is divided by 1 + 0, and
    # the image is bit for bit plain BDPT's (the manifold strategy draws no random numbers)
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "cbox.xml"))
    sc.camera.width = sc.camera.height = 32
    a = mltcl.render(sc, integrator="bdpt", spp=4, seed=3, device=device)
    b = mltcl.render(sc, integrator="bdpt", spp=4, seed=3, device=device, manifold_nee=True)
    assert np.array_equal(a, b)
