"""The Metropolis engine and PSSMLT: analytic targets with no scene, start-state replay,
p_large = 1 against the path tracer, PSSMLT against the cbox reference, bad parameters.
Seeds are fixed; each bound is stated next to its assertion."""

import numpy as np
import pytest

import mltcl
from mltcl import toy
from mltcl.errors import BootstrapError, ParameterError
from mltcl.integrators import primary_sample
from stats import block_mean, small_cbox, tile_t_vs_reference


# ----------------------------------------------------------------------------- toy targets
def test_chains_final_states_match_target(device):
    # 4096 independent chains started left of 0.5, mixture of walk and independent steps:
    # their final states are independent draws from f / int f: chi-square, alpha = 0.001
    r = toy.run_1d(chains=4096, iterations=128, bins=31, seed=3, device=device, modes=("mixture",))
    m = r.modes["mixture"]
    assert m["p_value"] > 1e-3, m
    assert abs(m["fraction_right"] - 0.5) < 0.05      # f is symmetric; SE of the fraction 0.008


def test_random_walk_alone_stays_on_its_side(device):
    # the walk must cross x = 0.5 where f ~ 0; after 128 steps of +-0.05 almost no chain has
    r = toy.run_1d(chains=2048, iterations=128, bins=31, seed=4, device=device, modes=("walk", "independent"))
    assert r.modes["walk"]["fraction_right"] < 0.05
    assert r.modes["walk"]["p_value"] < 1e-6            # and the histogram is visibly wrong
    assert abs(r.modes["independent"]["fraction_right"] - 0.5) < 0.05
    assert r.modes["independent"]["p_value"] > 1e-3


def test_bootstrap_estimates_the_integral(device):
    # b = mean I(x_i) must contain int (x - 0.5)^2 dx = 1/12 within 4 standard errors
    r = toy.run_1d(chains=1024, iterations=1, bins=11, seed=5, device=device, modes=("independent",))
    m = r.modes["independent"]
    assert abs(m["b"] - 1 / 12) < 4 * m["b_se"]


def test_image_function_matches_quadrature(device):
    res = toy.run_image("rings", width=48, height=32, mutations_per_pixel=256, chains=1024, seed=6,
                        device=device)
    # global mean: the image integral is b (bootstrap + chains), 1.5% >> its SE (~0.3%)
    assert abs(res.stats["mean_ratio"] - 1) < 0.015, res.stats
    # tiles of 8x8 pixels (each gets ~16k mutations): within 5% of the quadrature
    a, b = block_mean(res.image, 8), block_mean(res.reference, 8)
    assert np.max(np.abs(a / b - 1)) < 0.05


def test_toy_bad_parameters(device):
    with pytest.raises(ParameterError):
        toy.run_image(p_large=1.5, device=device)
    with pytest.raises(ParameterError):
        toy.run_image(chains=0, device=device)
    with pytest.raises(ParameterError):
        toy.run_image(expr="x; }", device=device)


# ----------------------------------------------------------------------------- engine
def test_systematic_resampling_is_proportional():
    w = np.array([0.0, 1.0, 3.0, 0.0, 4.0])
    idx = primary_sample.systematic_resample(w, 8000, 0.37)
    counts = np.bincount(idx, minlength=5)
    assert counts[0] == 0 and counts[3] == 0
    assert np.allclose(counts / 8000, w / w.sum(), atol=1 / 8000 + 1e-12)


def _target(ctx):
    from mltcl.device.kernel_args import PSSMLT_TARGET
    return PSSMLT_TARGET.bind(scene=ctx.scene_args, max_depth=8, rr_depth=5)


