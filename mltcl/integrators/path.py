"""Unidirectional path tracer (kernels/integrators/path.cl): the baseline integrator. One
work-item per pixel (mltcl/integrators/passes.py PixelPass); each work unit (one launch,
mltcl/integrators/units.py) adds a run of samples per pixel; the host film accumulates in
float64, unit by unit in index order."""
from __future__ import annotations

from typing import Optional

from mltcl.device.kernel_args import PATH_TRACE_PIXELS, PATH_TRACE_RECORDS
from mltcl.integrators import units
from mltcl.integrators.base import ProgressFn, RenderResult
from mltcl.integrators.passes import PATH_SETTINGS, WAVEFRONT, PathSettings, PixelPass
from mltcl.integrators.spec import IntegratorSpec, Stat
from mltcl.integrators.wavefront import ENTRY as WF_ENTRY, WavefrontPass, outline_defines, outline_launches, use_wavefront

ENTRY = "integrators/path.cl"


class PathPass(PixelPass):
    """path.cl's kernels; manifold_nee: with manifold next-event estimation (path.h
    MLT_PATH_MANIFOLD_NEE; settings that do not declare it run without)."""

    def __init__(self, ctx, settings):
        super().__init__(ctx, settings, ENTRY, defines=path_defines(getattr(settings, "manifold_nee", False),
                                                                    ctx.rfilter == "box"))

    def stats(self, n_samples, seconds) -> dict:
        return {**super().stats(n_samples, seconds), "wavefront": False}


def path_defines(manifold_nee, box: bool) -> dict:
    """path.cl's -D values besides the scene's: with the one kernel PixelPass launches
    (``box`` filter: pixel sums, else splat records)."""
    d = {"MLT_PATH_SUMS_ONLY": 1} if box else {"MLT_PATH_RECORDS_ONLY": 1}
    if manifold_nee:
        d["MLT_PATH_MANIFOLD_NEE"] = 1
    return d


def path_programs(options, outline, device) -> list:
    """IntegratorSpec.programs: path_wavefront.cl where the outline shows nothing against the
    wavefront (wavefront.outline_defines) and its kernels' first launches, else path.cl and
    the first launch of its kernel for the film's filter (PixelPass: pixel sums for a box
    filter, else splat records) over the first unit's pixels (a tile of the film), in
    work-groups of the launch's default size."""
    box = outline.rfilter == "box"
    first = min(outline.pixels, units.UNIT_SAMPLES)
    wf = outline_defines(outline, options, device)
    if wf is not None:
        return [(WF_ENTRY, wf, outline_launches(first, first) if first else [])]
    launches = [(PATH_TRACE_PIXELS if box else PATH_TRACE_RECORDS, first, "auto")] if first else []
    return [(ENTRY, path_defines(options.get("manifold_nee"), box), launches)]


def run_path(ctx, settings: PathSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render_context.RenderContext (device, packed scene, uploaded buffers, film spec;
    ctx.job: the devices, checkpoint and cluster of the render). The wavefront pass
    (mltcl/integrators/wavefront.py) where the wavefront setting and the render allow it,
    else the megakernel: the same image either way."""
    job = units.job_of(ctx)
    mode = getattr(settings, "wavefront", WAVEFRONT.default)     # settings of an integrator without it: the default
    manifold = bool(getattr(settings, "manifold_nee", False))
    devices = [c.device for c in job.contexts] or [ctx.device]
    if job.client is not None:       # a cluster's workers: devices unknown here, the megakernel unless forced
        devices = devices if mode == "on" else [None]
    if use_wavefront(mode, ctx.packed, ctx.rfilter, manifold, devices):
        pass_ = WavefrontPass(ctx, settings, path_defines(manifold, True))
    else:
        pass_ = PathPass(ctx, settings)
    return units.run_units(pass_, settings, progress, job)


SPEC = IntegratorSpec(
    "path", "unidirectional path tracer with next-event estimation and MIS (the reference)", run_path,
    PATH_SETTINGS, rank=0, programs=path_programs,
    stats=(Stat("samples_per_s", "camera samples per second"),
           Stat("nonfinite_samples", "NaN/Inf samples discarded"),
           Stat("wavefront", "rendered by the wavefront path tracer (the wavefront setting)")))
