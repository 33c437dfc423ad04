"""Path-space MLT (mlt): the path's f and densities against BDPT's own contributions, images
of independent seeded runs against the references with each mutation kind weighted in,
replay, statistics, bad parameters. Seeds are fixed; each bound is stated next to its
assertion."""
import json
import os

import numpy as np
import pytest

import mltcl
from mltcl.errors import ParameterError
from mltcl.imageio import read_image, read_image_with_meta
from stats import REFS, ROOT, block_mean, small_cbox, tile_t_vs_reference

LUM = np.array([0.212671, 0.715160, 0.072169])


def _scene(name, res=64):
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", name + ".xml"))
    sc.camera.width = sc.camera.height = res
    return sc


@pytest.mark.parametrize("name", ["cbox", "cbox-spheres"])
def test_path_f_and_densities_match_bdpt(device, name):
    # Every MMLT bootstrap sample is one BDPT strategy (s, t) of a path; from that path alone
    # path_space_mutations.h recomputes f(z), the camera- and light-side densities of every vertex, the
    # strategy's density and BDPT's power-heuristic weight. Their product n_strat w f / p
    # must be BDPT's own weighted contribution: float32 round-off (relative 1e-5 typical).
    # cbox-spheres has a glass and a mirror sphere: delta vertices, both transport modes.
    from mltcl.integrators.mlt import check_paths
    from mltcl.render import RenderContext
    ctx = RenderContext(_scene(name, 32), device)
    out = check_paths(ctx, 5, 1 << 14, seed=3)
    from mltcl.device.constants import PATH_SPACE_CHECK_RECORD
    I, mine, s, n, specular = (out[:, PATH_SPACE_CHECK_RECORD[c]] for c in ("i_mmlt", "weight", "strategy", "vertices",
                                                                  "specular"))
    # the paths E S+ L (the camera sees an emitter through specular bounces alone: the mirror
    # and glass spheres' images of the lamp) are the path tracer's, not the chains': weight 0
    spec = (I > 0) & (specular == 1)
    assert np.all(mine[spec] == 0) and np.all(s[spec] == 0)
    live = (I > 0) & ~spec
    assert live.sum() > 2000 and np.all(n[live] > 0)
    rel = np.abs(mine[live] - I[live]) / I[live]
    # a few grazing connections lose digits in either code; the bulk agrees to 1e-4 and
    # the sums (what images see) to 1e-4
    assert np.quantile(rel, 0.98) < 1e-3, np.quantile(rel, [0.5, 0.9, 0.98])
    assert abs(mine[live].sum() / I[live].sum() - 1) < 1e-4
    for ss in range(5):            # every strategy was checked
        assert np.any(live & (s == ss)), ss


def test_specular_paths_are_the_path_tracers_and_left_out_of_b(device):
    # mlt splits the image: the paths E L and E S+ L (the camera sees an emitter through
    # specular bounces alone) are path traced (side_image), every other path is the
    # chains', whose b leaves those out (mlt.py chain_lengths). On glass-enclosed,
    # where the lamp is seen through the window and its glass ball (45% of the image mean),
    # the two parts must add up to BDPT's whole within 4 standard errors (BDPT's, 1.1% of
    # the whole for each estimate; the path-traced part's from its two runs): a part counted
    # twice or lost is 45% off. Measured: -0.2% at 2^19 samples (0.2 SE).
    from mltcl.integrators import units
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.mlt import chain_lengths, side_image
    from mltcl.render import RenderContext
    sc = _scene("glass-enclosed", 32)
    ctx = RenderContext(sc, device)
    cap = 10
    whole, _, _, var_w = length_means(ctx, cap, 1 << 19, 3, 5)
    chains, _, _, var_c = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0))
    assert whole[0] == chains[0] == 0                    # the camera sees no emitter but through glass
    spec = [float(np.mean(side_image(ctx, units.job_of(ctx), 512, s, cap, 5, 0.0) @ LUM)) for s in (1, 2)]
    spec_mean = float(np.mean(spec))
    split = spec_mean + chains.sum()
    se = np.sqrt(var_w + var_c + (spec[0] - spec[1]) ** 2 / 4)
    assert se < 0.02 * whole.sum(), (se, whole.sum())
    assert abs(split - whole.sum()) < 4 * se, (split, whole.sum(), se, spec)
    assert 0.3 < spec_mean / whole.sum() < 0.6, (spec_mean, whole.sum())      # what the split is about