def test_chain_start_replays_bootstrap_exactly(device):
    from mltcl.render import RenderContext
    from mltcl.integrators.chain_setup import pss_steps
    from mltcl.integrators.pssmlt import PssmltSettings, pss_dims
    ctx = RenderContext(small_cbox(32), device)
    prg = ctx.program("integrators/pssmlt.cl")
    n_dims = pss_dims(8)
    eng = primary_sample.PrimarySampleChains(device, prg, _target(ctx), n_dims,
                               pss_steps(PssmltSettings(), n_dims, 32, 32), 512, seed=11)
    boot = eng.bootstrap(1 << 14)
    idx = eng.init_chains()
    # recreating a chain's start from its bootstrap index reproduces its f bit for bit
    assert np.array_equal(eng.chain_I(), boot.I[idx])
    assert (eng.chain_I() > 0).all()     # resampling never starts a chain on a zero path
    # and a chain replays: same seed and start -> identical states after some iterations
    eng.run(16, 0.3)
    u_a = eng.chain_u()
    eng2 = primary_sample.PrimarySampleChains(device, prg, _target(ctx), n_dims,
                                pss_steps(PssmltSettings(), n_dims, 32, 32), 512, seed=11)
    eng2.bootstrap(1 << 14)
    eng2.init_chains(idx)
    eng2.run(16, 0.3)
    assert np.array_equal(u_a, eng2.chain_u())
    # the memory layout of the PSS vectors (chain-major on CPUs, dimension-major on GPUs)
    # changes nothing in the chains
    for aos in (False, True):
        e = primary_sample.PrimarySampleChains(device, prg, _target(ctx), n_dims,
                                 pss_steps(PssmltSettings(), n_dims, 32, 32), 512, seed=11, aos=aos)
        e.bootstrap_result = boot
        e.init_chains(idx)
        e.run(16, 0.3)
        assert np.array_equal(e.chain_u(), u_a)
    # one chain alone, from (seed, chain index, its start): the same states as in the full run
    c = 37
    solo = primary_sample.PrimarySampleChains(device, prg, _target(ctx), n_dims,
                                pss_steps(PssmltSettings(), n_dims, 32, 32), 1, seed=11, chain_offset=c)
    solo.bootstrap_result = boot
    solo.init_chains(idx[c:c + 1])
    solo.run(16, 0.3)
    assert np.array_equal(solo.chain_u()[0], u_a[c])


def test_black_scene_bootstrap_is_an_error(device):
    sc = small_cbox(16)
    for e in sc.emitters:
        if e.radiance is not None:
            e.radiance = np.zeros(3)
    with pytest.raises(BootstrapError):
        mltcl.render(sc, integrator="pssmlt", spp=1, device=device, chains=64, bootstrap=4096)


@pytest.mark.parametrize("kw", [dict(p_large=-0.1), dict(p_large=1.01), dict(p_large=float("nan")),
                                dict(chains=0), dict(bootstrap=0), dict(time=-1.0, spp=None),
                                dict(spp=0)])
def test_pssmlt_bad_parameters(device, kw):
    args = dict(spp=1, chains=64, bootstrap=4096)
    args.update(kw)
    with pytest.raises(ParameterError):
        mltcl.render(small_cbox(16), integrator="pssmlt", device=device, **args)


# ----------------------------------------------------------------------------- images


