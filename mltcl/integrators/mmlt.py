"""Multiplexed MLT (Hachisuka, Kaplanyan and Dachsbacher 2014) over BDPT: primary-sample
chains (the Metropolis engine, kernels/integrators/mlt_engine.h) whose target is one BDPT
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
from mltcl.device.constants import MLT_COUNT
from mltcl.device.kernel_args import MMLT_INIT_CHAINS, MMLT_LAYOUT, MMLT_POOL, MMLT_TARGET
from mltcl.errors import BootstrapError, ParameterError
from mltcl.integrators import registry
from mltcl.integrators.base import ProgressFn, RenderResult, begin, keep_partial
from mltcl.integrators.bdpt import UNBOUNDED_CAP, length_means, world_sphere
from mltcl.integrators.mlt_engine import (RNG_BOOTSTRAP, Bootstrap, MltEngine, _u32_key, chain_film_budget,
                                         run_chains, systematic_resample)
from mltcl.integrators.pssmlt import chain_engine, chain_job, default_chains, pss_steps, summary as pssmlt_summary

ENTRY = "integrators/mmlt.cl"
# b_k comes from BDPT passes over the film: at least NORM_SAMPLES samples, and with a time
# budget at least NORM_TIME_SHARE of it; then on while the relative standard error of b is
# above NORM_REL_SE, up to NORM_TIME_SHARE_MAX of the budget (the image mean is b: its 1%
# accuracy needs it; ajar at 60 s, 8% of the time: b's error over 8 seeds had an SD of 0.8%)
NORM_SAMPLES = 1 << 17
NORM_TIME_SHARE = 0.08
NORM_TIME_SHARE_MAX = 0.25
NORM_REL_SE = 0.003
# Paths of one segment (the camera sees an emitter) are rendered apart, by BDPT's (0, 2)
# strategy at this many samples per pixel (as Mitsuba's MLT renders direct light apart):
# one ray per sample, stratified by pixel, where chains would sit on the emitter's pixels
# (on cbox they took 56% of the chains).
DIRECT_SPP = 16
# Chains on a CPU (a GPU: pssmlt's default). More, shorter chains make smaller blotches, as
# long as the pool keeps them apart (few chains starting from the same candidate): ajar at
# 64 mutations per pixel, relMSE (seeds 1, 2): 4096 chains, 2^18 pool points: 0.097, 0.099;
# 16384, 2^19: 0.065, 0.064; 32768, 2^19: 0.059, 0.062 (52% of the chains start apart);
# 32768, 2^20: 0.051 (12 s of pool on a loaded machine). But shorter chains carry more of
# the pool's start-up error: slit at 64 mutations per pixel (one bright candidate can draw
# hundreds of chains): 4096, 2^18: 1.34, 0.38; 16384, 2^19: 6.4, 0.36; 32768, 2^20: 5.6.
CPU_CHAINS = 16384
# pool points per chain (the pool's default size, at least 2^18 points)
POOL_PER_CHAIN = 32

#: settings (declared in mltcl/integrators/registry.py MMLT)
MmltSettings = registry.MMLT.settings_class()


def default_mmlt_chains(dev) -> int:
    return default_chains(dev) if dev.is_gpu else CPU_CHAINS


def layout(dev, prg):
    """(primary-sample dimensions, first film coordinate, strategy coordinate) of the
    compiled program (kernels/integrators/mmlt.cl mmlt_layout)."""
    buf = dev.empty(12)
    dev.launch(cl.Kernel(prg, MMLT_LAYOUT.name), 1, *MMLT_LAYOUT.bind(out=buf))
    out = np.empty(3, np.uint32)
    cl.enqueue_copy(dev.queue, out, buf).wait()
    return int(out[0]), int(out[1]), int(out[2])


def allot_chains(I: np.ndarray, tags: np.ndarray, depths: List[int], n_chains: int, u: float, b=None):
    """One chain for each path length with b_k > 0 and a sample with I > 0 (its light would
    otherwise be lost), the rest in proportion to b_k (largest-remainder rounding; b: given
    per length in the order of ``depths``, else the mean I of each length's samples); then
    each length's start samples by systematic resampling of its own samples ∝ I. Returns
    the sample indices, grouped by length in the order of ``depths``."""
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
    n = np.where(live, n + 1, 0)
    out = []
    for k, nk in zip(depths, n):
        if nk == 0:
            continue
        idx = np.flatnonzero(tags == k)
        out.append(idx[systematic_resample(I[idx], int(nk), u)])
    return np.concatenate(out).astype(np.uint32)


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


def _moments(x: np.ndarray):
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

    def __init__(self, g: np.ndarray, depths: List[int], seconds: float, key: int, f=None):
        self.g, self.f, self.depths, self.seconds, self.key = g, f, depths, seconds, key
        self.tag = (depths[0] + np.arange(len(g)) % len(depths)).astype(np.uint32)

    @classmethod
    def render(cls, dev, prg, target, key: int, n: int, depths: List[int], cap: int, batch: int = 1 << 16):
        """Points 0 .. n - 1 of the bootstrap stream."""
        t0 = _time.perf_counter()
        width = cap + 1
        f = np.empty((n, width), np.float32)
        m_max = min(batch, n)
        buf = dev.empty(4 * width * m_max)
        knl = cl.Kernel(prg, MMLT_POOL.name)
        for base in range(0, n, m_max):
            m = min(m_max, n - base)
            dev.launch(knl, m, *MMLT_POOL.bind(target=target, key=key, index_base=base, n=m, out_f=buf))
            cl.enqueue_copy(dev.queue, f[base:base + m], buf).wait()
        tag = depths[0] + np.arange(n) % len(depths)
        g = (f.astype(np.float64).sum(1) / np.where(tag == 1, 1, tag + 1)).astype(np.float32)   # mmlt_strategies
        return cls(g, depths, _time.perf_counter() - t0, key, f=f)

    def halves(self, k: int):
        """The two independent halves (alternate points) of length k as (mean, variance, n)."""
        g = self.g[self.tag == k].astype(np.float64)
        return _moments(g[0::2]), _moments(g[1::2])

    def candidates(self, k: int) -> Optional[int]:
        """Candidates of length k that carry light (None for a pool restored from a checkpoint)."""
        return None if self.f is None else int(np.count_nonzero(self.f[self.tag == k] > 0))

    def starts(self, n_chains: int, u: float, b) -> np.ndarray:
        """The chains' start candidates: allot_chains over the candidates."""
        return allot_chains(self.f.reshape(-1), np.repeat(self.tag, self.f.shape[1]), self.depths, n_chains, u, b=b)

    def bootstrap(self) -> Bootstrap:
        """The pool as the engine's Bootstrap (kept in checkpoints with the chains): per point g
        and its length."""
        b = float(sum(self.g[self.tag == k].astype(np.float64).mean() for k in self.depths if np.any(self.tag == k)))
        return Bootstrap(len(self.g), self.g, b, 0.0, self.seconds, self.key, self.tag)

    @classmethod
    def of_bootstrap(cls, bs: Bootstrap, depths: List[int]):
        return cls(bs.I, depths, bs.seconds, bs.key)


class PoolChains(MltEngine):
    """MltEngine whose chains start from pool candidates (kernels/integrators/mmlt.cl
    mmlt_init_chains): indices are candidate indices (cap + 1) point + strategy."""

    def init_chains(self, indices: Optional[np.ndarray] = None) -> np.ndarray:
        if indices is None:
            raise ParameterError("mmlt chains start from candidates chosen by allot_chains")
        cand = np.ascontiguousarray(indices, np.uint32)
        self.boot_index = cand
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


def bdpt_halves(ctx, cap: int, seed: int, rr_depth: int, time_budget: float):
    """Two independent length_means passes (seeds derived from the render's, distinct from
    every render seed's BDPT stream), together the share of time_budget (0: none) that
    NORM_TIME_SHARE .. NORM_TIME_SHARE_MAX and NORM_REL_SE ask for: per pass (means,
    per-sample variances, samples)."""
    out = []
    for h in (1, 2):
        s = _u32_key(seed, RNG_BOOTSTRAP + 16 * h) & 0x7FFFFFFF
        m, v, n = length_means(ctx, cap, NORM_SAMPLES // 2, s, rr_depth, min_seconds=NORM_TIME_SHARE * time_budget / 2,
                               max_seconds=NORM_TIME_SHARE_MAX * time_budget / 2, rel_se=NORM_REL_SE * np.sqrt(2.0))
        out.append((m, v * max(n - 1, 1), n))       # length_means gives the variance of the mean
    return out


def _direct_image(ctx, job, spp: int, seed: int, rr_depth: int) -> np.ndarray:
    """Paths of one segment by BDPT's (0, 2) strategy, on the render's devices or cluster
    (without its checkpoint: the result goes into the mmlt checkpoint)."""
    from mltcl.integrators import units
    from mltcl.integrators.bdpt import BdptSettings, run_bdpt
    saved, ctx.job = ctx.job, units.Job(contexts=job.contexts, client=job.client, scene=job.scene,
                                       scene_hash=job.scene_hash)
    try:
        return run_bdpt(ctx, BdptSettings(spp=spp, seed=seed, max_depth=1, rr_depth=rr_depth, only_s=0)).image
    finally:
        ctx.job = saved


def run_mmlt(ctx, settings: MmltSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    max_depth, rr_depth, seed = begin(registry.MMLT, settings)
    cap = UNBOUNDED_CAP if max_depth == registry.UNBOUNDED_DEPTH else max_depth
    if settings.depth is not None:
        if settings.depth > cap:
            raise ParameterError(f"depth must be at most max_depth = {cap}, got {settings.depth!r}")
        depths = [int(settings.depth)]
    else:
        depths = list(range(1 if cap == 1 else 2, cap + 1))
    direct_spp = DIRECT_SPP if settings.depth is None and depths[0] > 1 else 0
    p_large = float(settings.p_large)
    dev, ps = ctx.device, ctx.packed
    w, h = ps.width, ps.height
    n_chains = int(settings.chains) if settings.chains is not None else default_mmlt_chains(dev)
    n_boot = int(settings.bootstrap) if settings.bootstrap is not None else max(POOL_PER_CHAIN * n_chains, 1 << 18)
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
    if job.resume is None:
        direct = None
        if direct_spp:
            direct = _direct_image(ctx, job, direct_spp, seed, rr_depth)
        bd_halves = bdpt_halves(ctx, cap, seed, rr_depth, settings.time or 0.0)
    else:                   # what those passes gave, from the checkpoint
        extra = ChainCheckpoints.extra_of(job.resume)
        bd_halves = list(zip(extra["bd_mean"], extra["bd_var"], (int(n) for n in extra["bd_n"])))
        direct = extra.get("direct")
    film, budget = chain_film_budget(ctx, settings, progress, t_start)
    ckpts = ChainCheckpoints(job, eng, film, budget, extra=dict(
        bd_mean=np.array([h[0] for h in bd_halves]), bd_var=np.array([h[1] for h in bd_halves]),
        bd_n=np.array([h[2] for h in bd_halves], np.int64), **({} if direct is None else {"direct": direct})))
    if job.resume is None:
        pool = CandidatePool.render(dev, prg, target_of(ctx), _u32_key(seed, RNG_BOOTSTRAP), n_boot, depths, cap)
        eng.bootstrap_result = boot = pool.bootstrap()
        if hasattr(eng, "boot_share"):   # several devices (MultiEngine): the pool ran on the first, so
            eng.boot_share = np.full(len(eng.contexts), 1.0 / len(eng.contexts))    # equal blocks of chains
        live = sum(1 for k in depths if pool.candidates(k))
        if live == 0:
            raise BootstrapError(f"bootstrap found no light-carrying path in {n_boot} samples; "
                                 "is every emitter occluded or black?")
        if live > n_chains:
            raise ParameterError(f"chains must be at least the number of path lengths that carry light ({live}), "
                                 f"got {n_chains}")
        b_start = [cross_fit([[(float(m[k - 1]), float(v[k - 1]), int(n)) for m, v, n in bd_halves],
                              pool.halves(k)])[0] for k in depths]
        u = np.random.default_rng([seed, 0x5EED]).random()
        eng.init_chains(pool.starts(n_chains, u, b_start))
    else:
        ckpts.restore()        # the whole engine state (mltcl/checkpoint.py ChainCheckpoints)
        boot = eng.bootstrap_result
        pool = CandidatePool.of_bootstrap(boot, depths)
    norm = DepthNorm(eng, depths, pool, bd_halves)

    result = RenderResult(image=None)
    with keep_partial(result, budget):
        run_chains(eng, film, budget, p_large, settings.mis, after_launch=ckpts)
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
        pl, al = int(c[MLT_COUNT["proposed_large"]]), int(c[MLT_COUNT["accepted_large"]])
        psm, asm = int(c[MLT_COUNT["proposed_small"]]), int(c[MLT_COUNT["accepted_small"]])
        per_depth.append({"depth": k, "b": norm.b[k], "b_se": norm.b_se[k], "b_bdpt": norm.b_bdpt[k],
                          "b_bdpt_se": norm.b_bdpt_se[k], "b_bootstrap": b_pool,
                          "b_bootstrap_se": se_pool, "bootstrap_samples": n_k,
                          "b_samples": n_k + sum(int(hh[2]) for hh in bd_halves),
                          "candidates": pool.candidates(k),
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
        "bootstrap_samples": n_boot, "b": b_total, "b_bootstrap": float(sum(d["b_bootstrap"] for d in per_depth)),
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
    """Extra lines of the CLI's summary (registry.MMLT.summary): pssmlt's, then per length."""
    lines = [pssmlt_summary(st)]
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
