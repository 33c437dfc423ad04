"""Bidirectional path tracing (kernels/integrators/bdpt.cl): a camera and a light subpath
per sample, every connection strategy, power-heuristic MIS. One work-item per pixel.

The image is the per-pixel average of each sample's camera-side strategies (t >= 2) plus
the light-tracing splats (t = 1), which land on any pixel: pbrt's film, with the splats
scaled by 1 / (samples per pixel)."""
from __future__ import annotations

import os
import time as _time
from typing import NamedTuple, Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import BDPT_TRACE, BDPT_TRACE_LENGTHS, BDPT_TRACE_STRATEGIES
from mltcl.errors import ParameterError
from mltcl.film import Film
from mltcl.imageio import write_image
from mltcl.integrators import registry, units
from mltcl.integrators.base import ProgressFn, RenderResult
from mltcl.integrators.path import SamplePass, max_alloc_bytes
from mltcl.signals import critical

ENTRY = "integrators/bdpt.cl"
# Path vertices live in fixed private arrays sized at compile time (-D MLT_BDPT_MAX_DEPTH,
# one program per max_depth). max_depth = -1 (unbounded) is rendered with paths of up to
# this many segments; longer paths are not sampled (stats: "max_depth_effective").
UNBOUNDED_CAP = 32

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


class BdptPass(SamplePass):
    """BDPT as a pass of mltcl/integrators/units.py: a unit's camera-side records land in
    the average film, its light-tracing splats in the splat film (scaled by 1 / spp)."""
    name = "bdpt"

    def __init__(self, ctx, settings):
        super().__init__(registry.BDPT, ctx, settings)
        self.cap = UNBOUNDED_CAP if self.max_depth == registry.UNBOUNDED_DEPTH else self.max_depth
        self.max_depth = self.cap
        self.defines = {"MLT_BDPT_MAX_DEPTH": self.cap}
        for name, v in (("MLT_BDPT_ONLY_S", settings.only_s), ("MLT_BDPT_ONLY_T", settings.only_t)):
            if v is not None:
                if v > self.cap + 1:
                    raise ParameterError(f"{name.lower()[9:]} must be at most max_depth + 1 = {self.cap + 1}, got {v!r}")
                self.defines[name] = int(v)
        self.sig = BDPT_TRACE_STRATEGIES if settings.strategies else BDPT_TRACE
        self.world = world_sphere(ctx.scene)
        copies = 2 if settings.strategies else 1
        # records per pixel sample: out_cam (1), out_splat (cap) and out_splat_uw (cap)
        self.tile, self.spp_cap = units.unit_shape(self.n_pixels, 1 << 30, SPLAT.nbytes * (1 + copies * self.cap),
                                                   SPLAT.nbytes * self.cap, max_alloc=max_alloc_bytes(ctx))
        self.strat = None

    def sizes(self, spp, pixels) -> dict:
        n = SPLAT.floats * pixels * spp
        out = {"out_cam": n, "out_splat": n * self.cap}
        if self.settings.strategies:
            out["out_splat_uw"] = n * self.cap
        return out

    def plan(self, devices) -> list:
        rows = [self.film_need()]
        for name, n in self.sizes(self.spp_cap, self.tile).items():
            rows += self.record_needs(f"a unit's {name} records", n, 1)
        return rows

    def prepare(self, ctx):
        if self.settings.strategies and self.strat is None:
            self.strat = _StrategyImages(ctx.device, self.cap, self.width, self.height, self.rfilter,
                                         self.radius, self.stddev)
            self.strat_dev = ctx.device
        return self.new_state(ctx, ctx.program(ENTRY, self.defines), self.sig.name)

    def launch(self, st, unit) -> None:
        ctx = st["ctx"]
        extra = {"out_strat": self.strat.buf} if self.strat else {}
        ctx.device.launch(st["knl"], unit.pixel_count, *self.sig.bind(
            scene=ctx.scene_args, world=self.world, seed=self.seed, sample_base=unit.sample_base,
            spp=unit.spp, pixel_base=unit.pixel_base, pixel_count=unit.pixel_count, max_depth=self.max_depth,
            rr_depth=self.rr_depth, n_nonfinite=st["bad"], **st["bufs"], **extra))

    def raw(self, st, unit, host) -> dict:
        raw = {"out": SPLAT.kept(host["out_cam"]), "splats": SPLAT.kept(host["out_splat"])}
        if self.strat:
            raw["strat"] = (host["out_splat"].copy(), host["out_splat_uw"].copy())
        return raw

    def merge(self, film: Film, raw, unit) -> None:
        film.add_samples(*SPLAT.film_rgb(raw["out"]))
        if len(raw["splats"]):
            film.add_splats(*SPLAT.film_rgb(raw["splats"]))
        if self.strat:
            self.strat.add_splats(raw["strat"][0], True, self.cap)
            self.strat.add_splats(raw["strat"][1], False, self.cap)

    def image(self, film: Film, n_samples: int) -> np.ndarray:
        if not n_samples:
            return film.develop()
        return (film.develop() + film.develop_splat(1.0 / n_samples)).astype(np.float32)

    def stats(self, n_samples, seconds) -> dict:
        return dict(super().stats(n_samples, seconds), max_depth_effective=self.cap)


