"""Multiplexed MLT (Hachisuka, Kaplanyan and Dachsbacher 2014) over BDPT: primary-sample
chains (the Metropolis engine, kernels/integrators/mlt_engine.h) whose target is one BDPT
strategy of a fixed path length, picked by a primary-sample coordinate
(kernels/integrators/mmlt.cl).

Every chain has a path length k (its tag) for its whole life. The bootstrap's sample i
explores length depth_lo + i mod n_depths; per length k it gives b_k = mean f_k, the image
of the paths of k segments integrated over the film. Chains are allotted to the lengths in
proportion to b_k (at least one per length that carries light), and each length's chains
start from its own bootstrap samples, resampled in proportion to their weights.

Normalisation per length (as Tungsten's multiplexed_mlt does, so that the split of chains
between lengths cannot bias the image, pbrt-v4 #525): the image of length k is
    (W H / N_k) * sum over its mutations of w L / (I / b_k + p_mis),
N_k its mutations. The engine computes scale_c * w L / (I / b_c + p_mis) per chain, with
b_c = b_k and scale_c = chains / chains_k, and the film is scaled by W H / N (all mutations).
Without large-step MIS, b_k is refined after every launch with that length's large steps
(independent samples of the same f_k), as in pssmlt.
"""
from __future__ import annotations

import functools
import time as _time
from typing import List, Optional

import numpy as np
import pyopencl as cl

from mltcl.checkpoint import ChainCheckpoints
from mltcl.device.constants import MLT_COUNT
from mltcl.device.kernel_args import MMLT_LAYOUT, MMLT_TARGET
from mltcl.errors import ParameterError
from mltcl.integrators import registry
from mltcl.integrators.base import ProgressFn, RenderResult, begin, keep_partial
from mltcl.integrators.bdpt import UNBOUNDED_CAP, length_means, world_sphere
from mltcl.integrators.mlt_engine import MltEngine, chain_film_budget, run_chains, systematic_resample
from mltcl.integrators.pssmlt import chain_engine, chain_job, default_chains, pss_steps, summary as pssmlt_summary

ENTRY = "integrators/mmlt.cl"
# b_k comes from BDPT passes over the film: at least NORM_SAMPLES samples, and with a time
# budget at least NORM_TIME_SHARE of it (the 1% accuracy of the image mean needs it)
NORM_SAMPLES = 1 << 17
NORM_TIME_SHARE = 0.08
# Paths of one segment (the camera sees an emitter) are rendered apart, by BDPT's (0, 2)
# strategy at this many samples per pixel (as Mitsuba's MLT renders direct light apart):
# one ray per sample, stratified by pixel, where chains would sit on the emitter's pixels
# (on cbox they took 56% of the chains).
DIRECT_SPP = 16

#: settings (declared in mltcl/integrators/registry.py MMLT)
MmltSettings = registry.MMLT.settings_class()


def layout(dev, prg):
    """(primary-sample dimensions, first film coordinate, strategy coordinate) of the
    compiled program (kernels/integrators/mmlt.cl mmlt_layout)."""
    buf = dev.empty(12)
    dev.launch(cl.Kernel(prg, MMLT_LAYOUT.name), 1, *MMLT_LAYOUT.bind(out=buf))
    out = np.empty(3, np.uint32)
    cl.enqueue_copy(dev.queue, out, buf).wait()
    return int(out[0]), int(out[1]), int(out[2])


def allot_chains(I: np.ndarray, tags: np.ndarray, depths: List[int], n_chains: int, u: float):
    """One chain for each path length with b_k > 0 (its light would otherwise be lost), the
    rest in proportion to b_k (largest-remainder rounding); then each length's start samples
    by systematic resampling of its own bootstrap samples. Returns the bootstrap indices,
    grouped by length in the order of ``depths``."""
    I = I.astype(np.float64)
    b = np.array([I[tags == k].mean() if np.any(tags == k) else 0.0 for k in depths])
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


def combine_means(b_u: float, v_u: float, b_d: float, v_d: float):
    """Two unbiased estimates of one mean (values b, variances v of the estimates) combined
    by inverse-variance weights: (mean, variance)."""
    if v_u > 0 and v_d > 0:
        return (b_u / v_u + b_d / v_d) / (1 / v_u + 1 / v_d), 1 / (1 / v_u + 1 / v_d)
    if v_d > 0:               # the independent samples saw no (varying) light
        return b_d, v_d
    return (b_u, v_u) if v_u > 0 else (max(b_u, b_d), 0.0)


class DepthNorm:
    """Per-length b_k and the chains' normalisation. Two unbiased estimates of each b_k are
    combined with inverse-variance weights: BDPT's (length_means: every strategy of a sample
    counts) and the mean of the independent samples of f_k (the bootstrap, then every large
    step of that length's chains), whose variance per sample is the bootstrap's."""

    def __init__(self, eng: MltEngine, depths: List[int], bdpt_mean, bdpt_var):
        bs = eng.bootstrap_result
        self.eng, self.depths = eng, depths
        I64 = bs.I.astype(np.float64)
        self.boot_sum = {k: float(I64[bs.tag == k].sum()) for k in depths}
        self.boot_n = {k: int(np.count_nonzero(bs.tag == k)) for k in depths}
        self.var_I = {k: float(I64[bs.tag == k].var()) if self.boot_n[k] > 1 else 0.0 for k in depths}
        self.chains = {k: int(np.count_nonzero(eng.tags == k)) for k in depths}
        self.bdpt = {k: (float(bdpt_mean[k - 1]), float(bdpt_var[k - 1])) for k in depths}
        self.n_b = dict(self.boot_n)
        self.b = {}
        self.b_se = {}
        self.update({k: 0 for k in depths}, {k: 0.0 for k in depths})

    def update(self, n_large, large_sum):
        for k in self.depths:
            n = self.boot_n[k] + n_large[k]
            b_u = (self.boot_sum[k] + large_sum[k]) / n if n else 0.0
            v_u = self.var_I[k] / n if n else 0.0
            b, v = combine_means(b_u, v_u, *self.bdpt[k])
            self.b[k], self.b_se[k], self.n_b[k] = b, float(np.sqrt(v)), n
        tags = self.eng.tags
        live = [self.b[int(k)] for k in tags]
        if all(b > 0 for b in live):
            scale = np.array([self.eng.n_chains / self.chains[int(k)] for k in tags], np.float64)
            self.eng.set_norm(np.array(live, np.float64), scale)

    def after_launch(self, eng: MltEngine):
        counts = eng.chain_counters()[:, MLT_COUNT["proposed_large"]]
        n_large, large_sum = {}, {}
        for k in self.depths:
            sel = eng.tags == k
            n_large[k] = int(counts[sel].sum())
            large_sum[k] = float(eng.large_sum_chain[sel].sum())
        self.update(n_large, large_sum)


