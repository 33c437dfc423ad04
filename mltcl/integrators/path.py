"""Unidirectional path tracer (kernels/integrators/path.cl): the baseline integrator and
the bootstrap sampler of MLT. One work-item per pixel; each launch adds a few samples per
pixel; the host film accumulates in float64."""
from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.film import Film
from mltcl.integrators.base import (Budget, ProgressFn, RenderResult, check_budget, check_depth,
                                    check_seed, keep_partial)

ENTRY = "integrators/path.cl"


@dataclass
class PathSettings:
    spp: Optional[int] = None
    time: Optional[float] = None
    seed: int = 0
    max_depth: int = -1
    rr_depth: int = 5


def run_path(ctx, settings: PathSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render.RenderContext (device, packed scene, uploaded buffers, film spec)."""
    check_budget(settings.spp, settings.time)
    max_depth, rr_depth = check_depth(settings.max_depth, settings.rr_depth)
    seed = check_seed(settings.seed)
    dev, ps = ctx.device, ctx.packed
    prg = ctx.program(ENTRY)
    w, h = ps.width, ps.height
    npix = w * h
    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    box = film.rfilter == "box"
    knl = cl.Kernel(prg, "path_trace_pixels" if box else "path_trace_records")
    bad_buf = dev.buffer(np.zeros(1, np.uint32), writable=True)
    budget = Budget(settings.spp, settings.time, progress, "samples/s")
    per_spp_s = None
    spp_chunk = 1
    out_buf, out_cap = None, 0
    result = RenderResult(image=None)
    n_samples = 0
    with keep_partial(result, budget):
        while not budget.finished():
            if per_spp_s is not None:
                spp_chunk = budget.next_chunk(per_spp_s, target_s=0.5 if box else 0.25,
                                              cap=64 if box else max(1, (64 << 20) // (20 * npix)))
            floats = 4 * npix if box else 5 * npix * spp_chunk
            if floats > out_cap:
                out_buf, out_cap = dev.empty(4 * floats), floats
            t0 = _time.perf_counter()
            dev.launch(knl, npix, *ctx.scene_args, np.uint32(seed), np.uint32(n_samples),
                       np.uint32(spp_chunk), np.uint32(max_depth), np.uint32(rr_depth), out_buf, bad_buf)
            host = np.empty(floats, np.float32)
            cl.enqueue_copy(dev.queue, host, out_buf).wait()
            if box:
                s = host.reshape(h, w, 4).astype(np.float64)
                film.add_pixel_sums(s[:, :, :3], s[:, :, 3])
            else:
                rec = host.reshape(-1, 5)
                ok = np.isfinite(rec[:, 0])
                film.add_samples(rec[ok, :2], rec[ok, 2:])
            dt = _time.perf_counter() - t0
            per_spp_s = dt / spp_chunk
            n_samples += spp_chunk
            budget.advance(spp_chunk, n_samples * npix)
    bad = np.zeros(1, np.uint32)
    cl.enqueue_copy(dev.queue, bad, bad_buf).wait()
    result.image = film.develop()
    el = budget.elapsed
    result.stats = {
        "integrator": "path", "spp": int(n_samples), "seconds": el, "seed": seed,
        "samples_per_s": n_samples * npix / el if el > 0 else 0.0,
        "nonfinite_samples": int(bad[0]), "max_depth": settings.max_depth, "rr_depth": rr_depth,
    }
    return result
