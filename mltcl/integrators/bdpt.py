"""Bidirectional path tracing (kernels/integrators/bdpt.cl): a camera and a light subpath
per sample, every connection strategy, power-heuristic MIS. One work-item per pixel.

The image is the per-pixel average of each sample's camera-side strategies (t >= 2) plus
the light-tracing splats (t = 1), which land on any pixel: pbrt's film, with the splats
scaled by 1 / (samples per pixel)."""
from __future__ import annotations

import os
import time as _time
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import BDPT_TRACE, BDPT_TRACE_LENGTHS, BDPT_TRACE_STRATEGIES
from mltcl.errors import ParameterError
from mltcl.film import Film
from mltcl.integrators import registry
from mltcl.integrators.base import Budget, ProgressFn, RenderResult, begin, keep_partial

ENTRY = "integrators/bdpt.cl"
# Path vertices live in fixed private arrays sized at compile time (-D MLT_BDPT_MAX_DEPTH,
# one program per max_depth). max_depth = -1 (unbounded) is rendered with paths of up to
# this many segments; longer paths are not sampled (stats: "max_depth_effective").
UNBOUNDED_CAP = 32
MAX_RECORD_BYTES = 64 << 20  # splat records per launch

#: settings (declared in mltcl/integrators/registry.py BDPT)
BdptSettings = registry.BDPT.settings_class()


def world_sphere(scene) -> np.ndarray:
    """(centre, radius) of a sphere around the scene's geometry: infinite emitters shoot
    their rays from a disk of it."""
    lo, hi = scene.bounds()
    if not np.all(np.isfinite(lo)):
        return np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    c = 0.5 * (lo + hi)
    r = max(float(np.linalg.norm(hi - c)), 1e-3) * 1.01
    return np.array([c[0], c[1], c[2], r], np.float32)


STRATEGY_SEGMENTS = 6        # strategy images: paths of up to this many segments (bdpt.cl BDPT_STRAT_K)


def strategy_index(s: int, t: int) -> int:
    """Index of camera-side strategy (s, t >= 2) in the kernel's out_strat (bdpt.cl)."""
    k = s + t - 1
    return k * (k - 1) // 2 + s


class _StrategyImages:
    """Per-strategy accumulation for the strategies setting: camera-side sums on the device
    (box-filtered: a pixel's own samples), light-tracing splats in one film per s."""

    def __init__(self, dev, cap, w, h, rfilter, radius, stddev):
        self.K = min(cap, STRATEGY_SEGMENTS)
        self.n = self.K * (self.K + 1) // 2
        self.w, self.h = w, h
        self.buf = dev.buffer(np.zeros(2 * self.n * w * h * 3, np.float32), writable=True)
        self.films = {(s, weighted): Film(w, h, rfilter, radius=radius, stddev=stddev)
                      for s in range(2, self.K + 1) for weighted in (True, False)}

    def add_splats(self, records, weighted, cap):
        rec = records.reshape(-1, cap, SPLAT.floats)
        for s in range(2, self.K + 1):
            kept = SPLAT.kept(rec[:, s - 1].reshape(-1))
            if len(kept):
                self.films[(s, weighted)].add_splats(*SPLAT.film_rgb(kept))

    def write(self, dev, folder, n_samples):
        from mltcl.imageio import write_image
        os.makedirs(folder, exist_ok=True)
        host = np.empty(2 * self.n * self.w * self.h * 3, np.float32)
        cl.enqueue_copy(dev.queue, host, self.buf).wait()
        sums = host.reshape(2, self.n, self.h, self.w, 3).astype(np.float64) / max(n_samples, 1)
        written = 0
        for k in range(1, self.K + 1):
            for s in range(0, k + 1):
                t = k + 1 - s
                if (s, t) == (1, 1):
                    continue
                for weighted in (True, False):
                    if t == 1:
                        img = self.films[(s, weighted)].develop_splat(1.0 / max(n_samples, 1))
                    else:
                        img = sums[0 if weighted else 1, strategy_index(s, t)].astype(np.float32)
                    name = f"bdpt_s{s}_t{t}{'' if weighted else '_unweighted'}.exr"
                    write_image(os.path.join(folder, name), img, metadata={"s": s, "t": t, "weighted": weighted,
                                                                           "spp": n_samples})
                    written += 1
        return written