def make_engine(c, n: int, offset: int = 0, *, cap: int, depth_lo: int, n_depths: int, world, n_dims: int,
                steps, seed: int):
    """The MltEngine of n chains from chain ``offset`` on RenderContext c."""
    target = MMLT_TARGET.bind(scene=c.scene_args, world=world, depth_lo=depth_lo, n_depths=n_depths)
    return MltEngine(c.device, c.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap}), target, n_dims, steps, n, seed,
                     chain_offset=offset)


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
    n_chains = int(settings.chains) if settings.chains is not None else default_chains(dev)
    # a large pool keeps few chains starting from the same sample (duplicates stay together
    # for many small steps: bright blobs). ajar, 4096 chains, 16 mutations per pixel, relMSE
    # (2 seeds): 0.96 with 2^17 samples, 0.38 with 2^19, 0.30 with 2^21
    n_boot = int(settings.bootstrap) if settings.bootstrap is not None else max(256 * n_chains, 1 << 18)
    prg = ctx.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap})
    n_dims, film_x, _ = layout(dev, prg)
    world = world_sphere(ctx.scene)
    steps = pss_steps(settings, n_dims, w, h, film_x)

    # picklable: cluster workers build their own engines (mltcl/cluster_mlt.py)
    make = functools.partial(make_engine, cap=cap, depth_lo=depths[0], n_depths=len(depths), world=world,
                             n_dims=n_dims, steps=steps, seed=seed)
    t_start = _time.perf_counter()
    job = chain_job(ctx, "mmlt", cluster=True)
    eng = chain_engine(job, make, n_chains, seed, n_dims, n_boot)
    if job.resume is None:
        direct = None
        if direct_spp:
            direct = _direct_image(ctx, job, direct_spp, seed, rr_depth)
        bd_mean, bd_var, _ = length_means(ctx, cap, NORM_SAMPLES, seed, rr_depth,
                                          min_seconds=NORM_TIME_SHARE * settings.time if settings.time else 0.0)
    else:                   # what those passes gave, from the checkpoint
        extra = ChainCheckpoints.extra_of(job.resume)
        bd_mean, bd_var, direct = extra["bd_mean"], extra["bd_var"], extra.get("direct")
    film, budget = chain_film_budget(ctx, settings, progress, t_start)
    ckpts = ChainCheckpoints(job, eng, film, budget, extra=dict(
        bd_mean=bd_mean, bd_var=bd_var, **({} if direct is None else {"direct": direct})))
    if job.resume is None:
        boot = eng.bootstrap(n_boot)
        live = sum(1 for k in depths if np.any(boot.I[boot.tag == k] > 0))
        if live > n_chains:
            raise ParameterError(f"chains must be at least the number of path lengths that carry light ({live}), "
                                 f"got {n_chains}")
        u = np.random.default_rng([seed, 0x5EED]).random()
        eng.init_chains(allot_chains(boot.I, boot.tag, depths, n_chains, u))
    else:
        ckpts.restore()        # the whole engine state (mltcl/checkpoint.py ChainCheckpoints)
        boot = eng.bootstrap_result
    norm = DepthNorm(eng, depths, bd_mean, bd_var)
    if job.resume is not None:
        norm.after_launch(eng)  # b_k refined by the large steps so far, as after the last launch
    ckpts.then = norm.after_launch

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
        b_boot, se, n_k = boot.by_tag(k)
        pl, al = int(c[MLT_COUNT["proposed_large"]]), int(c[MLT_COUNT["accepted_large"]])
        psm, asm = int(c[MLT_COUNT["proposed_small"]]), int(c[MLT_COUNT["accepted_small"]])
        per_depth.append({"depth": k, "b": norm.b[k], "b_se": norm.b_se[k], "b_bdpt": norm.bdpt[k][0],
                          "b_bdpt_se": float(np.sqrt(norm.bdpt[k][1])), "b_bootstrap": b_boot,
                          "b_bootstrap_se": se, "bootstrap_samples": n_k, "b_samples": norm.n_b[k],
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
        "bootstrap_samples": n_boot, "b": b_total, "b_bootstrap": float(boot.b * len(depths)),
        "b_bootstrap_se": b_se, "b_samples": int(sum(norm.n_b.values())),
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
                         f"independent samples {d['b_bootstrap']:.4g}), {d['chains']} chains, acceptance large "
                         f"{pct(d['acceptance_large'])}, small {pct(d['acceptance_small'])}")
    if st.get("direct_spp"):
        lines.append(f"  length  1 (camera sees an emitter): BDPT at {st['direct_spp']} spp")
    return "\n".join(lines)
