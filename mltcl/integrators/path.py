"""Unidirectional path tracer (kernels/integrators/path.cl): the baseline integrator and
the bootstrap sampler of MLT. One work-item per pixel; each launch adds a few samples per
pixel; the host film accumulates in float64."""
from __future__ import annotations

import time as _time
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import PATH_TRACE_PIXELS, PATH_TRACE_RECORDS
from mltcl.film import Film
from mltcl.integrators import registry
from mltcl.integrators.base import Budget, ProgressFn, RenderResult, begin, keep_partial

ENTRY = "integrators/path.cl"

#: settings (declared in mltcl/integrators/registry.py PATH)
PathSettings = registry.PATH.settings_class()


def run_path(ctx, settings: PathSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render.RenderContext (device, packed scene, uploaded buffers, film spec)."""
    max_depth, rr_depth, seed = begin(registry.PATH, settings)
    dev, ps = ctx.device, ctx.packed
    prg = ctx.program(ENTRY)
    w, h = ps.width, ps.height
    npix = w * h
    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    box = film.rfilter == "box"
    sig = PATH_TRACE_PIXELS if box else PATH_TRACE_RECORDS
    knl = cl.Kernel(prg, sig.name)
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
                                              cap=64 if box else max(1, (64 << 20) // (SPLAT.nbytes * npix)))
            floats = 4 * npix if box else SPLAT.floats * npix * spp_chunk
            if floats > out_cap:
                out_buf, out_cap = dev.empty(4 * floats), floats
            t0 = _time.perf_counter()
            out = {"out_sum": out_buf} if box else {"out_rec": out_buf}
            dev.launch(knl, npix, *sig.bind(scene=ctx.scene_args, seed=seed, sample_base=n_samples,
                                            spp=spp_chunk, max_depth=max_depth, rr_depth=rr_depth,
                                            n_nonfinite=bad_buf, **out))
            host = np.empty(floats, np.float32)
            cl.enqueue_copy(dev.queue, host, out_buf).wait()
            if box:
                s = host.reshape(h, w, 4).astype(np.float64)
                film.add_pixel_sums(s[:, :, :3], s[:, :, 3])
            else:
                rec = SPLAT.kept(host)
                film.add_samples(*SPLAT.film_rgb(rec))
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
