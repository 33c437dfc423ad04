"""Bidirectional path tracing: its strategy families estimate the same image on their own,
BDPT matches the cbox reference, and bad parameters are errors. Seeds are fixed; each bound
is stated next to its assertion."""
import os

import numpy as np
import pytest

import mltcl
from mltcl.errors import ParameterError
from mltcl.imageio import read_image
from mltcl.scene import load_string
from stats import ROOT, block_mean, check_strategy_images, small_cbox


# strategies alone, unweighted: light tracing (t = 1), next-event estimation (s = 1),
# emitter hitting (s = 0), each an estimator of every path it can sample (hide_emitters:
# paths of one segment, which light tracing cannot reach, are left out of all of them)
# (options, samples per pixel: hitting the small light alone is the noisiest by far)
FAMILIES = {"bdpt": ({}, 16), "light tracing": ({"only_t": 1}, 16), "nee": ({"only_s": 1}, 16),
            "hitting": ({"only_s": 0}, 128)}


def test_strategy_families_estimate_the_same_image(device):
    R, SPP, RES = 6, 16, 32
    means = {}
    sc = small_cbox(RES, hide_emitters=True, max_depth=5)
    for name, (kw, spp) in FAMILIES.items():
        m = [mltcl.render(sc, integrator="bdpt", spp=spp, seed=100 + r, device=device, **kw).mean()
             for r in range(R)]
        means[name] = (np.mean(m), np.std(m, ddof=1) / np.sqrt(R))
    path = [mltcl.render(sc, integrator="path", spp=SPP, seed=200 + r, device=device).mean() for r in range(R)]
    ref, ref_se = np.mean(path), np.std(path, ddof=1) / np.sqrt(R)
    for name, (m, se) in means.items():
        # the replicate means' SEs are 0.2-1% (hitting: heavy-tailed, its SE estimate from
        # 6 runs is itself rough); 5 combined SE, and at most 3% (a factor 1.05 fails)
        tol = min(5 * np.hypot(se, ref_se), 0.03 * ref)
        assert abs(m - ref) < tol, f"{name}: mean {m:.5f} vs path {ref:.5f} (+-{tol:.5f}); {means}"


def test_bdpt_cbox_matches_reference(device, cbox_ref64):
    R = 4
    imgs = np.array([mltcl.render(small_cbox(64), integrator="bdpt", spp=32, seed=40 + r, device=device)
                     for r in range(R)])
    ref = cbox_ref64
    means = imgs.mean((1, 2, 3)) / ref.mean()
    # each run's image mean has a relative SE of ~0.3%; 1% is the bound
    assert abs(means.mean() - 1) < 0.01, means
    # per 16x16-pixel tile: t of the replicate mean against the reference, Sidak-corrected
    # alpha = 0.01 over the 16 tiles with R - 1 = 3 degrees of freedom
    from scipy import stats
    tiles = np.array([block_mean(i, 16).mean(-1) for i in imgs])
    rt = block_mean(ref, 16).mean(-1)
    t = (tiles.mean(0) - rt) / (tiles.std(0, ddof=1) / np.sqrt(R))
    alpha = 1 - (1 - 0.01) ** (1 / t.size)
    assert np.abs(t).max() < stats.t.ppf(1 - alpha / 2, R - 1), np.abs(t).max()
    # and every tile within 3% (the replicate SE of a tile is ~0.5%)
    assert np.abs(tiles.mean(0) / rt - 1).max() < 0.03


def test_bdpt_beats_path_per_sample_on_cbox(device, cbox_ref64):
    # BDPT's MIS over every strategy has less variance per sample than path tracing's two
    # (measured 3.3x lower relMSE at 16 spp on cbox); at least 1.5x here
    sc = small_cbox(64)
    ref = cbox_ref64
    rel = lambda x: float(np.mean((x - ref) ** 2 / (ref ** 2 + 1e-2)))  # noqa: E731
    bd = rel(mltcl.render(sc, integrator="bdpt", spp=16, seed=3, device=device))
    pt = rel(mltcl.render(sc, integrator="path", spp=16, seed=3, device=device))
    assert bd * 1.5 < pt, (bd, pt)


@pytest.mark.parametrize("kw", [dict(only_s=-1), dict(only_t=2.5), dict(only_t=0), dict(only_s=99),
                                dict(max_depth=0), dict(rr_depth=0), dict(spp=0), dict(seed=-1), dict(chains=16)])
def test_bdpt_bad_parameters(device, kw):
    args = dict(integrator="bdpt", spp=1, device=device)
    args.update(kw)
    with pytest.raises(ParameterError) as e:
        mltcl.render(small_cbox(8), **args)
    assert next(iter(kw)) in str(e.value), str(e.value)


def test_every_strategy_of_a_length_sees_the_same_light_through_a_gap(device):
    # ajar at max_depth 3: the light reaches the camera's room through a door opened 7
    # degrees, on paths of 3 segments, with no delta surface on them, so each strategy of
    # that length is a complete estimator on its own. (2, 2) joins the two rooms by a shadow
    # ray grazing the far wall: a ray aimed from a moved origin at an unmoved target hit the
    # target's own plane early and lost 25% of the light before bdpt_visible offset both ends.
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "ajar.xml"))
    sc.camera.width = sc.camera.height = 32
    sc.defaults.options["max_depth"] = 3
    R, SPP = 4, 128
    est = {}
    for s, t in ((1, 3), (2, 2), (3, 1)):
        m = [mltcl.render(sc, integrator="bdpt", spp=SPP, seed=70 + r, device=device, only_s=s, only_t=t).mean()
             for r in range(R)]
        est[(s, t)] = (np.mean(m), np.std(m, ddof=1) / np.sqrt(R))
    ref, ref_se = est[(3, 1)]            # light tracing: the lowest variance here (SE ~2%)
    for k, (m, se) in est.items():
        tol = min(4 * np.hypot(se, ref_se), 0.1 * ref)
        assert abs(m - ref) < tol, f"strategy {k}: {m:.5f} vs light tracing {ref:.5f} (+-{tol:.5f}); {est}"


