"""Multiplexed MLT (Hachisuka, Kaplanyan and Dachsbacher 2014) over BDPT: primary-sample
chains (the Metropolis engine, kernels/mlt/primary_sample.h) whose target is one BDPT
strategy of a fixed path length, picked by a primary-sample coordinate
(kernels/integrators/mmlt.cl).

Every chain has a path length k (its tag) for its whole life. The bootstrap is a candidate
pool (CandidatePool): point i explores length depth_lo + i mod n_depths and gives every
strategy of that length as a start candidate; per length k its points estimate b_k, the
image of the paths of k segments integrated over the film. b_k is the cross-fitted
combination (cross_fit) of that estimate and BDPT's (length_means), fixed for the render.
Chains are allotted to the lengths in proportion to b_k (at least one per length that
carries light), and each length's chains start from its own candidates, resampled in
proportion to their weights.

Rounds: the chains restart from a fresh, independent pool every round (each its own part
of the bootstrap stream). Each round's starts are resampled in proportion to f from its
own pool, so (Veach 1997, sec. 11.3.2) each round's image is an unbiased estimate; the
film averages the rounds weighted by their mutations. Every pool also adds its points to
b_k, so the BDPT passes can stay at their minimum share of the time.

Normalisation per length (as Tungsten's multiplexed_mlt does, so that the split of chains
between lengths cannot bias the image, pbrt-v4 #525): the image of length k is
    (W H / N_k) * sum over its mutations of w L / (I / b_k + p_mis),
N_k its mutations. The engine computes scale_c * w L / (I / b_c + p_mis) per chain, with
b_c = b_k and scale_c = chains / chains_k, and the film is scaled by W H / N (all mutations).
"""
from __future__ import annotations

import functools
import time as _time
from typing import List, Optional

import numpy as np
import pyopencl as cl

from mltcl.checkpoint import ChainCheckpoints
from mltcl.device.constants import NULL, SPLAT
from mltcl.device.kernel_args import MMLT_INIT_CHAINS, MMLT_LAYOUT, MMLT_POOL, MMLT_TARGET
from mltcl.errors import BootstrapError, ParameterError
from mltcl.integrators.base import ProgressFn, RenderResult, begin, keep_partial
from mltcl.integrators.chain_engine import RNG_BOOTSTRAP, u32_key
from mltcl.integrators.chain_setup import (PSS_STATS, bootstrap_setting, chain_engine, chain_job, pss_settings,
                                           pss_steps, pss_summary)
from mltcl.integrators.normalisation import (NORM_REL_SE, NORM_SAMPLES, NORM_TIME_SHARE, NORM_TIME_SHARE_MAX,
                                            length_means, norm_max_samples)
from mltcl.integrators.passes import UNBOUNDED_CAP, BdptPass, BdptSettings, side_image, world_sphere
from mltcl.integrators.primary_sample import (Bootstrap, PrimarySampleChains, chain_film_budget, kept_starts,
                                            pss_counts, run_chains, systematic_resample)
from mltcl.integrators.spec import COMMON, UNBOUNDED_DEPTH, IntegratorSpec, Stat, int_setting
from mltcl.phases import chains_resumed, image_of, phases_of
from mltcl.signals import critical

ENTRY = "integrators/mmlt.cl"
# Paths of one segment (the camera sees an emitter) are rendered apart, by BDPT's (0, 2)
# strategy at settings.direct_spp samples per pixel (as Mitsuba's MLT renders direct light
# apart): one ray per sample, stratified by pixel, where chains would sit on the emitter's
# pixels (on cbox they took 56% of the chains).
# Chains on a CPU (a GPU: pssmlt's default). More, shorter chains make smaller blotches, as
# long as the pool keeps them apart (few chains starting from the same candidate): ajar at
# 64 mutations per pixel, relMSE (seeds 1, 2): 4096 chains, 2^18 pool points: 0.097, 0.099;
# 16384, 2^19: 0.065, 0.064; 32768, 2^19: 0.059, 0.062 (52% of the chains start apart);
# 32768, 2^20: 0.051 (12 s of pool on a loaded machine). But shorter chains carry more of
# the pool's start-up error: slit at 64 mutations per pixel (one bright candidate can draw
# hundreds of chains): 4096, 2^18: 1.34, 0.38; 16384, 2^19: 6.4, 0.36; 32768, 2^20: 5.6.
CPU_CHAINS = 16384
# pool points per chain in each round (the pool's default size, at least 2^17 points); a
# render of one round (no length restarts) draws its starts from a pool of
# POOL_PER_CHAIN_ONE_ROUND points per chain, at least 2^18 (slit at 60 s: relMSE 0.28 from
# 2^17 points, 0.14 from 2^19)
POOL_PER_CHAIN = 8
POOL_MIN_LOG2 = 17
POOL_PER_CHAIN_ONE_ROUND = 32
POOL_MIN_ONE_ROUND_LOG2 = 18

