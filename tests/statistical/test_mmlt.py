"""Multiplexed MLT (mmlt): chain replay, p_large = 1 against bdpt, per-length images against
bdpt's strategy images, the cbox reference, statistics, bad parameters. Seeds are fixed;
each bound is stated next to its assertion."""
import json
import os

import numpy as np
import pytest

import mltcl
from mltcl.errors import ParameterError
from mltcl.imageio import read_image, read_image_with_meta
from mltcl.integrators import chain_engine
from stats import ROOT, block_mean, small_cbox, tile_t_vs_reference


def _engine(device, ctx, prg, n_chains, seed=11, **kw):
    from mltcl.device.kernel_args import MMLT_TARGET
    from mltcl.integrators.passes import world_sphere
    from mltcl.integrators.mmlt import MmltSettings, PoolChains, layout
    from mltcl.integrators.chain_setup import pss_steps
    n_dims, film_x, _ = layout(device, prg)
    target = MMLT_TARGET.bind(scene=ctx.scene_args, world=world_sphere(ctx.scene), depth_lo=1, n_depths=5)
    return PoolChains(device, prg, target, n_dims, pss_steps(MmltSettings(), n_dims, 32, 32, film_x),
                      n_chains, seed, **kw)


def _pool(device, ctx, prg, n, seed=11):
    from mltcl.device.kernel_args import MMLT_TARGET
    from mltcl.integrators.passes import world_sphere
    from mltcl.integrators.mmlt import CandidatePool
    target = MMLT_TARGET.bind(scene=ctx.scene_args, world=world_sphere(ctx.scene), depth_lo=1, n_depths=5)
    return CandidatePool.render(device, prg, target, chain_engine.u32_key(seed, chain_engine.RNG_BOOTSTRAP), n,
                                [1, 2, 3, 4, 5], 5)


def _pool_candidates(device, n=1 << 10, seed=3):
    """A pool of n points of lengths 1-5 on the small cbox: (ctx, prg, pool, f of every
    candidate (i, s) at index 6 i + s, their lengths k and strategies s)."""
    from mltcl.render import RenderContext
    ctx = RenderContext(small_cbox(32), device)
    prg = ctx.program("integrators/mmlt.cl", {"MLT_BDPT_MAX_DEPTH": 5})
    pool = _pool(device, ctx, prg, n, seed=seed)
    return ctx, prg, pool, pool.f.reshape(-1), pool.tag.repeat(6), np.tile(np.arange(6), n)


