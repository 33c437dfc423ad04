"""Primary-sample-space MLT (Kelemen et al. 2002) over the path tracer.

Bootstrap: N path-traced PSS samples, weights w_i = I(x_i), b = mean(w_i) (float64), chain
starts by systematic resampling. Chains then run on the device (kernels/integrators/
mlt_engine.h); the host splats their records and normalises by the mutations executed,
so a time-budgeted or interrupted render is still an unbiased-in-the-limit image.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from mltcl.errors import ParameterError
from mltcl.film import Film
from mltcl.integrators.base import (Budget, ProgressFn, RenderResult, check_budget, check_depth,
                                    check_seed, keep_partial)
from mltcl.integrators.mlt_engine import (MltEngine, check_p_large, check_positive_int)

ENTRY = "integrators/pssmlt.cl"
PSS_VERTEX_BASE, PSS_VERTEX_DIMS = 5, 7      # kernels/integrators/pss.h
PSS_DEPTH_CAP = 64                           # bounces with stored coordinates (more: redrawn each step)


@dataclass
class PssmltSettings:
    spp: Optional[int] = None          # mutations per pixel
    time: Optional[float] = None
    seed: int = 0
    max_depth: int = -1
    rr_depth: int = 5
    chains: Optional[int] = None       # default: sized for the device
    p_large: float = 0.3
    bootstrap: Optional[int] = None    # default: max(16 chains, 2^17)
    mis: bool = False                  # Kelemen large-step MIS weights
    # Kelemen's exponential small step, in PSS units. Kelemen et al. used [1/1024, 1/64];
    # smaller steps win on scenes lit through narrow gaps (bench_mlt on ajar at 30 s:
    # relMSE 0.38 with [1/4096, 1/512], 0.47 with [1/1024, 1/256], 0.53 with [1/1024, 1/128])
    step_s1: float = 1.0 / 4096.0
    step_s2: float = 1.0 / 512.0
    film_step_px: float = 4.0          # largest film perturbation, pixels (smallest: 1/16 of it)


def default_chains(device) -> int:
    return 65536 if device.is_gpu else 4096


def pss_steps(settings: PssmltSettings, n_dims: int, width: int, height: int) -> np.ndarray:
    steps = np.empty((n_dims, 2), np.float32)
    steps[:, 0], steps[:, 1] = settings.step_s1, settings.step_s2
    for d, size in ((0, width), (1, height)):
        s2 = min(settings.film_step_px / size, 0.5)
        steps[d] = (s2 / 16.0, s2)
    return steps


def run_pssmlt(ctx, settings: PssmltSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    check_budget(settings.spp, settings.time)
    max_depth, rr_depth = check_depth(settings.max_depth, settings.rr_depth)
    seed = check_seed(settings.seed)
    p_large = check_p_large(settings.p_large)
    for name in ("step_s1", "step_s2", "film_step_px"):
        v = getattr(settings, name)
        if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be a positive number, got {v!r}")
    dev, ps = ctx.device, ctx.packed
    n_chains = check_positive_int("chains", settings.chains if settings.chains is not None else default_chains(dev))
    n_boot = check_positive_int("bootstrap", settings.bootstrap if settings.bootstrap is not None
                                else max(16 * n_chains, 1 << 17))
    depth_layout = min(max_depth, PSS_DEPTH_CAP)
    n_dims = PSS_VERTEX_BASE + PSS_VERTEX_DIMS * depth_layout
    w, h = ps.width, ps.height
    prg = ctx.program(ENTRY)
    # the kernel gets the real max_depth: coordinates past the layout are redrawn
    # independently at every proposal (pss_value), which keeps the proposal symmetric
    eng = MltEngine(dev, prg, ctx.scene_args + [np.uint32(max_depth), np.uint32(rr_depth)],
                    n_dims, pss_steps(settings, n_dims, w, h), n_chains, seed)
    t_start = _time.perf_counter()
    boot = eng.bootstrap(n_boot)
    eng.init_chains()

    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    total = None if settings.spp is None else int(settings.spp) * w * h
    budget = Budget(total, settings.time, progress, "mutations/s")
    if settings.time is not None:
        budget.time_s = max(1e-3, settings.time - (_time.perf_counter() - t_start))
    per_mut_s = None
    n_iter = 4
    result = RenderResult(image=None)
    with keep_partial(result, budget):
        while not budget.finished():
            if per_mut_s is not None:
                # at most ~64 MiB of splat records per launch (2 n_iter + 1 slots of 20 B per chain)
                max_iter = max(1, min(512, ((64 << 20) // (20 * n_chains) - 1) // 2))
                units = budget.next_chunk(per_mut_s, target_s=0.5, cap=max_iter * n_chains)
                n_iter = -(-units // n_chains)
            t0 = _time.perf_counter()
            rec = eng.run(n_iter, p_large, settings.mis)
            film.add_splats(rec[:, :2], rec[:, 2:])
            per_mut_s = (_time.perf_counter() - t0) / (n_iter * n_chains)
            budget.advance(n_iter * n_chains, eng.stats.mutations)
    n_mut = eng.stats.mutations
    # Without MIS the image is linear in b: rescale to b refined by the large steps. With MIS,
    # b also sits in the weights' denominators, so the bootstrap b used there is kept.
    b_final, n_b = eng.refined_b()
    if settings.mis:
        b_final, n_b = boot.b, boot.n
    scale = (w * h / n_mut) * (b_final / boot.b) if n_mut else 0.0
    result.image = film.develop_splat(scale) if n_mut else np.zeros((h, w, 3), np.float32)
    st = eng.stats.as_dict()
    el = _time.perf_counter() - t_start
    result.stats = {
        "integrator": "pssmlt", "seed": seed, "seconds": el, "chains": n_chains,
        "mutations_per_pixel": n_mut / (w * h), "spp": n_mut / (w * h),
        "bootstrap_samples": n_boot, "b": b_final, "b_bootstrap": boot.b, "b_bootstrap_se": boot.b_se,
        "b_samples": n_b,
        "bootstrap_seconds": boot.seconds, "p_large": p_large, "mis": bool(settings.mis),
        "pss_dims": n_dims, "max_depth": settings.max_depth, "rr_depth": rr_depth, **st,
    }
    return result