# Rounds. Long chains carry their stuck states (a chain on a rare bright path splats it
# for hundreds of steps) into the image; fresh starts from a new pool cut those runs
# short. ajar at 512 mutations per pixel, 2^19-point pools, variance over seed pairs: 1
# round 0.0121, 8 rounds 0.0077. ajar at 60 s, relMSE (seeds 1, 2), pools about 20% of the
# time: one round of 2^19 points 0.0122 (BDPT passes at 25% for b); 8 rounds of 2^19
# points 0.0093, 0.0084; 16 of 2^18: 0.0082, 0.0079; 40 of 2^17: 0.0073, 0.0068; 64 of
# 2^16: 0.0079, 0.0079. With a time budget the pools take about POOL_TIME_SHARE of it
# (rounds = that time / the first pool's); with an spp budget a round is ROUND_MUTATIONS
# mutations per chain. At most what MAX_ROUND_STARTS_BYTES of start indices hold, and what
# 32-bit candidate indices (cap + 1) * point allow.
POOL_TIME_SHARE = 0.2
ROUND_MUTATIONS = 64
MAX_ROUND_STARTS_BYTES = 64 << 20
# A length's chains restart only where its pool gives them distinct starts: slit's pools
# have effective sample sizes of 0.00-0.05 per chain (one bright candidate draws hundreds
# of chains; 10 rounds at 60 s: relMSE 0.29 against one round's 0.14), ajar's 0.10-1.6.
RESTART_ESS = 0.08
KEEP_CHAIN = NULL["NULL_INDEX"]         # a start index: the chain keeps its state
# with a time budget, the rounds' length (iterations) is fixed once the chains have run
# this long (their rate measured)
ROUND_CALIBRATE_S = 1.0
# points per launch of the first pool (a stop keeps the launches done)
POOL_PHASE_BATCH = 1 << 16



def layout(dev, prg):
    """(primary-sample dimensions, first film coordinate, strategy coordinate) of the
    compiled program (kernels/integrators/mmlt.cl mmlt_layout)."""
    buf = dev.empty(12)
    dev.launch(cl.Kernel(prg, MMLT_LAYOUT.name), 1, *MMLT_LAYOUT.bind(out=buf))
    out = np.empty(3, np.uint32)
    cl.enqueue_copy(dev.queue, out, buf).wait()
    return int(out[0]), int(out[1]), int(out[2])


def allot_counts(I: np.ndarray, tags: np.ndarray, depths: List[int], n_chains: int, b=None) -> np.ndarray:
    """Chains per length (in the order of ``depths``): one for each path length with b_k > 0
    and a sample with I > 0 (its light would otherwise be lost), the rest in proportion to
    b_k (largest-remainder rounding; b: given per length, else the mean I of each length's
    samples)."""
    I = I.astype(np.float64)
    if b is None:
        b = [I[tags == k].mean() if np.any(tags == k) else 0.0 for k in depths]
    b = np.array(b, np.float64)
    b = np.where([np.any(I[tags == k] > 0) for k in depths], b, 0.0)
    live = b > 0
    share = (n_chains - int(live.sum())) * b / b.sum()
    n = np.floor(share).astype(np.int64)
    rest = n_chains - int(live.sum()) - int(n.sum())
    if rest > 0:
        n[np.argsort(-(share - n), kind="stable")[:rest]] += 1
    return np.where(live, n + 1, 0)


def resample_group(w: np.ndarray, nk: int, u: float) -> Optional[np.ndarray]:
    """nk indices into w by systematic resampling ∝ w (int64; empty for nk = 0), None where
    nk > 0 but no weight is positive."""
    if nk == 0:
        return np.zeros(0, np.int64)
    if not np.any(w > 0):
        return None
    return systematic_resample(w, int(nk), u).astype(np.int64)


def resample_by_length(I: np.ndarray, tags: np.ndarray, depths: List[int], counts, u: float) -> List[Optional[np.ndarray]]:
    """Per length (in the order of ``depths``), counts[k] sample indices by resample_group of
    that length's samples; None where a length with chains has no sample with I > 0."""
    I = I.astype(np.float64)
    out = []
    for k, nk in zip(depths, counts):
        idx = np.flatnonzero(tags == k)
        j = resample_group(I[idx], nk, u)
        out.append(None if j is None else idx[j].astype(np.uint32))
    return out


def allot_chains(I: np.ndarray, tags: np.ndarray, depths: List[int], n_chains: int, u: float, b=None):
    """The chains' start samples: allot_counts chains per length, each length's by
    resample_by_length. Returns the sample indices, grouped by length in the order of
    ``depths``."""
    parts = resample_by_length(I, tags, depths, allot_counts(I, tags, depths, n_chains, b), u)
    return np.concatenate([p for p in parts if p is not None]).astype(np.uint32)


def cross_fit(halves):
    """Unbiased combination of independent unbiased estimates of one mean. ``halves``: per
    estimator two independent halves, each (mean, per-sample variance, samples). Weighting
    each estimate by its own variance estimate biases the result (on heavy tails a high mean
    comes with a high variance, so it gets less weight: the mean came out 16% low on slit);
    here each half's means are combined with inverse-variance weights from the other half
    (independent of them), and the two combinations averaged. A half that saw no variation
    gets no weight (all of them none: weights by samples). Returns (estimate, its standard
    error from the per-sample variances of all samples)."""
    est = []
    for h in (0, 1):
        m = np.array([e[h][0] for e in halves])
        n = np.array([e[h][2] for e in halves], np.float64)
        var_other = np.array([e[1 - h][1] for e in halves])
        w = np.where(var_other > 0, n / np.where(var_other > 0, var_other, 1.0), 0.0)
        if not w.sum() > 0:
            w = n
        est.append(float((w * m).sum() / w.sum()) if w.sum() > 0 else 0.0)
    prec = 0.0
    for e in halves:
        n = e[0][2] + e[1][2]
        v = (e[0][1] * e[0][2] + e[1][1] * e[1][2]) / n if n else 0.0
        prec += n / v if v > 0 else 0.0
    return 0.5 * (est[0] + est[1]), (float(1 / np.sqrt(prec)) if prec > 0 else 0.0)


