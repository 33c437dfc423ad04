"""Bidirectional path tracing (kernels/integrators/bdpt.cl): a camera and a light subpath
per sample, every connection strategy, power-heuristic MIS. One work-item per pixel
(mltcl/integrators/passes.py BdptPass).

The image is the per-pixel average of each sample's camera-side strategies (t >= 2) plus
the light-tracing splats (t = 1), which land on any pixel: pbrt's film, with the splats
scaled by 1 / (samples per pixel)."""
from __future__ import annotations

from typing import Optional

from mltcl.errors import ParameterError
from mltcl.integrators import units
from mltcl.integrators.base import ProgressFn, RenderResult
from mltcl.integrators.passes import BDPT_SETTINGS, BdptPass, BdptSettings
from mltcl.integrators.spec import IntegratorSpec, Stat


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


SPEC = IntegratorSpec(
    "bdpt", "bidirectional path tracing: every connection strategy, power-heuristic MIS", run_bdpt,
    BDPT_SETTINGS, rank=1,
    stats=(Stat("samples_per_s", "camera samples (each with a light subpath) per second"),
           Stat("nonfinite_samples", "NaN/Inf contributions discarded"),
           Stat("max_depth_effective", "the path-length capacity compiled (max_depth, or 32 for -1)"),
           Stat("strategy_images", "per-strategy EXR files written (the strategies setting)")))
