"""Primary-sample-space MLT (Kelemen et al. 2002) over the path tracer.

Bootstrap: N path-traced PSS samples, weights w_i = I(x_i), b = mean(w_i) (float64), chain
starts by systematic resampling. Chains then run on the device (kernels/integrators/
mlt/primary_sample.h); the host splats their records and normalises by the mutations executed,
so a time-budgeted or interrupted render is still an unbiased-in-the-limit image.
"""
from __future__ import annotations

import functools
import time as _time
from typing import Optional

import numpy as np

from mltcl.checkpoint import ChainCheckpoints
from mltcl.device.constants import PSS_CAMERA, PSS_LAYOUT
from mltcl.device.kernel_args import PSSMLT_TARGET
from mltcl.errors import ParameterError
from mltcl.integrators import registry
from mltcl.integrators.base import ProgressFn, RenderResult, begin, keep_partial
from mltcl.integrators.primary_sample import NCOUNT, PrimarySampleChains, chain_film_budget, pss_counts, run_chains
from mltcl.integrators.path import film_padding

ENTRY = "integrators/pssmlt.cl"
PSS_VERTEX_BASE, PSS_VERTEX_DIMS = PSS_LAYOUT["vertex_base"], PSS_LAYOUT["vertex_dims"]
PSS_DEPTH_CAP = 64                           # bounces with stored coordinates (more: redrawn each step)


#: settings (declared, with their defaults and where they were measured, in
#: mltcl/integrators/registry.py PSSMLT)
PssmltSettings = registry.PSSMLT.settings_class()


def pss_dims(depth: int) -> int:
    """Primary-sample dimensions of a path of ``depth`` bounces (kernels/integrators/pss.h)."""
    return PSS_VERTEX_BASE + PSS_VERTEX_DIMS * int(depth)


def default_chains(device) -> int:
    return 65536 if device.is_gpu else 4096


def pss_steps(settings, n_dims: int, width: int, height: int, film_x: int = PSS_CAMERA["film_x"]) -> np.ndarray:
    """Small-step ranges (s1, s2) per dimension: the settings' step_s1/s2, and for the film
    coordinates film_x, film_x + 1 steps of film_step_px pixels down to 1/16 of that."""
    steps = np.empty((n_dims, 2), np.float32)
    steps[:, 0], steps[:, 1] = settings.step_s1, settings.step_s2
    for d, size in ((film_x, width), (film_x + 1, height)):
        s2 = min(settings.film_step_px / size, 0.5)
        steps[d] = (s2 / 16.0, s2)
    return steps