def test_the_standard_error_of_b_counts_the_covariance_of_the_lengths(device):
    # b = the sum over path lengths of BDPT's length_means; a sample that finds light at one
    # length tends to find it at the next, so the variance of the sum is not the sum of the
    # lengths' variances (ajar, 32 px: 2.35x). Over 40 seeds (2^15 samples each) the spread
    # of the sums must match var_total: a sample variance over 39 degrees of freedom lies in
    # [0.49, 1.77] x the true one with 99.9% (measured 0.82; against the sum of the lengths'
    # variances, 1.93).
    from mltcl.integrators.normalisation import length_means
    from mltcl.render import RenderContext
    ctx = RenderContext(_scene("ajar", 32), device)
    res = [length_means(ctx, 8, 1 << 15, s, 5) for s in range(1, 41)]
    totals = np.array([r.mean.sum() for r in res])
    var_total = np.mean([r.var_total for r in res])
    var_sum = np.mean([r.var.sum() for r in res])
    assert var_total > 1.5 * var_sum, (var_total, var_sum)          # the case this test is about
    ratio = totals.var(ddof=1) / var_total
    assert 0.49 < ratio < 1.77, (ratio, totals.var(ddof=1) / var_sum)


def test_short_edge_paths_are_split_between_the_path_tracer_and_the_chains(device):
    # A path whose first edge between non-delta vertices is followed by a delta vertex (a b
    # S ...) and shorter than d0 is the chains' by h = smoothstep(d / d0), the path tracer's
    # by 1 - h: the side pass (path.h's hook) and b (bdpt_sample.h's), both in mlt_side.cl,
    # each find that edge on their own. On glass-enclosed (E S S D D S L: the lamp in its glass ball)
    # at d0 = 4 x the scene's radius, the parts must add up to BDPT's whole within 4
    # standard errors (1.5% of the whole), and the short-edge part must be large (measured
    # 11% of the whole; 3.7% at d0 = the radius) so that a part lost or counted twice
    # fails. Measured: side + chains - whole = -0.4% (0.2 SE).
    from mltcl.integrators import units
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.passes import world_sphere
    from mltcl.integrators.mlt import chain_lengths, side_image
    from mltcl.render import RenderContext
    sc = _scene("glass-enclosed", 32)
    ctx = RenderContext(sc, device)
    cap, d0 = 10, 4.0 * float(world_sphere(sc)[3])
    whole, _, _, var_w = length_means(ctx, cap, 1 << 19, 3, 5)
    chains, _, _, var_c = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(d0))
    chains0, _, _, _ = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0))
    side = [float(np.mean(side_image(ctx, units.job_of(ctx), 512, s, cap, 5, d0) @ LUM)) for s in (1, 2)]
    spec = [float(np.mean(side_image(ctx, units.job_of(ctx), 512, s, cap, 5, 0.0) @ LUM)) for s in (1, 2)]
    split = float(np.mean(side)) + chains.sum()
    se = np.sqrt(var_w + var_c + (side[0] - side[1]) ** 2 / 4)
    assert se < 0.02 * whole.sum(), (se, whole.sum())
    assert abs(split - whole.sum()) < 4 * se, (split, whole.sum(), se, side)
    short = (chains0.sum() - chains.sum()) / whole.sum()
    assert short > 0.08, (chains0, chains, whole.sum())
    # the side pass's short-edge part is the chains' loss, within the same errors
    assert abs(float(np.mean(side)) - float(np.mean(spec)) - (chains0.sum() - chains.sum())) < 4 * se, (side, spec)


def test_the_chains_weigh_short_edge_paths_by_the_h_of_b(device):
    # The chains' f h (path_space_mutations.h path_space_eval) must be the f h whose integral b is (bdpt.cl's
    # path_short_edge_h): the bootstrap's start weights with and without the split, over the
    # same 2^20 paths, must shrink in the ratio BDPT's b does (glass-enclosed, d0 = 4 x the
    # radius: measured 0.795 +- 0.014 against 0.788 +- 0.014; without h the ratio is 1), and
    # every path's weight by a factor h in [0, 1].
    from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.passes import world_sphere
    from mltcl.integrators.mlt import chain_lengths, check_paths
    from mltcl.render import RenderContext
    sc = _scene("glass-enclosed", 32)
    ctx = RenderContext(sc, device)
    cap, d0, n = 10, 4.0 * float(world_sphere(sc)[3]), 1 << 20
    w0 = check_paths(ctx, cap, n, 7)[:, CHECK["weight"]].astype(np.float64)
    wh = check_paths(ctx, cap, n, 7, d0)[:, CHECK["weight"]].astype(np.float64)
    h = wh[w0 > 0] / w0[w0 > 0]
    assert h.min() >= 0 and h.max() <= 1 + 1e-5 and 0.05 < np.mean(h < 1 - 1e-5) < 0.5, (h.min(), h.max())
    r_boot = wh.sum() / w0.sum()
    se_boot = np.sqrt(np.var(wh - r_boot * w0) / n) / w0.mean()
    b_h, _, _, var_h = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(d0))
    b_0, _, _, var_0 = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0))
    r_bdpt = b_h.sum() / b_0.sum()
    se_bdpt = np.sqrt(var_h + r_bdpt ** 2 * var_0) / b_0.sum()
    assert r_bdpt < 0.9, r_bdpt
    assert abs(r_boot - r_bdpt) < 4 * np.hypot(se_boot, se_bdpt), (r_boot, se_boot, r_bdpt, se_bdpt)