def test_weighted_strategy_images_sum_to_the_image(device, tmp_path):
    # strategies=DIR writes every strategy of up to 6 segments; with max_depth 4 that is all
    # of them, and their MIS-weighted images add up to the bdpt image (box filter)
    res = mltcl.render(small_cbox(32, max_depth=4), integrator="bdpt", spp=8, seed=5, device=device,
                       strategies=str(tmp_path), return_result=True)
    names = check_strategy_images(tmp_path, res.image)
    # lengths 1..4: (k + 1) strategies each, less (1, 1); weighted and unweighted
    assert len(names) == 2 * (2 + 3 + 4 + 5 - 1) == res.stats["strategy_images"]
    assert "bdpt_s2_t1.exr" in names and "bdpt_s0_t5_unweighted.exr" in names


def test_specular_chains_weighted_toward_light_tracing_on_slit(device):
    # slit: the light is 3 m outside a narrow slit and a glass sphere stands in its fan, so
    # the light's reflections in the sphere (E D S L) and its caustic (E D S S L) are found
    # by light tracing and almost never by the camera path. With pbrt's convention (a density
    # of 1 after a delta vertex) the MIS ratio kept the squared lengths of the chain's edges
    # and gave the camera path most of their weight: 64x64, 64 spp, these 4 seeds, relMSE
    # 43.8, 9.8, 52.0, 24.2 against the 4x4 block means of the reference. With a delta
    # vertex's densities its lobe's probabilities (bdpt.h, MIS): 1.97, 1.38, 1.62, 1.81.
    ref = block_mean(read_image(os.path.join(ROOT, "tests", "refs", "slit.exr")).astype(np.float64), 4)
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "slit.xml"))
    sc.camera.width = sc.camera.height = 64
    rel = [float(np.mean((img - ref) ** 2 / (ref ** 2 + 1e-2)))
           for img in (mltcl.render(sc, integrator="bdpt", spp=64, seed=s, device=device) for s in (11, 12, 13, 14))]
    # bounds near the geometric middle of the two conventions' medians (1.7, 34) and of the
    # new maximum and the old minimum (1.97, 9.8)
    assert np.median(rel) < 7 and max(rel) < 4.5, rel


# A sphere whose BSDF has a delta lobe beside a diffuse one, under a rectangle light, at
# max_depth 2 (direct light only: camera -> sphere -> light): the mirror highlight, which
# only the camera path's hitting strategy (s = 0) samples, is 13% of the image (plastic)
# and 24% (coating over diffuse); the diffuse part every strategy samples.
MIXED_LOBE_SCENE = """<scene version="3.0.0">
<integrator type="path"><integer name="max_depth" value="2"/></integrator>
<sensor type="perspective"><float name="fov" value="30"/>
 <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
 <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/><rfilter type="box"/></film>
</sensor>
<shape type="sphere"><float name="radius" value="1"/>{bsdf}</shape>
<shape type="rectangle">
 <transform name="to_world"><scale value="2"/><lookat origin="0, 2, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
 <emitter type="area"><rgb name="radiance" value="4, 4, 4"/></emitter></shape>
</scene>"""
# reference image means (RGB): plastic from Mitsuba 3.9.1 (llvm_ad_rgb, path, 16384 spp x 48
# seeds: SE 0.008%; mltcl's plastic reads 0.1% lower in path and bdpt, its fdr_int being the
# exact integral where Mitsuba's is a fit: docs/integrators.md); coating, which Mitsuba 3
# lacks, from mltcl's path (16384 spp x 16 seeds: SE 0.026%; bdpt at that effort +0.07%)
MIXED_LOBE = {
    "plastic": ('<bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.2, 0.15, 0.1"/></bsdf>', 0.102288),
    "coating": ('<bsdf type="coating"><float name="thickness" value="1"/><rgb name="sigma_a" value="0.6, 0.6, 0.6"/>'
                '<bsdf type="diffuse"><rgb name="reflectance" value="0.9, 0.7, 0.5"/></bsdf></bsdf>', 0.057530),
}


@pytest.mark.parametrize("bsdf, integ, spp", [("plastic", "bdpt", 1024), ("plastic", "path", 1024),
                                               ("coating", "bdpt", 2048)])
def test_mixed_delta_and_diffuse_lobes_unbiased(device, bsdf, integ, spp):
    # BDPT once read 0.6-2% darker than path on such BSDFs, from two seeds each: the
    # highlight's heavy tail, not a bias (docs/integrators.md). The bound: 8 seeds, relative
    # SE of the mean 0.09% (plastic bdpt), 0.10% (plastic path), 0.13% (coating bdpt),
    # measured -0.06%, -0.11%, -0.15%; within 0.35% of the reference. A 4% loss of the
    # highlight's s = 0 contribution (injected into bdpt_connect) reads -0.59% (plastic) and
    # -1.1% (coating) and fails.
    xml, ref = MIXED_LOBE[bsdf]
    sc = load_string(MIXED_LOBE_SCENE.format(bsdf=xml))
    m = np.array([np.asarray(mltcl.render(sc, integrator=integ, spp=spp, seed=300 + r, device=device))[..., :3].mean()
                  for r in range(8)])
    assert abs(m.mean() / ref - 1) < 0.0035, (m.mean() / ref - 1, m.tolist())