def test_p_large_one_reproduces_path_tracer(device, cbox_ref64):
    # p_large = 1 (+ MIS): every mutation is an independent path sample, so PSSMLT is plain
    # Monte Carlo: the same mean as the path tracer and a comparable per-pixel error.
    sc = small_cbox(64)
    pt = mltcl.render(sc, integrator="path", spp=64, seed=21, device=device)
    ml = mltcl.render(sc, integrator="pssmlt", spp=64, seed=22, device=device, p_large=1.0, mis=True,
                      chains=1024, bootstrap=1 << 16)
    ref = cbox_ref64
    rel = lambda x: float(np.mean((x - ref) ** 2 / (ref ** 2 + 1e-2)))  # noqa: E731
    # means: each has a relative SE of ~0.4% at 64 samples per pixel; 2% catches a factor 1.05
    assert abs(ml.mean() / ref.mean() - 1) < 0.02
    assert abs(pt.mean() / ref.mean() - 1) < 0.02
    # errors comparable. The path tracer puts exactly 64 samples in each pixel; PSSMLT's
    # film position is one more uniform coordinate, so a pixel's sample count is random
    # (relative variance 1/spp), which adds mean(r^2 / (r^2 + 0.01)) / spp to the relMSE.
    # Kelemen's weights with p_large = 1 are (a + 1) / (I'/b + 1) and (1 - a) / (I/b + 1):
    # exactly plain MC where I is constant, unbiased but somewhat noisier where it varies
    # (measured: 1.8x on cbox for seeds 22, 23). Without the MIS weights it is an
    # independence sampler (measured 3.4x).
    count_noise = float(np.mean(ref ** 2 / (ref ** 2 + 1e-2))) / 64
    assert rel(ml) < 2.5 * (rel(pt) + count_noise), (rel(ml), rel(pt), count_noise)
    assert rel(ml) > 0.8 * (rel(pt) + count_noise), (rel(ml), rel(pt), count_noise)


def test_pssmlt_cbox_matches_reference(device, cbox_ref64):
    # R = 6 independent seeded runs (own bootstrap each), compared as mean +- SE
    R = 6
    runs = [mltcl.render(small_cbox(64), integrator="pssmlt", spp=64, seed=30 + r, device=device,
                         chains=1024, bootstrap=1 << 17, return_result=True) for r in range(R)]
    imgs = np.array([r.image for r in runs])
    ref = cbox_ref64
    means = imgs.mean((1, 2, 3)) / ref.mean()
    # global mean of the runs: each run's b has a relative SE of ~1% (reported b_se), the
    # average ~0.4%; 2% is 5 SE and still catches a wrong factor of 1.05
    assert abs(means.mean() - 1) < 0.02, means
    for r in runs:
        st = r.stats
        assert st["mutations"] == 64 * 64 * 64
        assert 0.05 < st["acceptance"] < 0.95 and st["nonfinite_proposals"] == 0
    # per 16x16-pixel tile: Welch-style t of the replicate mean against the reference,
    # Sidak-corrected alpha = 0.01 over the 16 tiles with R - 1 = 5 degrees of freedom
    t, t_crit = tile_t_vs_reference(imgs, ref, 16, 0.01)
    assert np.abs(t).max() < t_crit, (np.abs(t).max(), t_crit)


def test_pssmlt_with_manifold_nee_matches_reference(device):
    # PSSMLT over the path tracer with manifold next-event estimation (path.h, no extra
    # random numbers) on glass-ball at 64 x 64, where nearly all light reaches the diffuse
    # ball through glass. Two seeded runs, own bootstrap each: image mean within 3% of the
    # reference (each run's b has a relative SE of ~1%; measured -1.4% at 16 spp on 256 x 256,
    # the plain one -1.0%), so a factor 1.05 fails; and better than the same chains without it
    # at equal mutations (relMSE measured 0.100 against 0.134 at 16 spp on 256 x 256).
    import os
    from mltcl.imageio import read_image
    from stats import REFS, ROOT
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "glass-ball.xml"))
    sc.camera.width = sc.camera.height = 64
    ref = block_mean(read_image(os.path.join(REFS, "glass-ball.exr")), 4)
    rel = lambda x: float(np.mean((x - ref) ** 2 / (ref ** 2 + 1e-2)))  # noqa: E731
    kw = dict(integrator="pssmlt", spp=64, device=device, chains=1024, bootstrap=1 << 16)
    mnee = [mltcl.render(sc, seed=40 + r, manifold_nee=True, **kw) for r in range(2)]
    plain = mltcl.render(sc, seed=40, **kw)
    assert abs(np.mean(mnee) / ref.mean() - 1) < 0.03, [m.mean() / ref.mean() for m in mnee]
    assert rel(mnee[0]) < rel(plain), (rel(mnee[0]), rel(plain))
