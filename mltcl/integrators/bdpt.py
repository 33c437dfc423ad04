"""Bidirectional path tracing (kernels/integrators/bdpt.cl): a camera and a light subpath
per sample, every connection strategy, power-heuristic MIS. One work-item per pixel.

The image is the per-pixel average of each sample's camera-side strategies (t >= 2) plus
the light-tracing splats (t = 1), which land on any pixel: pbrt's film, with the splats
scaled by 1 / (samples per pixel)."""
from __future__ import annotations

import time as _time
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import BDPT_TRACE
from mltcl.errors import ParameterError
from mltcl.film import Film
from mltcl.integrators import registry
from mltcl.integrators.base import Budget, ProgressFn, RenderResult, check_budget, keep_partial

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


def run_bdpt(ctx, settings: BdptSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render.RenderContext (device, packed scene, uploaded buffers, film spec)."""
    registry.checked(registry.BDPT, settings)
    check_budget(settings.spp, settings.time)
    max_depth, rr_depth = registry.depth(settings)
    seed = int(settings.seed)
    cap = UNBOUNDED_CAP if max_depth == registry.UNBOUNDED_DEPTH else max_depth
    max_depth = cap
    dev, ps = ctx.device, ctx.packed
    defines = {"MLT_BDPT_MAX_DEPTH": cap}
    for name, v in (("MLT_BDPT_ONLY_S", settings.only_s), ("MLT_BDPT_ONLY_T", settings.only_t)):
        if v is not None:
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not 0 <= v <= cap + 1:
                raise ParameterError(f"{name.lower()[9:]} must be an integer in [0, {cap + 1}], got {v!r}")
            defines[name] = int(v)
    prg = ctx.program(ENTRY, defines)
    knl = cl.Kernel(prg, BDPT_TRACE.name)
    w, h = ps.width, ps.height
    npix = w * h
    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    world = world_sphere(ctx.scene)
    bad_buf = dev.buffer(np.zeros(1, np.uint32), writable=True)
    budget = Budget(settings.spp, settings.time, progress, "samples/s")
    splats_per_sample = cap
    bytes_per_spp = SPLAT.nbytes * npix * (1 + splats_per_sample)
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
                cam_buf = dev.empty(SPLAT.nbytes * npix * spp_chunk)
                splat_buf = dev.empty(SPLAT.nbytes * npix * spp_chunk * splats_per_sample)
                buf_spp = spp_chunk
            t0 = _time.perf_counter()
            dev.launch(knl, npix, *BDPT_TRACE.bind(scene=ctx.scene_args, world=world, seed=seed,
                                                   sample_base=n_samples, spp=spp_chunk, max_depth=max_depth,
                                                   rr_depth=rr_depth, out_cam=cam_buf, out_splat=splat_buf,
                                                   n_nonfinite=bad_buf))
            cam = np.empty(SPLAT.floats * npix * spp_chunk, np.float32)
            spl = np.empty(SPLAT.floats * npix * spp_chunk * splats_per_sample, np.float32)
            cl.enqueue_copy(dev.queue, cam, cam_buf)
            cl.enqueue_copy(dev.queue, spl, splat_buf).wait()
            film.add_samples(*SPLAT.film_rgb(SPLAT.kept(cam)))
            rec = SPLAT.kept(spl)
            if len(rec):
                film.add_splats(*SPLAT.film_rgb(rec))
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