def test_direct_paths_are_the_side_passs_with_split_direct(device):
    # With split_direct the paths E S* D L (direct lighting at the first non-delta vertex,
    # path_space_split.h path_direct_only) are the side pass's (mlt_side.cl's path tracer
    # hook) and left out of the chains' b (its BDPT length hook). On cbox-spheres (E D L,
    # and E S D L seen in the mirror and through the glass sphere) at 32 px: the side pass's
    # gain must be the chains' loss within 2% of it (the same samples on each side: measured
    # 0.16% apart; a factor 1.05 on either is 5%), that part over a fifth of the image
    # (measured 28%), and the parts must add up to BDPT's whole within 4 standard errors
    # (each about 0.9% of the whole: measured +0.1%). Length 1 (E L, the lamp seen directly)
    # is the side pass's: the chains' b starts at 2 segments.
    from mltcl.integrators import units
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.mlt import Split, chain_lengths, side_image
    from mltcl.render import RenderContext
    ctx = RenderContext(_scene("cbox-spheres", 32), device)
    cap = 8
    whole, _, _, var_w = length_means(ctx, cap, 1 << 19, 3, 5)
    chains, _, _, var_c = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0, Split(True)))
    chains0, _, _, _ = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0))
    side = [float(np.mean(side_image(ctx, units.job_of(ctx), 512, s, cap, 5, 0.0, Split(True)) @ LUM)) for s in (1, 2)]
    spec = [float(np.mean(side_image(ctx, units.job_of(ctx), 512, s, cap, 5, 0.0) @ LUM)) for s in (1, 2)]
    direct = chains0[1:].sum() - chains[1:].sum()
    gain = float(np.mean(side)) - float(np.mean(spec))
    assert direct > 0.2 * whole.sum(), (chains0, chains, whole.sum())
    assert abs(gain / direct - 1) < 0.02, (gain, direct)
    split = float(np.mean(side)) + chains[1:].sum()
    se = np.sqrt(var_w + var_c + (side[0] - side[1]) ** 2 / 4)
    assert se < 0.015 * whole.sum(), (se, whole.sum())
    assert abs(split - whole.sum()) < 4 * se, (split, whole.sum(), se, side)


def test_the_chains_leave_direct_paths_out_as_their_b_does(device):
    # The chains' f (path_space_mutations.h path_space_eval) must leave out the paths whose b
    # leaves them out (mlt_side.cl bdpt_length_weight): over the same 2^20 bootstrap paths of
    # cbox-spheres, each start weight with split_direct is the one without or 0 (0 for every
    # path of 3 vertices, E D L), and the sums shrink in the ratio BDPT's b does (4 SE, each
    # ~0.5%; the ratio is ~0.5, so a path class on one side only is far off).
    from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.mlt import Split, chain_lengths, check_paths
    from mltcl.render import RenderContext
    ctx = RenderContext(_scene("cbox-spheres", 32), device)
    cap, n = 8, 1 << 20
    r0, rd = check_paths(ctx, cap, n, 7), check_paths(ctx, cap, n, 7, split=Split(True))
    w0, wd = r0[:, CHECK["weight"]].astype(np.float64), rd[:, CHECK["weight"]].astype(np.float64)
    assert np.all((wd == w0) | (wd == 0)), np.sum((wd != w0) & (wd != 0))
    assert np.all(wd[r0[:, CHECK["vertices"]] == 3] == 0)
    assert 0.2 < np.mean((wd == 0) & (w0 > 0)) / np.mean(w0 > 0) < 0.9
    r_boot = wd.sum() / w0.sum()
    se_boot = np.sqrt(np.var(wd - r_boot * w0) / n) / w0.mean()
    b_d, _, _, var_d = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0, Split(True)))
    b_0, _, _, var_0 = length_means(ctx, cap, 1 << 19, 4, 5, kernel=chain_lengths(0.0))
    r_bdpt = b_d[1:].sum() / b_0[1:].sum()              # the bootstrap's lengths: 2 .. cap segments
    se_bdpt = np.sqrt(var_d + r_bdpt ** 2 * var_0) / b_0[1:].sum()
    assert r_bdpt < 0.8, r_bdpt
    assert abs(r_boot - r_bdpt) < 4 * np.hypot(se_boot, se_bdpt), (r_boot, se_boot, r_bdpt, se_bdpt)