def test_mmlt_chains_replay(device):
    from mltcl.integrators.mmlt import allot_chains
    from mltcl.render import RenderContext
    ctx = RenderContext(small_cbox(32), device)
    prg = ctx.program("integrators/mmlt.cl", {"MLT_BDPT_MAX_DEPTH": 5})
    pool = _pool(device, ctx, prg, 1 << 12)
    eng = _engine(device, ctx, prg, 256)
    eng.bootstrap_result = boot = pool.bootstrap()
    # pool point i explores path length 1 + i mod 5; candidate (i, s) has index 6 i + s
    assert np.array_equal(pool.tag, 1 + np.arange(1 << 12) % 5) and np.array_equal(boot.tag, pool.tag)
    b = [pool.g[pool.tag == k].mean() for k in (1, 2, 3, 4, 5)]
    idx = np.concatenate(pool.starts(pool.counts(256, b), 0.5))
    I = pool.f.reshape(-1)
    assert np.array_equal(idx, allot_chains(I, np.repeat(pool.tag, 6), [1, 2, 3, 4, 5], 256, 0.5, b))
    eng.init_chains(idx)
    # a chain's start recreated from its candidate has the same f, bit for bit, and keeps
    # that candidate's length
    assert np.array_equal(eng.chain_I(), I[idx]) and (eng.chain_I() > 0).all()
    assert np.array_equal(eng.tags, pool.tag[idx // 6])
    eng.run(16, 0.3)
    u_a, I_a = eng.chain_u(), eng.chain_I()
    # one chain alone, from (seed, chain index, its start): the same states as in the full run
    for c in (0, 101, 255):
        solo = _engine(device, ctx, prg, 1, chain_offset=c)
        solo.bootstrap_result = boot
        solo.init_chains(idx[c:c + 1])
        solo.run(16, 0.3)
        assert np.array_equal(solo.chain_u()[0], u_a[c]) and solo.chain_I()[0] == I_a[c]


def test_pool_candidates_are_the_single_strategy_targets(device):
    # mmlt_pool traces one subpath pair per point and connects every strategy of its length;
    # each candidate (i, s) must be exactly f_k of point i with the strategy coordinate in
    # stratum s, as a chain evaluates it (mmlt_init_chains traces only what strategy s
    # needs): every candidate of 2^10 points, zero or not, bit for bit
    ctx, prg, pool, I, k, s = _pool_candidates(device)
    cand = np.flatnonzero(s < np.where(k == 1, 1, k + 1)).astype(np.uint32)   # the strategies that exist
    eng = _engine(device, ctx, prg, len(cand), seed=3)
    eng.bootstrap_result = pool.bootstrap()
    eng.init_chains(cand)
    assert np.array_equal(eng.chain_I(), I[cand])
    assert np.count_nonzero(I[cand]) > 1000 and np.all(I[s >= np.where(k == 1, 1, k + 1)] == 0)
    # the pool's b_k (mean of g = sum_s f / n_strat per point) agrees with the single-strategy
    # bootstrap's (mean f of one strategy picked per point) within 4 combined SEs
    single = _engine(device, ctx, prg, 16, seed=5).bootstrap(1 << 16)
    for d in (2, 3, 4):
        g = pool.g[pool.tag == d].astype(np.float64)
        b1, se1, _ = single.by_tag(d)
        assert abs(g.mean() - b1) < 4 * np.hypot(g.std() / np.sqrt(len(g)), se1), (d, g.mean(), b1)


def _reads(device, prg, k, s):
    """The coordinate ranges strategy s of paths of k segments reads (mmlt.cl mmlt_reads)."""
    import pyopencl as cl
    from mltcl.device.kernel_args import MMLT_READS_OF
    out = np.zeros(9, np.uint32)
    buf = device.buffer(out, writable=True)
    device.launch(cl.Kernel(prg, MMLT_READS_OF.name), 1, *MMLT_READS_OF.bind(k=k, s=s, out=buf))
    cl.enqueue_copy(device.queue, out, buf).wait()
    return [(int(out[1 + 2 * j]), int(out[2 + 2 * j])) for j in range(out[0])]


def test_a_strategy_reads_only_its_coordinates(device):
    # A chain's accepted step writes only the coordinates its current and its proposed
    # strategy read (mmlt_commit), which is right only if f_k of a point depends on no
    # other coordinate. Every strategy of lengths 1-5 at 2^10 pool points (1400 non-zero):
    # the chains' f, re-evaluated (one step of size 0) after every other coordinate is
    # redrawn, must be the same bit for bit; redrawing the coordinates it reads (but the
    # strategy's) must change it at nearly every point.
    import pyopencl as cl
    from mltcl.integrators.mmlt import PoolChains, layout
    from mltcl.device.kernel_args import MMLT_TARGET
    from mltcl.integrators.passes import world_sphere
    ctx, prg, pool, I, k, s = _pool_candidates(device)
    cand = np.flatnonzero((s < np.where(k == 1, 1, k + 1)) & (I > 0)).astype(np.uint32)
    assert len(cand) > 1000
    n_dims, film_x, strat = layout(device, prg)
    still = np.tile([-1.0, 1e-30], n_dims)      # steps of +-1e-30 (no wrapping): u stays as it is
    target = MMLT_TARGET.bind(scene=ctx.scene_args, world=world_sphere(ctx.scene), depth_lo=1, n_depths=5)
    eng = PoolChains(device, prg, target, n_dims, still, len(cand), 3)
    eng.bootstrap_result = pool.bootstrap()
    eng.init_chains(cand)
    assert np.array_equal(eng.chain_I(), I[cand])
    u = eng.chain_u()
    rng = np.random.default_rng(5)
    kept = np.zeros_like(u, bool)
    ranges = {(kk, ss): _reads(device, prg, kk, ss) for kk, ss in set(zip(k[cand].tolist(), s[cand].tolist()))}
    for c, (kk, ss) in enumerate(zip(k[cand].tolist(), s[cand].tolist())):
        for a, b in ranges[(kk, ss)]:
            kept[c, a:b] = True
    assert (kept.sum(1) < n_dims).all()

    def f_at(v):
        """f at the chains' points v: one step of size 0 from there, always accepted (the
        chains' f set to 1e-30 first)."""
        cl.enqueue_copy(device.queue, eng.u_buf, np.ascontiguousarray(v if eng.aos else v.T, np.float32))
        cl.enqueue_copy(device.queue, eng.I_buf, np.full(len(cand), 1e-30, np.float32)).wait()
        eng.run(1, 0.0)
        return eng.chain_I()

    redrawn = np.where(kept, u, rng.random(u.shape, dtype=np.float32))
    assert np.array_equal(f_at(redrawn), I[cand])
    read = kept & (np.arange(n_dims) != strat)
    moved = np.where(read, rng.random(u.shape, dtype=np.float32), u)
    assert np.mean(f_at(moved) != I[cand]) > 0.9


def test_cross_fit_is_unbiased_on_heavy_tails():
    # Two estimators of a mean of 1 from lognormal samples (sigma 2: per-sample relative
    # variance e^4 - 1 = 54, like slit's rare bright paths), 2000 samples each, 3000
    # replicates (seed 7). Weighting each estimate by its own variance estimate comes out
    # 4.4% low here (a high mean comes with a high variance estimate); the cross-fitted
    # combination's mean must be within 4 SEs (SE of the replicate mean ~0.35%) of 1 and
    # catches a factor 1.05.
    from mltcl.integrators.mmlt import moments, cross_fit
    rng = np.random.default_rng(7)
    est, naive = [], []
    for _ in range(3000):
        a, b = rng.lognormal(-2.0, 2.0, 2000), rng.lognormal(-2.0, 2.0, 2000)
        est.append(cross_fit([(moments(a[0::2]), moments(a[1::2])), (moments(b[0::2]), moments(b[1::2]))])[0])
        va, vb = a.var(ddof=1), b.var(ddof=1)
        naive.append((a.mean() / va + b.mean() / vb) / (1 / va + 1 / vb))
    est = np.array(est)
    se = est.std(ddof=1) / np.sqrt(len(est))
    assert abs(est.mean() - 1) < 4 * se and se < 0.005, (est.mean(), se)
    assert np.mean(naive) < 0.97       # the naive weighting this replaces is biased
    # one estimator: its own mean; a half that saw no variation gets no weight
    assert cross_fit([((2.0, 1.0, 10), (4.0, 1.0, 10))])[0] == 3.0
    assert cross_fit([((2.0, 1.0, 10), (2.0, 1.0, 10)), ((0.0, 0.0, 10), (0.0, 0.0, 10))])[0] == 2.0


def test_chains_are_allotted_by_length_weight():
    from mltcl.integrators.mmlt import allot_chains
    rng = np.random.default_rng(0)
    tags = np.repeat(np.arange(1, 5), 1000).astype(np.uint32)
    I = rng.random(4000) * np.repeat([0.0, 1.0, 3.0, 0.001], 1000)
    idx = allot_chains(I, tags, [1, 2, 3, 4], 400, 0.3)
    n = np.bincount(tags[idx], minlength=5)[1:]
    # length 1 carries nothing: no chain; each other length one chain (length 4's tiny share
    # would otherwise round to none and its light be lost), the other 397 in proportion to
    # b_k, to the nearest chain
    assert n[0] == 0 and n[3] == 1 and n.sum() == 400
    b = np.array([I[tags == k].mean() for k in (1, 2, 3, 4)])
    share = 397 * b / b.sum()
    assert np.all(np.abs(n[1:3] - 1 - share[1:3]) <= 1.0), (n, share)
    assert (I[idx] > 0).all()


def test_p_large_one_mean_equals_bdpt(device):
    # p_large = 1: every proposal is an independent sample of f_k, and every one refines b_k.
    # The image mean is sum_k b_k, so it must equal bdpt's image mean. Relative SEs,
    # measured over seeds: bdpt at 128 spp 0.3%, mmlt's b here 0.4%; 2% is > 4 combined SEs
    # and still catches a factor 1.05.
    sc = small_cbox(64)
    bd = mltcl.render(sc, integrator="bdpt", spp=128, seed=3, device=device, max_depth=5)
    ml = mltcl.render(sc, integrator="mmlt", spp=64, seed=4, device=device, max_depth=5, p_large=1.0,
                      chains=1024, bootstrap=1 << 16)
    assert abs(ml.mean() / bd.mean() - 1) < 0.02, (ml.mean(), bd.mean())


def welch_t(a, b):
    """Per-element Welch t of replicate means a (Ra, ...) against b (Rb, ...), and its
    degrees of freedom (Welch-Satterthwaite)."""
    va, vb = a.var(0, ddof=1) / len(a), b.var(0, ddof=1) / len(b)
    t = (a.mean(0) - b.mean(0)) / np.sqrt(va + vb)
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return t, df


@pytest.mark.parametrize("k", [2, 3])
def test_one_length_matches_bdpt_strategy_images(device, tmp_path, k):
    # mmlt with depth = k renders exactly the paths of k segments; bdpt's MIS-weighted
    # strategy images of length k add up to the same image. Replicates: bdpt 4 x 64 spp,
    # mmlt 6 x 64 mutations per pixel. Image means: relative SEs 0.2% (bdpt) and 0.5% (mmlt)
    # measured, so 2% is > 3.5 combined SEs and catches a factor 1.05. Per 16x16 tile: Welch
    # t, Sidak-corrected alpha = 0.01 over the 16 tiles.
    from scipy import stats
    sc = small_cbox(64)
    bds = []
    for r in range(4):
        folder = str(tmp_path / f"strat{r}")
        mltcl.render(sc, integrator="bdpt", spp=64, seed=5 + r, device=device, max_depth=5, strategies=folder)
        bds.append(sum(read_image(os.path.join(folder, f"bdpt_s{s}_t{k + 1 - s}.exr")) for s in range(0, k + 1)
                       if (s, k + 1 - s) != (1, 1)))
    runs = [mltcl.render(sc, integrator="mmlt", spp=64, seed=10 + r, device=device, max_depth=5, depth=k,
                         chains=512, bootstrap=1 << 15, return_result=True) for r in range(6)]
    for r in runs:
        assert [d["depth"] for d in r.stats["depths"]] == [k] and r.stats["depths"][0]["chains"] == 512
    ml = np.array([r.image for r in runs])
    bd = np.array(bds)
    assert abs(ml.mean() / bd.mean() - 1) < 0.02, (ml.mean(), bd.mean())
    t, df = welch_t(np.array([block_mean(i, 16).mean(-1) for i in ml]),
                    np.array([block_mean(i, 16).mean(-1) for i in bd]))
    alpha = 1 - (1 - 0.01) ** (1 / t.size)
    assert np.all(np.abs(t) < stats.t.ppf(1 - alpha / 2, df)), (t, df)


def test_mmlt_cbox_matches_reference(device, cbox_ref64):
    # R = 4 independent seeded runs (own bootstrap each), compared as mean +- SE
    R = 4
    runs = [mltcl.render(small_cbox(64), integrator="mmlt", spp=64, seed=40 + r, device=device,
                         chains=1024, bootstrap=1 << 16, return_result=True) for r in range(R)]
    imgs = np.array([r.image for r in runs])
    ref = cbox_ref64
    means = imgs.mean((1, 2, 3)) / ref.mean()
    # each run's image mean is sum_k b_k, refined by the large steps (relative SE ~0.5%);
    # 2% is > 4 SE of one run and catches a factor 1.05
    assert np.all(np.abs(means - 1) < 0.02), means
    for r in runs:
        st = r.stats
        assert st["mutations"] == 64 * 64 * 64 and st["nonfinite_proposals"] == 0
        assert 0.05 < st["acceptance"] < 0.95
        assert sum(d["chains"] for d in st["depths"]) == 1024
        # 256 mutations per chain: 4 rounds of 64, each from its own pool of 2^16 points
        assert st["rounds"] == 4 and st["round_iterations"] == 64 and st["pool_points"] == 4 << 16
    # per 16x16-pixel tile: t of the replicate mean against the reference, Sidak-corrected
    # alpha = 0.01 over the 16 tiles, R - 1 = 3 degrees of freedom
    t, t_crit = tile_t_vs_reference(imgs, ref, 16, 0.01)
    assert np.max(np.abs(t)) < t_crit, t


def test_mmlt_statistics_in_header_and_json(device, tmp_path):
    from mltcl.cli import main
    scene = os.path.join(ROOT, "tests", "data", "scenes", "tiny.xml")
    out = tmp_path / "m.exr"
    assert main(["render", scene, "--integrator", "mmlt", "--spp", "2", "--max-depth", "5", "--chains", "64",
                 "--bootstrap", "4096", "-D", "res=16", "-q", "--stats", "-o", str(out)]) == 0
    st = json.load(open(str(out) + ".json"))
    depths = st["depths"]
    # paths of one segment are rendered apart (BDPT's (0, 2) strategy), the others by chains
    assert [d["depth"] for d in depths] == [2, 3, 4, 5] and st["direct_spp"] == 16
    for d in depths:
        assert set(d) >= {"b", "b_bootstrap", "b_bootstrap_se", "chains", "acceptance_large", "acceptance_small", "b_se", "b_bdpt", "b_bdpt_se"}
        assert d["b"] > 0 and d["chains"] >= 1
    meta = read_image_with_meta(str(out))[1]
    assert json.loads(meta["depths"]) == depths


@pytest.mark.parametrize("kw", [dict(depth=0), dict(depth=4, max_depth=3), dict(p_large=1.5), dict(chains=0),
                                dict(chains=2, max_depth=5), dict(rounds=0), dict(rounds=1 << 20)])
def test_mmlt_bad_parameters(device, kw):
    args = dict(spp=1, chains=64, bootstrap=4096, max_depth=5)
    args.update(kw)
    with pytest.raises(ParameterError):
        mltcl.render(small_cbox(16), integrator="mmlt", device=device, **args)


def test_normalisation_passes_go_on_until_b_is_precise(device):
    # length_means (b for mmlt and mlt): past its minimums, passes go on while the relative
    # SE of b is above rel_se, up to max_seconds; a target already met stops at the minimum
    from mltcl.integrators.normalisation import length_means
    from mltcl.render import RenderContext
    ctx = RenderContext(small_cbox(16), device)
    npix = 16 * 16
    _, _, n_min, _ = length_means(ctx, 5, npix, 3, 5)
    assert n_min == npix
    m_loose, v_loose, n_loose, _ = length_means(ctx, 5, npix, 3, 5, max_seconds=30.0, rel_se=0.9)
    assert n_loose == npix                        # 1 spp of cbox: b's relative SE is ~2%
    m, v, n, _ = length_means(ctx, 5, npix, 3, 5, max_seconds=0.5, rel_se=1e-9)
    assert n > 2 * npix                           # unreachable target: on until max_seconds
    rel = np.sqrt(v.sum()) / m.sum()
    assert rel < np.sqrt(v_loose.sum()) / m_loose.sum()


def test_lengths_restart_only_where_the_pool_gives_distinct_starts():
    # restarting: a length's chains restart each round only if its candidates' effective
    # sample size (sum f)^2 / sum f^2 is at least RESTART_ESS per chain of the length
    from mltcl.integrators.mmlt import RESTART_ESS, CandidatePool, restarting
    n, width = 4000, 4
    f = np.full((n, width), 1.0, np.float32)
    tag = 2 + np.arange(n) % 2
    f[tag == 3] = 0.0
    f[np.flatnonzero(tag == 3)[:3]] = [1e6, 0, 0, 0]      # three bright candidates: ESS ~3
    pool = CandidatePool(f.sum(1) / width, [2, 3], 0.0, 0, f=f)
    counts = np.array([100, 100])
    assert restarting(pool, counts) == {2: True, 3: False}
    # the threshold itself: 8000 equal candidates of length 2 give ESS 8000
    assert restarting(pool, np.array([int(8000 / RESTART_ESS), 1]))[2]
    assert not restarting(pool, np.array([int(8000 / RESTART_ESS) + 1, 1]))[2]