def run_bdpt(ctx, settings: BdptSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render_context.RenderContext (device, packed scene, uploaded buffers, film spec;
    ctx.job: the devices, checkpoint and cluster of the render)."""
    pass_ = BdptPass(ctx, settings)
    job = units.job_of(ctx)
    if settings.strategies and (len(job.contexts) > 1 or job.client is not None or job.checkpoint or job.resume):
        raise ParameterError("strategies (per-strategy images) renders on one device, without a cluster, "
                             "checkpoint or resume")
    result = units.run_units(pass_, settings, progress, job)
    n = result.stats["spp"]
    if pass_.strat and n:
        result.stats["strategy_images"] = pass_.strat.write(pass_.strat_dev, settings.strategies, n)
    return result


class LengthMeans(NamedTuple):
    """length_means' estimate: per path length k = 1 .. cap (index k - 1) the mean over the
    film and the variance of that mean; the samples; and the variance of the mean of the
    sum over the lengths (not the sum of the lengths' variances: a sample that finds light
    at one length tends to find it at the next, so the lengths covary; ajar: 2.35x the sum at
    32 px, the standard error 1.7x at 256 px)."""
    mean: np.ndarray
    var: np.ndarray
    n: int
    var_total: float


class PassImage:
    """The BDPT image of a Metropolis render's normalisation passes (length_means: every
    pass of one render, both of mmlt's halves): what a stop before the chains start keeps
    (mltcl/render.py). ``spp`` counts the passes' samples per pixel."""

    phase = "normalisation"

    def __init__(self, ctx):
        self.film = Film(ctx.packed.width, ctx.packed.height, ctx.rfilter, radius=ctx.rfilter_radius,
                         stddev=ctx.rfilter_stddev)
        self.spp = 0

    def add(self, cam: np.ndarray, splats: np.ndarray, spp: int) -> None:
        with critical():                 # a stop signal waits until film and spp agree
            self.film.add_samples(*SPLAT.film_rgb(SPLAT.kept(cam)))
            kept = SPLAT.kept(splats)
            if len(kept):
                self.film.add_splats(*SPLAT.film_rgb(kept))
            self.spp += int(spp)

    def image(self) -> np.ndarray:
        return (self.film.develop() + self.film.develop_splat(1.0 / max(self.spp, 1))).astype(np.float32)


#: called with the PassImage after each normalisation pass is merged (tests stop renders here)
PASS_HOOK = None


def pass_image_of(ctx) -> Optional[PassImage]:
    """The render's PassImage (on its Job, made on first use); None without a Job."""
    job = getattr(ctx, "job", None)
    if job is None:
        return None
    if job.pass_image is None:
        job.pass_image = PassImage(ctx)
    return job.pass_image


def length_means(ctx, cap: int, n_samples: int, seed: int, rr_depth: int, min_seconds: float = 0.0,
                 max_seconds: float = 0.0, rel_se: float = 0.0, other_var: float = 0.0, max_samples: int = 0,
                 importance: Optional[np.ndarray] = None, skip_specular: bool = False, short_edge: float = 0.0):
    """BDPT's estimate, from at least n_samples samples (whole passes over the film) and at
    least min_seconds of rendering, of the image of each path length k = 1 .. cap integrated
    over the film (mean luminance per pixel): a LengthMeans. Past those minimums, passes go
    on while the relative standard error of the sum over the lengths is above rel_se, up to max_seconds
    (or, with max_samples > 0, up to that many samples: a schedule that does not depend on
    timing) (other_var > 0: the variance of another, independent estimate of that sum, with which
    this one will be combined by inverse variance: the error of the combination counts).
    It normalises mmlt and mlt: every strategy of a sample adds to its length, so the
    estimate is far less noisy than one from single strategies. With ``importance`` (a
    factor g per pixel, row-major), each contribution counts g at its pixel: the integral of
    the target g Y(f) (mltcl/integrators/importance.py). With ``skip_specular``, without the
    paths E S+ L (mlt's chains leave them out); with ``short_edge`` > 0, each path times the
    chains' share h of it (bdpt.h path_short_edge_h, d0 = short_edge). The samples' image
    (out_cam, out_splat: BDPT's, without importance, skipping or h) goes into the render's
    PassImage."""
    dev, npix = ctx.device, ctx.packed.width * ctx.packed.height
    acc = pass_image_of(ctx)
    prg = ctx.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap})
    knl = cl.Kernel(prg, BDPT_TRACE_LENGTHS.name)
    spp = max(1, -(-int(n_samples) // npix))
    per_spp = npix * (SPLAT.nbytes * (1 + cap) + 4 * cap)
    chunk = max(1, min(spp, units.MAX_RECORD_BYTES // per_spp))
    bufs = {"out_cam": dev.empty(SPLAT.nbytes * npix * chunk),
            "out_splat": dev.empty(SPLAT.nbytes * npix * chunk * cap),
            "out_len": dev.empty(4 * cap * npix * chunk)}
    bad = dev.buffer(np.zeros(1, np.uint32), writable=True)
    use_g = importance is not None
    g_buf = dev.buffer(np.ascontiguousarray(importance, np.float32).ravel() if use_g else np.ones(1, np.float32))
    world = world_sphere(ctx.scene)
    total, total_sq = np.zeros(cap), np.zeros(cap)
    sum_sq = 0.0                     # of each sample's sum over the lengths
    done = 0
    t0 = _time.perf_counter()

    def more() -> bool:
        el = _time.perf_counter() - t0
        if done < spp or el < min_seconds:
            return True
        n = done * npix
        if not rel_se > 0 or (n >= max_samples if max_samples > 0 else el >= max_seconds):
            return False
        mean = total.sum() / n
        var = max(sum_sq / n - mean * mean, 0.0) / max(n - 1, 1)
        if other_var > 0:
            var = var * other_var / (var + other_var) if var > 0 else 0.0
        return mean > 0 and np.sqrt(var) > rel_se * mean
    while more():
        m = min(chunk, spp - done) if done < spp else 1
        dev.launch(knl, npix, *BDPT_TRACE_LENGTHS.bind(scene=ctx.scene_args, world=world, seed=seed, sample_base=done,
                                                       spp=m, pixel_base=0, pixel_count=npix, max_depth=cap,
                                                       rr_depth=rr_depth, n_nonfinite=bad, use_importance=int(use_g),
                                                       importance=g_buf, skip_specular=int(skip_specular),
                                                       short_edge=float(short_edge), **bufs))
        out = np.empty(cap * npix * m, np.float32)
        cl.enqueue_copy(dev.queue, out, bufs["out_len"]).wait()
        if acc is not None:
            cam = np.empty(SPLAT.floats * npix * m, np.float32)
            splats = np.empty(SPLAT.floats * npix * m * cap, np.float32)
            cl.enqueue_copy(dev.queue, cam, bufs["out_cam"])
            cl.enqueue_copy(dev.queue, splats, bufs["out_splat"]).wait()
            acc.add(cam, splats, m)
            if PASS_HOOK is not None:
                PASS_HOOK(acc)
        x = out.reshape(-1, cap).astype(np.float64)
        total += x.sum(0)
        total_sq += (x * x).sum(0)
        sum_sq += float(np.square(x.sum(1)).sum())
        done += m
    n = done * npix
    mean = total / n
    var = np.maximum(total_sq / n - mean * mean, 0.0) / max(n - 1, 1)
    var_total = max(sum_sq / n - float(mean.sum()) ** 2, 0.0) / max(n - 1, 1)
    return LengthMeans(mean, var, n, var_total)