def test_refracted_direct_paths_are_the_side_passs_with_manifold_nee(device):
    # With split_direct and manifold_nee the side pass also renders the paths E S* D T+ L (T a
    # refraction on a smooth dielectric, path_space_split.h path_direct_only with
    # -D MLT_SPLIT_DIRECT_MNEE), with manifold next-event estimation from D; the chains' f
    # and b leave them out. On glass-ball at 32 px (E D T T L: the caustic under the glass
    # ball, 2.8% of the image): over the same 2^20 bootstrap paths each start weight is the
    # one with split_direct alone or 0, the left-out ones of 5 vertices or more and 11% of
    # the weight; the sums shrink in the ratio BDPT's b does; the side pass's gain over
    # split_direct alone (the same walks with the manifold strategy added: 0.05% apart over
    # two seeds) is the chains' loss in b (6 seeds, same seed on both sides, 5% apart per
    # seed: 4 SE of their spread, about 8% of it; measured 1.7% apart); and side + chains
    # add up to BDPT's whole within 4 standard errors (about 1% of it each). A class on one
    # side only moves the gain or the loss by 100%.
    from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK
    from mltcl.integrators import units
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.mlt import Split, chain_lengths, check_paths, side_image
    from mltcl.render import RenderContext
    ctx = RenderContext(_scene("glass-ball", 32), device)
    cap, n = 8, 1 << 20
    rd, rm = check_paths(ctx, cap, n, 7, split=Split(True)), check_paths(ctx, cap, n, 7,
                                                                         split=Split(True, True))
    wd, wm = rd[:, CHECK["weight"]].astype(np.float64), rm[:, CHECK["weight"]].astype(np.float64)
    assert np.all((wm == wd) | (wm == 0)), np.sum((wm != wd) & (wm != 0))
    left = (wm == 0) & (wd > 0)
    assert np.all(rm[left, CHECK["vertices"]] >= 5) and wm.sum() < 0.95 * wd.sum(), (wm.sum(), wd.sum())
    r_boot = wm.sum() / wd.sum()
    se_boot = np.sqrt(np.var(wm - r_boot * wd) / n) / wd.mean()
    b_m, b_d = (np.array([length_means(ctx, cap, 1 << 19, seed, 5,
                                       kernel=chain_lengths(0.0, Split(True, mnee)))[0]
                          for seed in range(4, 10)]) for mnee in (True, False))
    ratios = b_m[:, 1:].sum(1) / b_d[:, 1:].sum(1)
    r_bdpt, se_bdpt = ratios.mean(), ratios.std(ddof=1) / np.sqrt(len(ratios))
    assert abs(r_boot - r_bdpt) < 4 * np.hypot(se_boot, se_bdpt), (r_boot, se_boot, r_bdpt, se_bdpt)
    losses = b_d[:, 1:].sum(1) - b_m[:, 1:].sum(1)
    loss, se_loss = losses.mean(), losses.std(ddof=1) / np.sqrt(len(losses))
    job = units.job_of(ctx)
    side_m = [float(np.mean(side_image(ctx, job, 256, s, cap, 5, 0.0, Split(True, True)) @ LUM))
              for s in (1, 2)]
    side_d = [float(np.mean(side_image(ctx, job, 256, s, cap, 5, 0.0, Split(True)) @ LUM)) for s in (1, 2)]
    gains = np.array(side_m) - np.array(side_d)
    whole, _, _, var_w = length_means(ctx, cap, 1 << 19, 3, 5)
    assert loss > 0.02 * whole.sum() and se_loss < 0.03 * loss, (loss, se_loss, whole.sum())
    assert abs(gains[0] - gains[1]) < 0.01 * loss, gains
    assert abs(gains.mean() - loss) < 4 * se_loss, (gains, loss, se_loss)
    split = float(np.mean(side_m)) + b_m[:, 1:].sum(1).mean()
    se = np.sqrt(var_w + b_m[:, 1:].sum(1).var(ddof=1) / len(b_m) + (side_m[0] - side_m[1]) ** 2 / 4)
    assert se < 0.015 * whole.sum(), (se, whole.sum())
    assert abs(split - whole.sum()) < 4 * se, (split, whole.sum(), se, side_m)