def run_bdpt(ctx, settings: BdptSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render.RenderContext (device, packed scene, uploaded buffers, film spec)."""
    max_depth, rr_depth, seed = begin(registry.BDPT, settings)
    cap = UNBOUNDED_CAP if max_depth == registry.UNBOUNDED_DEPTH else max_depth
    max_depth = cap
    dev, ps = ctx.device, ctx.packed
    defines = {"MLT_BDPT_MAX_DEPTH": cap}
    for name, v in (("MLT_BDPT_ONLY_S", settings.only_s), ("MLT_BDPT_ONLY_T", settings.only_t)):
        if v is not None:
            if v > cap + 1:
                raise ParameterError(f"{name.lower()[9:]} must be at most max_depth + 1 = {cap + 1}, got {v!r}")
            defines[name] = int(v)
    prg = ctx.program(ENTRY, defines)
    sig = BDPT_TRACE_STRATEGIES if settings.strategies else BDPT_TRACE
    knl = cl.Kernel(prg, sig.name)
    w, h = ps.width, ps.height
    npix = w * h
    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    strat = (_StrategyImages(dev, cap, w, h, ctx.rfilter, ctx.rfilter_radius, ctx.rfilter_stddev)
             if settings.strategies else None)
    world = world_sphere(ctx.scene)
    bad_buf = dev.buffer(np.zeros(1, np.uint32), writable=True)
    budget = Budget(settings.spp, settings.time, progress, "samples/s")
    splats_per_sample = cap
    copies = 2 if strat else 1
    bytes_per_spp = SPLAT.nbytes * npix * (1 + copies * splats_per_sample)
    spp_cap = max(1, MAX_RECORD_BYTES // bytes_per_spp)
    per_spp_s = None
    spp_chunk = 1
    bufs = {}
    buf_spp = 0
    result = RenderResult(image=None)
    n_samples = 0
    with keep_partial(result, budget):
        while not budget.finished():
            if per_spp_s is not None:
                spp_chunk = budget.next_chunk(per_spp_s, target_s=0.5, cap=spp_cap)
            if spp_chunk > buf_spp:
                bufs = {"out_cam": dev.empty(SPLAT.nbytes * npix * spp_chunk),
                        "out_splat": dev.empty(SPLAT.nbytes * npix * spp_chunk * splats_per_sample)}
                if strat:
                    bufs["out_splat_uw"] = dev.empty(SPLAT.nbytes * npix * spp_chunk * splats_per_sample)
                buf_spp = spp_chunk
            t0 = _time.perf_counter()
            extra = {"out_strat": strat.buf} if strat else {}
            dev.launch(knl, npix, *sig.bind(scene=ctx.scene_args, world=world, seed=seed, sample_base=n_samples,
                                            spp=spp_chunk, max_depth=max_depth, rr_depth=rr_depth,
                                            n_nonfinite=bad_buf, **bufs, **extra))
            host = {}
            for name in bufs:
                n = SPLAT.floats * npix * spp_chunk * (1 if name == "out_cam" else splats_per_sample)
                host[name] = np.empty(n, np.float32)
                cl.enqueue_copy(dev.queue, host[name], bufs[name])
            dev.queue.finish()
            film.add_samples(*SPLAT.film_rgb(SPLAT.kept(host["out_cam"])))
            rec = SPLAT.kept(host["out_splat"])
            if len(rec):
                film.add_splats(*SPLAT.film_rgb(rec))
            if strat:
                strat.add_splats(host["out_splat"], True, splats_per_sample)
                strat.add_splats(host["out_splat_uw"], False, splats_per_sample)
            dt = _time.perf_counter() - t0
            per_spp_s = dt / spp_chunk
            n_samples += spp_chunk
            budget.advance(spp_chunk, n_samples * npix)
    bad = np.zeros(1, np.uint32)
    cl.enqueue_copy(dev.queue, bad, bad_buf).wait()
    if n_samples:
        result.image = (film.develop() + film.develop_splat(1.0 / n_samples)).astype(np.float32)
    else:
        result.image = film.develop()
    el = budget.elapsed
    result.stats = {
        "integrator": "bdpt", "spp": int(n_samples), "seconds": el, "seed": seed,
        "samples_per_s": n_samples * npix / el if el > 0 else 0.0,
        "nonfinite_samples": int(bad[0]), "max_depth": settings.max_depth, "rr_depth": rr_depth,
        "max_depth_effective": cap,
    }
    if strat and n_samples:
        result.stats["strategy_images"] = strat.write(dev, settings.strategies, n_samples)
    return result


def length_means(ctx, cap: int, n_samples: int, seed: int, rr_depth: int, min_seconds: float = 0.0):
    """BDPT's estimate, from at least n_samples samples (whole passes over the film) and at
    least min_seconds of rendering, of the image of each path length k = 1 .. cap integrated
    over the film (mean luminance per pixel): returns (means, variances of the means,
    samples), float64 arrays of length cap.
    It normalises mmlt: every strategy of a sample adds to its length, so the estimate is
    far less noisy than one from single strategies."""
    dev, npix = ctx.device, ctx.packed.width * ctx.packed.height
    prg = ctx.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap})
    knl = cl.Kernel(prg, BDPT_TRACE_LENGTHS.name)
    spp = max(1, -(-int(n_samples) // npix))
    per_spp = npix * (SPLAT.nbytes * (1 + cap) + 4 * cap)
    chunk = max(1, min(spp, MAX_RECORD_BYTES // per_spp))
    bufs = {"out_cam": dev.empty(SPLAT.nbytes * npix * chunk),
            "out_splat": dev.empty(SPLAT.nbytes * npix * chunk * cap),
            "out_len": dev.empty(4 * cap * npix * chunk)}
    bad = dev.buffer(np.zeros(1, np.uint32), writable=True)
    world = world_sphere(ctx.scene)
    total, total_sq = np.zeros(cap), np.zeros(cap)
    done = 0
    t0 = _time.perf_counter()
    while done < spp or _time.perf_counter() - t0 < min_seconds:
        m = min(chunk, spp - done) if done < spp else 1
        dev.launch(knl, npix, *BDPT_TRACE_LENGTHS.bind(scene=ctx.scene_args, world=world, seed=seed, sample_base=done,
                                                       spp=m, max_depth=cap, rr_depth=rr_depth, n_nonfinite=bad,
                                                       **bufs))
        out = np.empty(cap * npix * m, np.float32)
        cl.enqueue_copy(dev.queue, out, bufs["out_len"]).wait()
        x = out.reshape(-1, cap).astype(np.float64)
        total += x.sum(0)
        total_sq += (x * x).sum(0)
        done += m
    n = done * npix
    mean = total / n
    var = np.maximum(total_sq / n - mean * mean, 0.0) / max(n - 1, 1)
    return mean, var, n