def moments(x: np.ndarray):
    """(mean, per-sample variance, samples) of x."""
    return (float(x.mean()), float(x.var(ddof=1)), len(x)) if len(x) > 1 else (float(x.sum()), 0.0, len(x))


class CandidatePool:
    """The bootstrap of mmlt (Tungsten's and pbrt's start-state pool): n points of the
    bootstrap stream, point i exploring length k = depth_lo + i mod n_depths, each with
    every strategy s of that length as a candidate of weight f[i, s] = f_k (mmlt_pool), at
    candidate index (cap + 1) i + s. Per length, the mean over points of
    g_i = sum_s f[i, s] / n_strat is BDPT's (MIS-combined) estimate of b_k from paths of
    exactly that layout, far less noisy than one strategy per point, and the pool holds
    n_strat candidates per point for one subpath pair's work. g (float32) is what the
    checkpoint keeps (the engine's Bootstrap); the candidates only serve the chains' start."""

    def __init__(self, g: np.ndarray, depths: List[int], seconds: float, key: int, f=None, first: int = 0):
        self.g, self.f, self.depths, self.seconds, self.key, self.first = g, f, depths, seconds, key, first
        self.tag = (depths[0] + (first + np.arange(len(g))) % len(depths)).astype(np.uint32)

    @classmethod
    def render(cls, dev, prg, target, key: int, n: int, depths: List[int], cap: int, batch: int = 1 << 16,
               first: int = 0, records: bool = False):
        """Points first .. first + n - 1 of the bootstrap stream. ``records``: also their
        strategies' splat records (the non-empty ones, SPLAT rows, in ``records``): the
        pool's BDPT image of each point's length."""
        t0 = _time.perf_counter()
        width = cap + 1
        f = np.empty((n, width), np.float32)
        m_max = min(batch, n)
        buf = dev.empty(4 * width * m_max)
        rec_buf = dev.empty(SPLAT.nbytes * width * m_max if records else 4)
        knl = cl.Kernel(prg, MMLT_POOL.name)
        kept = []
        for base in range(0, n, m_max):
            m = min(m_max, n - base)
            dev.launch(knl, m, *MMLT_POOL.bind(target=target, key=key, index_base=first + base, n=m, out_f=buf,
                                               records=int(records), out_rec=rec_buf))
            cl.enqueue_copy(dev.queue, f[base:base + m], buf).wait()
            if records:
                rec = np.empty(SPLAT.floats * width * m, np.float32)
                cl.enqueue_copy(dev.queue, rec, rec_buf).wait()
                kept.append(SPLAT.kept(rec))
        tag = depths[0] + (first + np.arange(n)) % len(depths)
        g = (f.astype(np.float64).sum(1) / np.where(tag == 1, 1, tag + 1)).astype(np.float32)   # mmlt_strategies
        pool = cls(g, depths, _time.perf_counter() - t0, key, f=f, first=first)
        pool.records = np.concatenate(kept) if kept else None
        return pool

    def halves(self, k: int):
        """The two independent halves (alternate points) of length k as (mean, variance, n)."""
        g = self.g[self.tag == k].astype(np.float64)
        return moments(g[0::2]), moments(g[1::2])

    def candidates(self, k: int) -> Optional[int]:
        """Candidates of length k that carry light (None for a pool restored from a checkpoint)."""
        return None if self.f is None else int(np.count_nonzero(self.f[self.tag == k] > 0))

    def counts(self, n_chains: int, b) -> np.ndarray:
        """Chains per length (allot_counts over the candidates)."""
        return allot_counts(self.f.reshape(-1), np.repeat(self.tag, self.f.shape[1]), self.depths, n_chains, b)

    def starts(self, counts, u: float) -> List[Optional[np.ndarray]]:
        """Per length, its chains' start candidates (global candidate indices (cap + 1) point +
        s) by resample_group of its candidates; None for a length with chains but no live
        candidate here. (resample_by_length's result, from each length's rows directly.)"""
        width = self.f.shape[1]
        out = []
        for k, nk in zip(self.depths, counts):
            rows = np.flatnonzero(self.tag == k)
            j = resample_group(self.f[rows].reshape(-1).astype(np.float64), nk, u)
            out.append(None if j is None else ((self.first + rows[j // width]) * width + j % width).astype(np.uint32))
        return out

    def variance_of_b(self) -> float:
        """The variance of this pool's estimate of b = sum over the lengths of b_k (its points
        are independent, each of one length)."""
        v = 0.0
        for k in self.depths:
            g = self.g[self.tag == k].astype(np.float64)
            v += g.var(ddof=1) / len(g) if len(g) > 1 else 0.0
        return v

    @staticmethod
    def join(pools: List["CandidatePool"]) -> "CandidatePool":
        """The pools of every round as one (their points are consecutive), without candidates."""
        return CandidatePool(np.concatenate([p.g for p in pools]), pools[0].depths, sum(p.seconds for p in pools),
                             pools[0].key, first=pools[0].first)

    def bootstrap(self) -> Bootstrap:
        """The pool as the engine's Bootstrap (kept in checkpoints with the chains): per point g
        and its length."""
        b = float(sum(self.g[self.tag == k].astype(np.float64).mean() for k in self.depths if np.any(self.tag == k)))
        return Bootstrap(len(self.g), self.g, b, 0.0, self.seconds, self.key, self.tag)

    @classmethod
    def of_bootstrap(cls, bs: Bootstrap, depths: List[int]):
        return cls(bs.I, depths, bs.seconds, bs.key)


class PoolChains(PrimarySampleChains):
    """PrimarySampleChains whose chains start from pool candidates (kernels/integrators/mmlt.cl
    mmlt_init_chains): indices are candidate indices (cap + 1) point + strategy."""

    def init_chains(self, indices: Optional[np.ndarray] = None) -> np.ndarray:
        if indices is None:
            raise ParameterError("mmlt chains start from candidates chosen by allot_chains")
        cand = np.ascontiguousarray(indices, np.uint32)
        self.boot_index = kept_starts(self.boot_index, cand)
        self.dev.launch(cl.Kernel(self.prg, MMLT_INIT_CHAINS.name), self.n_chains, *MMLT_INIT_CHAINS.bind(
            target=self.target, key=self.key_boot, n_chains=self.n_chains, n_dims=self.n_dims, aos=int(self.aos),
            candidate=self.dev.buffer(cand), u_cur=self.u_buf, chain_I=self.I_buf, chain_L=self.L_buf,
            chain_film=self.film_buf, chain_tag=self.tag_buf))
        cl.enqueue_copy(self.dev.queue, self.tags, self.tag_buf).wait()
        self.set_norm(np.full(self.n_chains, self.bootstrap_result.b), np.ones(self.n_chains))
        return cand


def make_engine(c, n: int, offset: int = 0, *, cap: int, depth_lo: int, n_depths: int, world, n_dims: int,
                steps, seed: int):
    """The PoolChains of n chains from chain ``offset`` on RenderContext c."""
    target = MMLT_TARGET.bind(scene=c.scene_args, world=world, depth_lo=depth_lo, n_depths=n_depths)
    return PoolChains(c.device, c.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap}), target, n_dims, steps, n, seed,
                      chain_offset=offset)


class DepthNorm:
    """Per-length b_k and the chains' normalisation, fixed for the render: the cross-fitted
    combination (cross_fit) of two unbiased estimates, BDPT's (length_means, two independent
    passes: every strategy of a sample counts, every length from one sample) and the
    candidate pool's."""

    def __init__(self, eng, depths: List[int], pool: CandidatePool, bd_halves):
        self.eng, self.depths, self.pool = eng, depths, pool
        self.b, self.b_se, self.b_pool, self.b_bdpt, self.b_bdpt_se = {}, {}, {}, {}, {}
        for k in depths:
            bd = [(float(m[k - 1]), float(v[k - 1]), int(n)) for m, v, n in bd_halves]
            pool_h = pool.halves(k)
            self.b[k], self.b_se[k] = cross_fit([bd, pool_h])
            self.b_bdpt[k], self.b_bdpt_se[k] = cross_fit([bd])
            self.b_pool[k] = cross_fit([pool_h])
        self.apply(eng)

    def apply(self, eng) -> None:
        """The chains' normalisation (b of their length, chains / chains of their length)."""
        tags = eng.tags
        self.chains = {k: int(np.count_nonzero(tags == k)) for k in self.depths}
        live = [self.b[int(k)] for k in tags]
        if not all(b > 0 for b in live):
            raise BootstrapError("a path length with chains has b = 0")
        scale = np.array([eng.n_chains / self.chains[int(k)] for k in tags], np.float64)
        eng.set_norm(np.array(live, np.float64), scale)


def bdpt_halves(ctx, cap: int, seed: int, rr_depth: int, time_budget: float, other_var: float = 0.0,
                max_samples: int = 0):
    """Two independent length_means passes (seeds derived from the render's, distinct from
    every render seed's BDPT stream), together the share of time_budget that NORM_TIME_SHARE
    .. NORM_TIME_SHARE_MAX and NORM_REL_SE ask for (no time budget: NORM_SAMPLES, on up to
    max_samples while NORM_REL_SE asks), counting the variance
    ``other_var`` of the pools' estimate of b it will be combined with: per pass (means,
    per-sample variances, samples)."""
    out = []
    for h in (1, 2):
        s = u32_key(seed, RNG_BOOTSTRAP + 16 * h) & 0x7FFFFFFF
        lm = length_means(ctx, cap, NORM_SAMPLES // 2, s, rr_depth, min_seconds=NORM_TIME_SHARE * time_budget / 2,
                          max_seconds=NORM_TIME_SHARE_MAX * time_budget / 2, rel_se=NORM_REL_SE * np.sqrt(2.0),
                          other_var=2.0 * other_var, max_samples=max_samples // 2, step=f"normalisation_{h}")
        out.append((lm.mean, lm.var * max(lm.n - 1, 1), lm.n))   # length_means: the variance of the mean
    return out


def pool_phase(phases, image, dev, prg, target, key: int, depths: List[int], cap: int, n_boot: int, decide,
               direct: Optional[np.ndarray]) -> dict:
    """The first candidate pool as the render's step "pool" (mltcl/phases.py), POOL_PHASE_BATCH
    points per launch, each launch's points (g, f) recorded and its strategies' splat records
    added to the image's part "pool" (with the direct image: a complete image); after the
    first n_boot points ``decide(pool)`` gives (rounds, restart per length, the pool's
    points), and the pool grows to those points. A resumed render goes on from the points
    recorded. Returns the step's record: g, f, seconds, n_rounds, restart."""
    st = phases.enter("pool")
    if st is not None and int(st["done"]):
        return st
    points = int(st["points"]) if st is not None else 0
    g = [np.asarray(st["g"], np.float32)] if st is not None else []
    f = [np.asarray(st["f"], np.float32)] if st is not None else []
    seconds = float(st["seconds"]) if st is not None else 0.0
    decided = {k: st[k] for k in ("n_rounds", "restart", "n_total")} if st is not None and "n_total" in st else {}
    while True:
        goal = int(decided["n_total"]) if decided else n_boot
        if points >= goal:
            if decided:
                break
            n_rounds, restart, n_total = decide(CandidatePool(np.concatenate(g), depths, seconds, key,
                                                              f=np.concatenate(f)))
            decided = dict(n_rounds=np.asarray(n_rounds), restart=restart, n_total=np.asarray(n_total))
            continue
        m = min(POOL_PHASE_BATCH, goal - points)
        with critical():                 # a stop signal waits for the launch: its points are kept
            part = CandidatePool.render(dev, prg, target, key, m, depths, cap, first=points, records=image is not None)
            g, f = [np.concatenate(g + [part.g])], [np.concatenate(f + [part.f])]
            seconds += part.seconds
            points += m
            if image is not None:
                rec = part.records
                # each point counts len(depths) points: its length's share of them (exact to one point in N_k)
                image.add_uniform("pool", SPLAT.cols(rec, "x", "y"), SPLAT.cols(rec, "r", "g", "b") * len(depths), m,
                                  1.0 / len(depths), addend=direct)
            phases.put("pool", g=g[0], f=f[0], points=points, seconds=seconds, **decided)
    phases.put("pool", done=True, g=g[0], f=f[0], points=points, seconds=seconds, **decided)
    return phases.get("pool")


def _direct_image(ctx, job, spp: int, seed: int, rr_depth: int) -> np.ndarray:
    """Paths of one segment by BDPT's (0, 2) strategy, on the render's devices or cluster
    (without its checkpoint: the result goes into the mmlt checkpoint)."""
    return side_image(ctx, job, BdptPass, BdptSettings(spp=spp, seed=seed, max_depth=1, rr_depth=rr_depth,
                                                               only_s=0))


def round_count(settings, pool_seconds: float, n_chains: int, n_pixels: int, n_boot: int, cap: int) -> int:
    """The render's rounds: settings.rounds, else with a time budget POOL_TIME_SHARE of it over
    the first pool's time, with an spp budget one per ROUND_MUTATIONS mutations per chain;
    at most what MAX_ROUND_STARTS_BYTES and 32-bit candidate indices allow."""
    fit = max(1, min(0xFFFFFFFF // ((cap + 1) * n_boot), MAX_ROUND_STARTS_BYTES // (4 * n_chains)))
    if settings.rounds is not None:
        if settings.rounds > fit:
            raise ParameterError(f"rounds must be at most {fit} with {n_chains} chains and {n_boot} pool points "
                                 f"of {cap + 1} candidates (32-bit candidate indices, {MAX_ROUND_STARTS_BYTES >> 20} "
                                 f"MiB of start indices), got {settings.rounds}; use fewer rounds, chains or "
                                 "bootstrap points")
        return int(settings.rounds)
    if settings.time is not None:
        n = int(POOL_TIME_SHARE * settings.time / max(pool_seconds, 1e-6))
    else:
        n = int(round(int(settings.spp) * n_pixels / n_chains / ROUND_MUTATIONS))
    return max(1, min(n, fit))


def round_iterations(settings, n_rounds: int, n_chains: int, n_pixels: int) -> int:
    """Iterations per round with an spp budget (the last round takes what is left); -1 with
    a time budget (measured once the chains run, Rounds)."""
    if n_rounds == 1 or settings.time is not None:
        return -1
    total = -(-int(settings.spp) * n_pixels // n_chains)
    return max(1, -(-total // n_rounds))


def restarting(pool0: CandidatePool, counts) -> dict:
    """Per length: whether its chains restart each round, i.e. whether pool0's candidates
    of that length have an effective sample size (sum f)^2 / sum f^2 of at least
    RESTART_ESS per chain of the length."""
    out = {}
    for k, nk in zip(pool0.depths, counts):
        f = pool0.f[pool0.tag == k].reshape(-1).astype(np.float64)
        sq = float((f * f).sum())
        out[k] = bool(nk > 0 and sq > 0 and f.sum() ** 2 / sq >= RESTART_ESS * nk)
    return out


def round_starts(pool0: CandidatePool, n_rounds: int, counts, restart: dict, seed: int, dev, prg, target, cap: int,
                 phases=None):
    """The chains' starts of every round, (n_rounds, n_chains) candidate indices, ``counts``
    chains per length: round 0 from pool0, round r resampled from its own pool r (points
    r n .. (r + 1) n - 1 of the bootstrap stream), rendered here in turn (its candidates
    freed once drawn). A length that does not ``restart``, or has no live candidate in pool
    r, keeps its chains (NULL_INDEX). Returns (starts, all pools joined, live candidates per
    length summed over the pools). With ``phases`` (the render's, mltcl/phases.py) the rounds
    so far are its step "rounds", recorded after every round (a resumed render goes on from
    them)."""
    rng = np.random.default_rng([seed, 0x5EED])
    n = len(pool0.g)
    pools, rows = [], []
    per_round = []                  # live candidates per length, in the order of pool0.depths
    st = phases.enter("rounds", "pool") if phases is not None else None
    if st is not None:              # resumed: the rounds done, their pools' b estimates (g)
        rows = list(np.asarray(st["rows"], np.uint32))
        per_round = list(np.asarray(st["candidates"], np.int64))
        g, secs = np.asarray(st["g"], np.float32), np.asarray(st["seconds"], np.float64)
        for r in range(len(rows)):
            rng.random()
            pools.append(pool0 if r == 0 else CandidatePool(g[(r - 1) * n:r * n], pool0.depths, float(secs[r]),
                                                            pool0.key, first=r * n))
    for r in range(len(rows), n_rounds):
        with critical():            # a stop signal waits for the round: its starts are kept
            p = pool0 if r == 0 else CandidatePool.render(dev, prg, target, pool0.key, n, pool0.depths, cap,
                                                          first=r * n)
            parts = p.starts(counts, rng.random())
            if r:
                parts = [q if q is not None and restart[k] else np.full(nk, KEEP_CHAIN, np.uint32)
                         for q, k, nk in zip(parts, p.depths, counts)]
            rows.append(np.concatenate(parts).astype(np.uint32))
            per_round.append(np.array([p.candidates(k) for k in p.depths], np.int64))
            if r:
                p.f = None
            pools.append(p)
            if phases is not None:
                phases.put("rounds", rows=np.stack(rows), candidates=np.stack(per_round),
                           g=np.concatenate([q.g for q in pools[1:]] or [np.zeros(0, np.float32)]),
                           seconds=np.array([q.seconds for q in pools]))
    candidates = dict(zip(pool0.depths, (int(c) for c in np.sum(per_round, 0))))
    return np.stack(rows).astype(np.uint32), CandidatePool.join(pools), candidates


class Rounds:
    """After every launch (ChainCheckpoints' ``then``): restart the chains from the next
    round's starts once they have run its iterations (``end``: where the current round
    ends, for run_chains to stop a launch there). With a time budget the rounds' length is
    set once the chains have run ROUND_CALIBRATE_S: the iterations the rest of the budget
    allows at the rate so far, over the rounds (kept in ``extra``, the checkpoint's)."""

    def __init__(self, eng, norm: DepthNorm, starts: np.ndarray, budget, iters: int, extra: dict):
        self.norm, self.starts, self.budget, self.iters, self.extra = norm, starts, budget, int(iters), extra
        self.current = 0 if self.iters <= 0 else min(len(starts) - 1, eng.iteration // self.iters)
        self.t0, self.it0 = budget.elapsed, eng.iteration

    def end(self, eng) -> Optional[int]:
        if self.iters <= 0 or self.current >= len(self.starts) - 1:
            return None
        return (self.current + 1) * self.iters

    def __call__(self, eng) -> None:
        if len(self.starts) == 1:
            return
        if self.iters <= 0:
            el = self.budget.elapsed - self.t0
            if el < ROUND_CALIBRATE_S or eng.iteration <= self.it0:
                return
            rate = (eng.iteration - self.it0) / el
            total = eng.iteration + rate * max(0.0, self.budget.time_s - self.budget.elapsed)
            self.iters = max(1, int(np.ceil(total / len(self.starts))))
            self.extra["round_iterations"] = np.array([self.iters], np.int64)
        r = min(len(self.starts) - 1, eng.iteration // self.iters)
        if r > self.current:
            eng.restart_chains(self.starts[r])
            self.norm.apply(eng)
            self.current = r


def run_mmlt(ctx, settings: MmltSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    max_depth, rr_depth, seed = begin(SPEC.settings, settings)
    cap = UNBOUNDED_CAP if max_depth == UNBOUNDED_DEPTH else max_depth
    if settings.depth is not None:
        if settings.depth > cap:
            raise ParameterError(f"depth must be at most max_depth = {cap}, got {settings.depth!r}")
        depths = [int(settings.depth)]
    else:
        depths = list(range(1 if cap == 1 else 2, cap + 1))
    direct_spp = settings.direct_spp if settings.depth is None and depths[0] > 1 else 0
    p_large = float(settings.p_large)
    dev, ps = ctx.device, ctx.packed
    w, h = ps.width, ps.height
    chosen = SPEC.choose(settings, dev)
    n_chains, n_boot = int(chosen.chains), int(chosen.bootstrap)
    prg = ctx.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap})
    n_dims, film_x, _ = layout(dev, prg)
    world = world_sphere(ctx.scene)
    steps = pss_steps(settings, n_dims, w, h, film_x)

    def target_of(c):
        return MMLT_TARGET.bind(scene=c.scene_args, world=world, depth_lo=depths[0], n_depths=len(depths))

    # picklable: cluster workers build their own engines (mltcl/cluster_mlt.py)
    make = functools.partial(make_engine, cap=cap, depth_lo=depths[0], n_depths=len(depths), world=world,
                             n_dims=n_dims, steps=steps, seed=seed)
    t_start = _time.perf_counter()
    job = chain_job(ctx, "mmlt", cluster=True)
    eng = chain_engine(job, make, n_chains, seed, n_dims, n_boot * (cap + 1))
    key = u32_key(seed, RNG_BOOTSTRAP)
    resumed = chains_resumed(job)
    phases = phases_of(job)
    if not resumed:
        direct = None
        if direct_spp:
            direct = phases.run("direct", lambda: {"image": _direct_image(ctx, job, direct_spp, seed, rr_depth)})["image"]

        def decide(pool0):
            """(rounds, restart per length, the first pool's points) from its first n_boot points."""
            n_rounds = round_count(settings, pool0.seconds, n_chains, w * h, n_boot, cap)
            if settings.rounds is None:        # chains of lengths whose pool gives them distinct starts
                restart = restarting(pool0, pool0.counts(n_chains, None))
                n_rounds = n_rounds if any(restart.values()) else 1
                n_total = n_boot
                if n_rounds == 1 and settings.bootstrap is None:   # one round: a larger pool
                    n_total = max(n_boot, POOL_PER_CHAIN_ONE_ROUND * n_chains, 1 << POOL_MIN_ONE_ROUND_LOG2)
            else:
                restart, n_total = dict.fromkeys(depths, True), n_boot
            return n_rounds, np.array([restart[k] for k in depths]), n_total
        st = pool_phase(phases, image_of(ctx), dev, prg, target_of(ctx), key, depths, cap, n_boot, decide, direct)
        pool0 = CandidatePool(np.asarray(st["g"], np.float32), depths, float(st["seconds"]), key,
                              f=np.asarray(st["f"], np.float32))
        n_rounds = int(st["n_rounds"])
        restart = dict(zip(depths, (bool(v) for v in st["restart"])))
        bd_halves = bdpt_halves(ctx, cap, seed, rr_depth, settings.time or 0.0,
                                other_var=pool0.variance_of_b() / n_rounds, max_samples=norm_max_samples(settings, w * h))
    else:                   # what those passes gave, from the checkpoint
        extra = ChainCheckpoints.extra_of(job.resume)
        bd_halves = list(zip(extra["bd_mean"], extra["bd_var"], (int(n) for n in extra["bd_n"])))
        direct = extra.get("direct")
    film, budget = chain_film_budget(ctx, settings, progress, t_start)
    ckpts = ChainCheckpoints(job, eng, film, budget, extra=dict(
        bd_mean=np.array([h[0] for h in bd_halves]), bd_var=np.array([h[1] for h in bd_halves]),
        bd_n=np.array([h[2] for h in bd_halves], np.int64), **({} if direct is None else {"direct": direct})))
    if not resumed:
        live = sum(1 for k in depths if pool0.candidates(k))
        if live == 0:
            raise BootstrapError(f"bootstrap found no light-carrying path in {n_boot} samples; "
                                 "is every emitter occluded or black?")
        if live > n_chains:
            raise ParameterError(f"chains must be at least the number of path lengths that carry light ({live}), "
                                 f"got {n_chains}")
        b_start = [cross_fit([[(float(m[k - 1]), float(v[k - 1]), int(n)) for m, v, n in bd_halves],
                              pool0.halves(k)])[0] for k in depths]
        counts = pool0.counts(n_chains, b_start)
        starts, pool, candidates = round_starts(pool0, n_rounds, counts, restart, seed, dev, prg, target_of(ctx), cap,
                                                phases=phases)
        phases.enter("start")
        eng.bootstrap_result = boot = pool.bootstrap()
        if hasattr(eng, "boot_share"):   # several devices (MultiEngine): the pool ran on the first, so
            eng.boot_share = np.full(len(eng.contexts), 1.0 / len(eng.contexts))    # equal blocks of chains
        eng.init_chains(starts[0])
        iters = round_iterations(settings, n_rounds, n_chains, w * h)
    else:
        ckpts.restore()        # the whole engine state (mltcl/checkpoint.py ChainCheckpoints)
        boot = eng.bootstrap_result
        pool = CandidatePool.of_bootstrap(boot, depths)
        starts, iters = extra["round_starts"], int(extra["round_iterations"][0])
        candidates = dict(zip(depths, (int(c) for c in extra["candidates"])))
    ckpts.extra.update(round_starts=starts, round_iterations=np.array([iters], np.int64),
                       candidates=np.array([candidates.get(k, 0) for k in depths], np.int64))
    norm = DepthNorm(eng, depths, pool, bd_halves)
    rounds = Rounds(eng, norm, starts, budget, iters, ckpts.extra)
    ckpts.then = rounds

    result = RenderResult(image=None)
    with keep_partial(result, budget):
        run_chains(eng, film, budget, p_large, settings.mis, after_launch=ckpts, round_end=rounds.end)
    ckpts.save()
    n_mut = eng.stats.mutations
    result.image = film.develop_splat(w * h / n_mut) if n_mut else np.zeros((h, w, 3), np.float32)
    if direct is not None:
        result.image = (result.image + direct).astype(np.float32)
    counts = eng.chain_counters()
    eng.counters()
    per_depth = []
    for k in depths:
        sel = eng.tags == k
        c = counts[sel].sum(0)
        b_pool, se_pool = norm.b_pool[k]
        n_k = int(np.count_nonzero(pool.tag == k))
        cd = pss_counts(c)
        pl, al, psm, asm = (cd[n] for n in ("proposed_large", "accepted_large", "proposed_small", "accepted_small"))
        per_depth.append({"depth": k, "b": norm.b[k], "b_se": norm.b_se[k], "b_bdpt": norm.b_bdpt[k],
                          "b_bdpt_se": norm.b_bdpt_se[k], "b_bootstrap": b_pool,
                          "b_bootstrap_se": se_pool, "bootstrap_samples": n_k,
                          "b_samples": n_k + sum(int(hh[2]) for hh in bd_halves),
                          "candidates": candidates.get(k, 0),
                          "distinct_starts": int(len(np.unique(np.asarray(eng.boot_index)[sel]))),
                          "chains": int(sel.sum()),
                          "acceptance_large": al / pl if pl else None,
                          "acceptance_small": asm / psm if psm else None})
    st = eng.stats.as_dict()
    el = _time.perf_counter() - t_start + ckpts.seconds_before
    b_total = float(sum(norm.b.values()))
    b_se = float(np.sqrt(sum(d["b_bootstrap_se"] ** 2 for d in per_depth)))
    result.stats = {
        "integrator": "mmlt", "seed": seed, "seconds": el, "chains": n_chains,
        "mutations_per_pixel": n_mut / (w * h), "spp": n_mut / (w * h),
        "bootstrap_samples": len(pool.g) // len(starts), "rounds": len(starts), "round_iterations": rounds.iters,
        "pool_points": len(pool.g), "b": b_total, "b_bootstrap": float(sum(d["b_bootstrap"] for d in per_depth)),
        "b_bootstrap_se": b_se, "b_samples": int(sum(d["b_samples"] for d in per_depth)),
        "bootstrap_seconds": boot.seconds, "p_large": p_large, "mis": bool(settings.mis),
        "pss_dims": n_dims, "max_depth": settings.max_depth, "rr_depth": rr_depth,
        "max_depth_effective": cap, "depth": settings.depth, "depths": per_depth, "direct_spp": direct_spp, **st,
    }
    if job.resume is not None:
        result.stats["resumed_from_spp"] = job.resume.header["n_samples"]
    if hasattr(eng, "device_share"):
        result.stats["device_share"] = eng.device_share()
    return result


def summary(st: dict) -> str:
    """Extra lines of the CLI's summary (SPEC.summary): pssmlt's, then per length."""
    lines = [pss_summary(st)]
    if st.get("rounds", 1) > 1:
        lines.append(f"  rounds: {st['rounds']} ({st['round_iterations']} iterations per chain each), "
                     f"{st['pool_points']} pool points in all")
    pct = lambda v: "  n/a" if v is None else f"{100 * v:4.1f}%"  # noqa: E731
    for d in st.get("depths", []):
        if d["chains"] or d["b"] > 0:
            lines.append(f"  length {d['depth']:2d}: b = {d['b']:.4g} +- {d['b_se']:.2g} (BDPT {d['b_bdpt']:.4g}, "
                         f"pool {d['b_bootstrap']:.4g}), {d['chains']} chains ({d['distinct_starts']} distinct "
                         f"starts), acceptance large "
                         f"{pct(d['acceptance_large'])}, small {pct(d['acceptance_small'])}")
    if st.get("direct_spp"):
        lines.append(f"  length  1 (camera sees an emitter): BDPT at {st['direct_spp']} spp")
    return "\n".join(lines)


# large steps are rarely accepted on hard scenes; fewer win (ajar, 32 mutations per pixel,
# relMSE: 0.163 with p_large 0.3, 0.155 with 0.1, seeds 1 and 2; at 60 s, p_large 0.05:
# 0.0099, 0.0094 against 0.1: 0.0096, 0.0091). Small steps twice pssmlt's (ajar at 60 s,
# seeds 1, 2: [1/4096, 1/512] 0.0110, 0.0107; [1/2048, 1/256] 0.0096, 0.0091; [1/1024,
# 1/128] 0.0099, 0.0096): a chain's step moves only the coordinates its strategies read.
SPEC = IntegratorSpec(
    "mmlt", "multiplexed MLT (Hachisuka et al. 2014): primary-sample chains over BDPT, one per path length",
    run_mmlt, COMMON + pss_settings(
        CPU_CHAINS, bootstrap_setting(
            "candidate-pool points: chain starts are resampled from the candidates, every strategy of a point "
            "one, one pool per round", POOL_PER_CHAIN, POOL_MIN_LOG2,
            f" per round (one round: max({POOL_PER_CHAIN_ONE_ROUND} x chains, 2^{POOL_MIN_ONE_ROUND_LOG2}))"),
        p_large=0.1, step_s1=1.0 / 2048.0, step_s2=1.0 / 256.0) + (
        int_setting("depth", None, "render only the paths of exactly this many segments", metavar="K",
                    default_words="every length up to max_depth"),
        int_setting("rounds", None, "restart the chains this many times from fresh candidate pools", metavar="N",
                    default_words=f"pools take about {POOL_TIME_SHARE:.0%} of a time budget; with spp, one round per "
                                  f"{ROUND_MUTATIONS} mutations per chain; 1 where no pool gives distinct starts"),
        int_setting("direct_spp", 16, "samples per pixel of the paths of one segment (the camera sees an "
                                      "emitter), rendered apart from the chains by BDPT's (0, 2) strategy"),
    ),
    stats=PSS_STATS + (
        Stat("depths", "per path length: b and its standard error, bootstrap samples, chains, acceptance "
                       "of large and small steps"),
        Stat("max_depth_effective", "the path-length capacity compiled (max_depth, or 32 for -1)"),
        Stat("direct_spp", "samples per pixel of the paths of one segment, rendered apart by BDPT (0: by chains)"),
        Stat("rounds", "rounds: the chains restarted from a fresh candidate pool each"),
        Stat("round_iterations", "iterations per chain per round (-1: one round)"),
        Stat("pool_points", "candidate-pool points of every round together")),
    summary=summary, rank=3)
MmltSettings = SPEC.settings_class()