def test_unsolved_refracted_paths_stay_the_chains_with_split_solved(device):
    # With split_solved too, of the paths E S* D T+ L the side pass renders only those manifold
    # next-event estimation from D makes (the solve from D and the emitter point gives their
    # chain back: path_space_split.h path_mnee_solves, the side's emitter hits weighing 0
    # elsewhere: mlt_side.cl path_hook_mnee_unsolved); the chains keep the rest. On glass-ball
    # at 32 px (the caustic under the ball where the straight segment from the floor to the
    # light meets the orange core: no seed): over the same 2^20 bootstrap paths each start
    # weight is manifold_nee's, or split_direct's alone where manifold_nee's is 0, the ones
    # given back all of 5 vertices or more (E D T T L), 1.6% of the weight; the sums grow in
    # the ratio BDPT's b does (6 seeds, paired: measured 0.4% of the whole, SE 3.4% of it);
    # the side pass's loss against manifold_nee's (the same walks, 16 seeds; BSDF sampling's
    # caustic, SE ~7%) is the chains' gain in b (measured 1.6% apart), and side + chains add
    # up to BDPT's whole within 4 standard errors. The class moved on one side only (or twice)
    # moves the loss or the gain by 100%; image means: test_mlt_with_manifold_nee_matches_reference_mean.
    from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK
    from mltcl.integrators import units
    from mltcl.integrators.normalisation import length_means
    from mltcl.integrators.mlt import Split, chain_lengths, check_paths, side_image
    from mltcl.render import RenderContext
    ctx = RenderContext(_scene("glass-ball", 32), device)
    cap, n = 8, 1 << 20
    rd = check_paths(ctx, cap, n, 7, split=Split(True))
    rm = check_paths(ctx, cap, n, 7, split=Split(True, True))
    rs = check_paths(ctx, cap, n, 7, split=Split(True, True, True))
    wd, wm, ws = (r[:, CHECK["weight"]].astype(np.float64) for r in (rd, rm, rs))
    assert np.all((ws == wm) | ((wm == 0) & ((ws == wd) | (ws == 0)))), np.sum(ws != wm)
    back = (ws > 0) & (wm == 0)
    share = ws[back].sum() / wd.sum()
    assert back.sum() > 100 and np.all(rs[back, CHECK["vertices"]] >= 5) and 0.005 < share < 0.05, (back.sum(), share)
    r_boot = ws.sum() / wm.sum()
    se_boot = np.sqrt(np.var(ws - r_boot * wm) / n) / wm.mean()
    b_s, b_m = (np.array([length_means(ctx, cap, 1 << 19, seed, 5,
                                       kernel=chain_lengths(0.0, Split(True, True, solved)))[0]
                          for seed in range(4, 10)]) for solved in (True, False))
    ratios = b_s[:, 1:].sum(1) / b_m[:, 1:].sum(1)
    r_bdpt, se_bdpt = ratios.mean(), ratios.std(ddof=1) / np.sqrt(len(ratios))
    assert abs(r_boot - r_bdpt) < 4 * np.hypot(se_boot, se_bdpt), (r_boot, se_boot, r_bdpt, se_bdpt)
    gains = b_s[:, 1:].sum(1) - b_m[:, 1:].sum(1)
    gain, se_gain = gains.mean(), gains.std(ddof=1) / np.sqrt(len(gains))
    whole, _, _, var_w = length_means(ctx, cap, 1 << 19, 3, 5)
    assert gain > 0.003 * whole.sum() and se_gain < 0.1 * gain, (gain, se_gain, whole.sum())
    job = units.job_of(ctx)
    seeds = range(100, 3300, 200)
    side = {solved: np.array([float(np.mean(side_image(ctx, job, 512, s, cap, 5, 0.0,
                                                       Split(True, True, solved)) @ LUM)) for s in seeds])
            for solved in (True, False)}
    losses = side[False] - side[True]
    loss, se_loss = losses.mean(), losses.std(ddof=1) / np.sqrt(len(losses))
    assert se_loss < 0.15 * loss and abs(loss - gain) < 4 * np.hypot(se_gain, se_loss), (loss, se_loss, gain, se_gain)
    split = side[True].mean() + b_s[:, 1:].sum(1).mean()
    se = np.sqrt(var_w + b_s[:, 1:].sum(1).var(ddof=1) / len(b_s) + side[True].var(ddof=1) / len(seeds))
    assert se < 0.015 * whole.sum(), (se, whole.sum())
    assert abs(split - whole.sum()) < 4 * se, (split, whole.sum(), se)