def run_pssmlt(ctx, settings: PssmltSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    max_depth, rr_depth, seed = begin(registry.PSSMLT, settings)
    p_large = float(settings.p_large)
    dev, ps = ctx.device, ctx.packed
    n_chains = int(settings.chains) if settings.chains is not None else default_chains(dev)
    n_boot = int(settings.bootstrap) if settings.bootstrap is not None else max(16 * n_chains, 1 << 17)
    depth_layout = min(max_depth, PSS_DEPTH_CAP)
    n_dims = pss_dims(depth_layout)
    w, h = ps.width, ps.height
    steps = pss_steps(settings, n_dims, w, h)

    # picklable: cluster workers build their own engines (mltcl/cluster_mlt.py)
    make = functools.partial(make_engine, max_depth=max_depth, rr_depth=rr_depth, n_dims=n_dims, steps=steps,
                             seed=seed)
    job = chain_job(ctx, "pssmlt", cluster=True)
    eng = chain_engine(job, make, n_chains, seed, n_dims, n_boot)
    t_start = _time.perf_counter()
    if job.resume is None:
        eng.bootstrap(n_boot)
        eng.init_chains()
    film, budget = chain_film_budget(ctx, settings, progress, t_start)
    ckpts = ChainCheckpoints(job, eng, film, budget)
    if job.resume is not None:
        ckpts.restore()
    boot = eng.bootstrap_result
    result = RenderResult(image=None)
    reference = _reference(settings.reference, w, h)
    history = []
    with keep_partial(result, budget):
        last = [_time.perf_counter(), 0]       # time and mutations at the previous launch's end

        def record(eng):
            now, n = _time.perf_counter(), eng.stats.mutations
            rate = (n - last[1]) / max(now - last[0], 1e-9)
            last[:] = [now, n]
            history.append(_launch_record(eng, boot, film, w * h, now - t_start, rate, settings.mis, reference))
        ckpts.then = record                    # then a checkpoint, when one is due
        run_chains(eng, film, budget, p_large, settings.mis, after_launch=ckpts)
    ckpts.save()
    n_mut = eng.stats.mutations
    # Without MIS the image is linear in b: rescale to b refined by the large steps. With MIS,
    # b also sits in the weights' denominators, so the bootstrap b used there is kept.
    b_final, n_b = eng.refined_b()
    if settings.mis:
        b_final, n_b = boot.b, boot.n
    scale = (w * h / n_mut) * (b_final / boot.b) if n_mut else 0.0
    result.image = film.develop_splat(scale) if n_mut else np.zeros((h, w, 3), np.float32)
    st = eng.stats.as_dict()
    el = _time.perf_counter() - t_start + ckpts.seconds_before
    result.stats = {
        "integrator": "pssmlt", "seed": seed, "seconds": el, "chains": n_chains,
        "mutations_per_pixel": n_mut / (w * h), "spp": n_mut / (w * h),
        "bootstrap_samples": n_boot, "b": b_final, "b_bootstrap": boot.b, "b_bootstrap_se": boot.b_se,
        "b_samples": n_b,
        "bootstrap_seconds": boot.seconds, "p_large": p_large, "mis": bool(settings.mis),
        "pss_dims": n_dims, "max_depth": settings.max_depth, "rr_depth": rr_depth, **st,
        "history": history, "bootstrap_history": bootstrap_history(boot.I),
    }
    if job.resume is not None:
        result.stats["resumed_from_spp"] = job.resume.header["n_samples"]
    if hasattr(eng, "device_share"):
        result.stats["device_share"] = eng.device_share()
    return result


def make_engine(c, n: int, offset: int = 0, *, max_depth: int, rr_depth: int, n_dims: int, steps, seed: int):
    """The PrimarySampleChains of n chains from chain ``offset`` on RenderContext c."""
    # the kernel gets the real max_depth: coordinates past the layout are redrawn
    # independently at every proposal (pss_value), which keeps the proposal symmetric
    return PrimarySampleChains(c.device, c.program(ENTRY), PSSMLT_TARGET.bind(
        scene=c.scene_args, max_depth=max_depth, rr_depth=rr_depth), n_dims, steps, n, seed, chain_offset=offset)


def chain_engine(job, make, n_chains: int, seed: int, n_dims: int, n_boot: int):
    """One device: its PrimarySampleChains; several: a MultiEngine over them (mltcl/integrators/mlt_multi.py);
    a cluster: a ClusterEngine (mltcl/cluster_mlt.py). The chains' state is planned first
    (mltcl/memory.py)."""
    from mltcl import memory
    devices = [c.device for c in job.contexts]
    change = "fewer chains (chains)"
    needs = [memory.Need(f"{n_chains} chains' primary-sample vectors ({n_dims} floats each)",
                         4 * n_dims * n_chains, "device", change),
             memory.Need(f"{n_chains} chains' state and counters", (4 * (9 + 4) + 4 * NCOUNT) * n_chains, "device",
                         change, single=False),
             memory.Need("a launch's splat records", 64 << 20, "device", change),
             memory.Need(f"{n_boot} bootstrap samples", 8 * n_boot, "host", "fewer bootstrap samples (bootstrap)"),
             memory.Need("the chains' state (a checkpoint's copy)", 4 * (n_dims + 13 + NCOUNT) * n_chains, "host",
                         change)]
    ctx = job.contexts[0] if job.contexts else job.host
    pad = film_padding(ctx.rfilter, ctx.rfilter_radius, ctx.rfilter_stddev)
    needs.append(memory.Need(f"a {ctx.packed.width} x {ctx.packed.height} film's float64 accumulators",
                             memory.film_bytes(ctx.packed.width, ctx.packed.height, pad), "host",
                             "a smaller film (width, height)"))
    memory.check(needs, devices)
    if job.client is not None:
        from mltcl.cluster_mlt import ClusterEngine
        return ClusterEngine(job, make, n_chains, seed, n_dims)
    if len(job.contexts) == 1:
        return make(job.contexts[0], n_chains)
    from mltcl.integrators.mlt_multi import MultiEngine
    return MultiEngine(job.contexts, make, n_chains, seed)


def chain_job(ctx, name: str, cluster: bool = False):
    """The render's Job (mltcl/integrators/units.py) for a Metropolis integrator: local
    devices, or a cluster where the integrator runs on one (``cluster``: its engine comes
    from chain_engine and its ``make`` pickles)."""
    from mltcl.integrators import units
    job = units.job_of(ctx)
    if job.client is not None and not cluster:
        raise ParameterError(f"{name} renders on the devices of one process "
                             "(on a cluster: path, bdpt, pssmlt, mmlt, mlt)")
    return job


# ----------------------------------------------------------------------------- time series
def _reference(path, w: int, h: int):
    """The reference image for the relMSE of the time series (None without one)."""
    if path is None:
        return None
    from mltcl.errors import ParameterError
    from mltcl.imageio import read_image
    ref = read_image(path)
    if ref.shape[:2] != (h, w) or ref.shape[2] < 3:
        raise ParameterError(f"reference {path!r} is {ref.shape[1]} x {ref.shape[0]}, the film {w} x {h}")
    return np.asarray(ref[:, :, :3], np.float64)


def _launch_record(eng, boot, film, n_pixels: int, seconds: float, launch_rate: float, mis: bool, reference):
    """One record of the ``history`` statistic, after a launch."""
    from mltcl.metrics import relative_squared_error
    b, n_b = eng.refined_b()                  # also reads the chain counters
    c = eng.stats.counts
    # the large steps are independent samples like the bootstrap's: the bootstrap's
    # spread gives the standard error of b from n_b of them
    sd = boot.b_se * np.sqrt(boot.n)
    rec = {"seconds": seconds, "mutations": int(eng.stats.mutations), "mutations_per_s": launch_rate,
           **{k: v for k, v in pss_counts(c).items() if k.startswith(("proposed", "accepted"))},
           "b": b, "b_se": float(sd / np.sqrt(n_b)), "b_samples": int(n_b)}
    if reference is not None:
        b_img = boot.b if mis else b
        img = film.develop_splat(n_pixels / eng.stats.mutations * b_img / boot.b)
        rec["relmse"] = float(relative_squared_error(img.astype(np.float64), reference).mean())
    return rec


def bootstrap_history(I: np.ndarray, first: int = 64):
    """(samples, b, b_se) over the bootstrap's prefixes of first, 2 first, ... samples and
    all of them: how b settles as the bootstrap grows."""
    w = np.asarray(I, np.float64)
    s1, s2 = np.cumsum(w), np.cumsum(w * w)
    ns = [n for n in (first << k for k in range(64)) if n < len(w)] + [len(w)]
    out = []
    for n in ns:
        mean = s1[n - 1] / n
        var = max(0.0, (s2[n - 1] - n * mean * mean) / (n - 1)) if n > 1 else 0.0
        out.append({"samples": int(n), "b": float(mean), "b_se": float(np.sqrt(var / n))})
    return out


def summary(st: dict) -> str:
    """Extra lines of the CLI's summary (registry.PSSMLT.summary)."""
    if "b" not in st:
        return ""
    pct = lambda v: "n/a" if v is None else f"{100 * v:.1f}%"  # noqa: E731
    return (f"b = {st['b']:.5g} (bootstrap {st.get('b_bootstrap', 0):.5g} +- {st.get('b_bootstrap_se', 0):.2g},"
            f" {st.get('bootstrap_samples')} samples; refined with {st.get('b_samples')} samples)"
            f"\n  acceptance: large {pct(st.get('acceptance_large'))}, small {pct(st.get('acceptance_small'))},"
            f" all {pct(st.get('acceptance'))}; zero-contribution proposals {pct(st.get('zero_fraction'))};"
            f" non-finite {st.get('nonfinite_proposals', 0)}; {st.get('chains')} chains")
