"""Bidirectional path tracing (kernels/integrators/bdpt.cl): a camera and a light subpath
per sample, every connection strategy, power-heuristic MIS. One work-item per pixel.

The image is the per-pixel average of each sample's camera-side strategies (t >= 2) plus
the light-tracing splats (t = 1), which land on any pixel: pbrt's film, with the splats
scaled by 1 / (samples per pixel)."""
from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.errors import ParameterError
from mltcl.film import Film
from mltcl.integrators.base import (UNBOUNDED_DEPTH, Budget, ProgressFn, RenderResult, check_budget,
                                    check_depth, check_seed, keep_partial)

ENTRY = "integrators/bdpt.cl"
# Path vertices live in fixed private arrays sized at compile time (-D MLT_BDPT_MAX_DEPTH,
# one program per max_depth). max_depth = -1 (unbounded) is rendered with paths of up to
# this many segments; longer paths are not sampled (stats: "max_depth_effective").
UNBOUNDED_CAP = 32
RECORD_FLOATS = 5            # film x, film y, r, g, b
MAX_RECORD_BYTES = 64 << 20  # splat records per launch


@dataclass
class BdptSettings:
    spp: Optional[int] = None
    time: Optional[float] = None
    seed: int = 0
    max_depth: int = -1
    rr_depth: int = 5
    # tests: only the strategies with this many light (camera) vertices, unweighted
    # (kernels/integrators/bdpt.cl, MLT_BDPT_ONLY_S / MLT_BDPT_ONLY_T)
    only_s: Optional[int] = None
    only_t: Optional[int] = None


def world_sphere(scene) -> np.ndarray:
    """(centre, radius) of a sphere around the scene's geometry: infinite emitters shoot
    their rays from a disk of it."""
    lo, hi = scene.bounds()
    if not np.all(np.isfinite(lo)):
        return np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    c = 0.5 * (lo + hi)
    r = max(float(np.linalg.norm(hi - c)), 1e-3) * 1.01
    return np.array([c[0], c[1], c[2], r], np.float32)


def run_bdpt(ctx, settings: BdptSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render.RenderContext (device, packed scene, uploaded buffers, film spec)."""
    check_budget(settings.spp, settings.time)
    max_depth, rr_depth = check_depth(settings.max_depth, settings.rr_depth)
    seed = check_seed(settings.seed)
    cap = UNBOUNDED_CAP if max_depth == UNBOUNDED_DEPTH else max_depth
    max_depth = cap
    dev, ps = ctx.device, ctx.packed
    defines = {"MLT_BDPT_MAX_DEPTH": cap}
    for name, v in (("MLT_BDPT_ONLY_S", settings.only_s), ("MLT_BDPT_ONLY_T", settings.only_t)):
        if v is not None:
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not 0 <= v <= cap + 1:
                raise ParameterError(f"{name.lower()[9:]} must be an integer in [0, {cap + 1}], got {v!r}")
            defines[name] = int(v)
    prg = ctx.program(ENTRY, defines)
    knl = cl.Kernel(prg, "bdpt_trace")
    w, h = ps.width, ps.height
    npix = w * h
    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    world = cl.cltypes.make_float4(*world_sphere(ctx.scene))
    bad_buf = dev.buffer(np.zeros(1, np.uint32), writable=True)
    budget = Budget(settings.spp, settings.time, progress, "samples/s")
    splats_per_sample = cap
    bytes_per_spp = 4 * RECORD_FLOATS * npix * (1 + splats_per_sample)
    spp_cap = max(1, MAX_RECORD_BYTES // bytes_per_spp)
    per_spp_s = None
    spp_chunk = 1
    cam_buf = splat_buf = None
    buf_spp = 0
    result = RenderResult(image=None)
    n_samples = 0
    with keep_partial(result, budget):
        while not budget.finished():
            if per_spp_s is not None:
                spp_chunk = budget.next_chunk(per_spp_s, target_s=0.5, cap=spp_cap)
            if spp_chunk > buf_spp:
                cam_buf = dev.empty(4 * RECORD_FLOATS * npix * spp_chunk)
                splat_buf = dev.empty(4 * RECORD_FLOATS * npix * spp_chunk * splats_per_sample)
                buf_spp = spp_chunk
            t0 = _time.perf_counter()
            dev.launch(knl, npix, *ctx.scene_args, world, np.uint32(seed), np.uint32(n_samples),
                       np.uint32(spp_chunk), np.uint32(max_depth), np.uint32(rr_depth),
                       cam_buf, splat_buf, bad_buf)
            cam = np.empty(RECORD_FLOATS * npix * spp_chunk, np.float32)
            spl = np.empty(RECORD_FLOATS * npix * spp_chunk * splats_per_sample, np.float32)
            cl.enqueue_copy(dev.queue, cam, cam_buf)
            cl.enqueue_copy(dev.queue, spl, splat_buf).wait()
            rec = cam.reshape(-1, RECORD_FLOATS)
            ok = np.isfinite(rec[:, 0])
            film.add_samples(rec[ok, :2], rec[ok, 2:])
            rec = spl.reshape(-1, RECORD_FLOATS)
            ok = np.isfinite(rec[:, 0])
            if ok.any():
                film.add_splats(rec[ok, :2], rec[ok, 2:])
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
    return result