def test_camera_pool_samples_are_mmlts_s0_part_of_each_length(device):
    # boot_camera's camera-pool samples (indices with PATH_SPACE_BOOT_CAMERA, mlt.py
    # draw_bootstrap): MMLT's sample of the index with strategy s = 0 alone, its camera subpath
    # of k segments ending on an emitter, weight w_0 f / p_0 (BDPT's power-heuristic weight,
    # no n_strat). MMLT's own samples draw s = 0 with probability 1 / n_strat and weigh it
    # n_strat w_0 f / p_0, so per length the camera pool's mean weight equals MMLT's mean of
    # its s = 0 samples' weights (the others counted 0; MMLT's own kernel computes each such
    # weight, path_space_check's i_mmlt, from mmlt.h): within 4 combined standard errors, over
    # 2^20 samples of each pool on a constant environment over diffuse shapes at 32 px (camera
    # paths that escape, s = 0, carry much of every length), the total's SE under 1.2% of it,
    # so a factor 1.05 on the camera pool's weights fails (as would a missing or doubled
    # n_strat). Every camera-pool row is s = 0 with the length's k + 1 vertices.
    from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK
    from mltcl.integrators.mlt import BOOT_CAMERA, check_paths
    from mltcl.render import RenderContext
    sc = mltcl.load_scene(os.path.join(ROOT, "tests", "data", "scenes", "features", "constant.xml"))
    sc.camera.width = sc.camera.height = 32
    ctx = RenderContext(sc, device)
    cap, n = 5, 1 << 20
    rm = check_paths(ctx, cap, n, 7)
    rc = check_paths(ctx, cap, n, 7, index_base=BOOT_CAMERA)
    k_m = 2 + np.arange(n) % (cap - 1)
    k_c = 2 + (BOOT_CAMERA + np.arange(n)) % (cap - 1)
    w_m = np.where(rm[:, CHECK["strategy"]] == 0, rm[:, CHECK["i_mmlt"]], 0.0).astype(np.float64)
    w_c = rc[:, CHECK["weight"]].astype(np.float64)
    live = w_c > 0
    assert live.sum() > 2000 and np.all(rc[:, CHECK["strategy"]] == 0)
    assert np.all(rc[live, CHECK["vertices"]] == k_c[live] + 1)
    tot_m = tot_c = var = 0.0
    for k in range(2, cap + 1):
        a, c = w_m[k_m == k], w_c[k_c == k]
        se = np.hypot(a.std(ddof=1) / np.sqrt(len(a)), c.std(ddof=1) / np.sqrt(len(c)))
        assert c.mean() > 0 and abs(a.mean() - c.mean()) < 4 * se, (k, a.mean(), c.mean(), se)
        tot_m, tot_c, var = tot_m + a.mean(), tot_c + c.mean(), var + se * se
    assert np.sqrt(var) < 0.012 * tot_c and abs(tot_m - tot_c) < 4 * np.sqrt(var), (tot_m, tot_c, np.sqrt(var))


def test_split_solved_needs_manifold_nee(device):
    with pytest.raises(ParameterError, match="split_solved"):
        mltcl.render(small_cbox(16), integrator="mlt", spp=1, chains=16, bootstrap=256, split_direct=True,
                     split_solved=True, device=device)


def test_manifold_nee_needs_split_direct(device):
    with pytest.raises(ParameterError, match="manifold_nee"):
        mltcl.render(small_cbox(16), integrator="mlt", spp=1, chains=16, bootstrap=256, manifold_nee=True,
                     device=device)


def _runs(name, R, kw, seed0, spp):
    return [mltcl.render(_scene(name), integrator="mlt", spp=spp, seed=seed0 + r, chains=1024, bootstrap=1 << 16,
                         direct_spp=256, return_result=True, **kw) for r in range(R)]


@pytest.mark.parametrize("name,kw", [
    ("cbox", dict(p_lens=0.0, p_caustic=0.0)),         # the bidirectional mutation alone (ergodic)
    ("cbox", dict(p_lens=0.7, p_caustic=0.0)),         # mostly lens perturbations
    ("cbox-spheres", dict(p_lens=0.3, p_caustic=0.5)), # caustics through the glass sphere
    # the relative target: b from BDPT's passes weighted by g at each contribution's pixel, starts
    # resampled by g Y / p, mass b f / (g Y) (a g missing from any one of them moves the tiles)
    ("cbox-spheres", dict(p_lens=0.3, p_caustic=0.5, target="relative")),
    ("glass-ball", dict(p_lens=0.6, p_caustic=0.2)),   # E S D S L: multi-chain lens perturbations
    # the manifold walk (kernels/integrators/manifold_walk.h): E S D S L, E D S S L (caustics)
    ("glass-ball", dict(p_lens=0.3, p_caustic=0.1, manifold_walk=True, p_manifold=0.5)),
    # E D S L and E D S S L, a small lamp in a glass ball (reference 128 x 128)
    ("glass-lamp", dict(p_lens=0.3, p_caustic=0.1, manifold_walk=True, p_manifold=0.5)),
    # direct lighting (E S* D L) the side pass's, the chains the rest (path_space_split.h
    # path_direct_only): with the bidirectional mutation alone, and with the walk
    ("cbox", dict(p_lens=0.0, p_caustic=0.0, split_direct=True)),
    ("glass-ball", dict(p_lens=0.3, p_caustic=0.1, manifold_walk=True, p_manifold=0.5, split_direct=True)),
    # the camera pool (boot_camera): three quarters of the bootstrap camera paths with s = 0 alone
    ("glass-ball", dict(p_lens=0.3, p_caustic=0.1, manifold_walk=True, p_manifold=0.5, split_direct=True,
                        boot_camera=0.75)),
])
def test_mlt_matches_reference(device, name, kw):
    # R = 8 independent runs of 32 mutations per pixel (own bootstrap and b each). Image
    # mean: b (BDPT's passes, SE ~0.3%) plus the direct image at 256 spp; 2% catches a
    # factor 1.05. Per 16x16 tile: t of the replicate mean against the reference, Sidak
    # alpha = 0.01 over 16 tiles, 7 degrees of freedom (with 4, a tile whose replicates
    # happen to agree closely gives a large t: measured |t| 10 on an unbiased tile); a wrong
    # transition ratio moves light between tiles (each mutation's T sabotaged in turn fails
    # this test).
    R = 8
    runs = _runs(name, R, kw, 20, 32)
    imgs = np.array([r.image for r in runs])
    ref = read_image(os.path.join(REFS, name + ".exr"))[:, :, :3]       # tests/refs
    ref = block_mean(ref, ref.shape[0] // 64)
    means = (imgs.mean((1, 2)) @ LUM) / (ref.mean((0, 1)) @ LUM)
    assert np.all(np.abs(means - 1) < 0.02), means
    t, t_crit = tile_t_vs_reference(imgs, ref, 16, 0.01)
    assert np.max(np.abs(t)) < t_crit, (t, t_crit)
    per_run = np.array([block_mean(i, 16).mean(-1) for i in imgs]) / block_mean(ref, 16).mean(-1)
    tiles, se = per_run.mean(0), per_run.std(0, ddof=1) / np.sqrt(R)
    # and no tile off by more than 10% where the runs are that precise (4 SE where they are
    # not: glass-ball's corners, tile SE up to 5% at 32 mutations per pixel)
    assert np.all(np.abs(tiles - 1) < np.maximum(0.1, 4 * se)), (tiles, se)
    for r in runs:
        st = r.stats
        # a start whose path does not evaluate again is replaced (mlt.py start_paths): rare
        assert st["start_failures"] <= 2 and st["mutations"] == 32 * 64 * 64
        for kind, p in (("lens", kw["p_lens"]), ("caustic", kw["p_caustic"]),
                        ("manifold", kw.get("p_manifold", 0.3) if kw.get("manifold_walk") else 0.0)):
            k = st["mutation_kinds"][kind]
            assert (k["proposed"] > 0) == (p > 0)
        assert 0.05 < st["mutation_kinds"]["bidir"]["acceptance"] < 0.6
    if kw["p_caustic"] > 0:
        assert runs[0].stats["mutation_kinds"]["caustic"]["accepted"] > 0


@pytest.mark.parametrize("name,solved", [("glass-ball", False), ("glass-enclosed", False), ("glass-ball", True)])
def test_mlt_with_manifold_nee_matches_reference_mean(device, name, solved):
    # mlt with the manifold walk, split_direct and manifold_nee (the side pass renders
    # E S* D T* L with manifold next-event estimation): the image mean is b (BDPT's passes,
    # SE ~0.3%) plus the side pass's, so two runs of 8 mutations per pixel at 64 px give it
    # to ~0.5%: within 1% of tests/refs (a factor 1.05 on either part of glass-enclosed's
    # or glass-ball's image is over 1%; measured +0.05%, -0.32%). With split_solved (the
    # chains keep the paths E S* D T+ L the manifold solve does not make) on glass-ball too.
    kw = dict(p_lens=0.3, p_caustic=0.1, manifold_walk=True, p_manifold=0.5, split_direct=True, manifold_nee=True,
              split_solved=solved)
    runs = _runs(name, 2, kw, 30, 8)
    ref = read_image(os.path.join(REFS, name + ".exr"))[:, :, :3]
    mean = np.mean([r.image.mean((0, 1)) @ LUM for r in runs]) / (ref.mean((0, 1)) @ LUM)
    assert abs(mean - 1) < 0.01, (mean, [r.image.mean((0, 1)) @ LUM for r in runs], ref.mean((0, 1)) @ LUM)
    assert all(r.stats["manifold_nee"] and r.stats["split_direct"] and r.stats["split_solved"] == solved for r in runs)


def test_mlt_replays_bit_for_bit(device):
    # the same seed gives the same chains: every random number is rng(key, chain, iteration, dim)
    a = mltcl.render(small_cbox(32), integrator="mlt", spp=8, seed=5, max_depth=5, chains=256, bootstrap=1 << 13,
                     device=device)
    b = mltcl.render(small_cbox(32), integrator="mlt", spp=8, seed=5, max_depth=5, chains=256, bootstrap=1 << 13,
                     device=device)
    c = mltcl.render(small_cbox(32), integrator="mlt", spp=8, seed=6, max_depth=5, chains=256, bootstrap=1 << 13,
                     device=device)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_mlt_statistics_in_header_and_json(device, tmp_path):
    from mltcl.cli import main
    scene = os.path.join(ROOT, "tests", "data", "scenes", "tiny.xml")
    out = tmp_path / "m.exr"
    assert main(["render", scene, "--integrator", "mlt", "--spp", "2", "--max-depth", "5", "--chains", "64",
                 "--bootstrap", "4096", "-D", "res=16", "-q", "--stats", "-o", str(out)]) == 0
    st = json.load(open(str(out) + ".json"))
    assert [d["depth"] for d in st["depths"]] == [2, 3, 4, 5]
    assert set(st["mutation_kinds"]) == {"bidir", "lens", "caustic", "manifold"}
    assert st["mutation_kinds"]["manifold"]["proposed"] == 0 and st["p_manifold"] == 0.0     # off by default
    for row in st["mutation_kinds"].values():
        assert set(row) == {"proposed", "accepted", "not_applicable", "zero", "nonfinite", "acceptance"}
        assert row["accepted"] <= row["proposed"]
    assert sum(r["proposed"] for r in st["mutation_kinds"].values()) == st["mutations"] == 2 * 16 * 16
    meta = read_image_with_meta(str(out))[1]
    assert json.loads(meta["mutation_kinds"]) == st["mutation_kinds"]


@pytest.mark.parametrize("kw", [dict(p_lens=1.5), dict(p_lens=0.6, p_caustic=0.6), dict(chains=0),
                                dict(caustic_theta1=0.0), dict(direct_spp=0), dict(target="tonemapped"),
                                dict(boot_camera=0.95), dict(boot_camera=-0.1)])
def test_mlt_bad_parameters(device, kw):
    args = dict(spp=1, chains=64, bootstrap=4096, max_depth=5)
    args.update(kw)
    with pytest.raises(ParameterError):
        mltcl.render(small_cbox(16), integrator="mlt", device=device, **args)


def test_chain_lengths_follow_bdpt(device):
    # The bidirectional mutation changes the path length by -1, 0 or +1 with its real T; in
    # equilibrium the chains' recorded weight (expected-value splats) falls at length k in
    # the share b_k / b, where b_k is BDPT's estimate (an independent code: its passes'
    # per-length luminance). 1024 chains, 1024 mutations per pixel at 32 x 32 (1M mutations).
    # The chains' share has a standard error over the chains (chain_share_se: 0.8% relative
    # on length 2, 2.3% on 5, 7% on 8, which has 1% of the weight; seeds 8 to 12 gave
    # deviations of up to 1.4 of it). Bounds: 0.01 absolute, and 4 combined standard errors
    # (the share's and b_k's) with the share's SE at most 3% wherever the share is > 0.05:
    # a T off by a factor 1.05 per added vertex moves the shares of lengths 5-8 by 15-30%.
    sc = small_cbox(32)
    r = mltcl.render(sc, integrator="mlt", spp=1024, seed=8, chains=1024, bootstrap=1 << 16, p_lens=0.0,
                     p_caustic=0.0, device=device, return_result=True)
    d = r.stats["depths"]
    b = sum(x["b"] for x in d)
    for x in d:
        want, got, se = x["b"] / b, x["chain_share"], x["chain_share_se"]
        se = np.hypot(se, want * x["b_se"] / x["b"])
        assert abs(got - want) < 0.01, (x["depth"], got, want)
        assert abs(got - want) < 4 * se, (x["depth"], got, want, se)
        if want > 0.05:
            assert se < 0.03 * want, (x["depth"], se, want)
    assert r.stats["autocorrelation"]["log_I"] < 0.95
