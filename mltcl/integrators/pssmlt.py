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
from mltcl.device.constants import PSS_LAYOUT
from mltcl.device.kernel_args import PSSMLT_TARGET
from mltcl.integrators.base import ProgressFn, RenderResult, begin, keep_partial
from mltcl.integrators.chain_setup import (PSS_STATS, bootstrap_setting, chain_engine, chain_job, pss_settings,
                                           pss_steps, pss_summary)
from mltcl.integrators.passes import MANIFOLD_NEE
from mltcl.integrators.spec import COMMON, IntegratorSpec, Setting, Stat
from mltcl.integrators.primary_sample import PrimarySampleChains, chain_film_budget, pss_counts, run_chains
from mltcl.phases import chains_resumed, image_of, phases_of
from mltcl.signals import critical

ENTRY = "integrators/pssmlt.cl"
PSS_VERTEX_BASE, PSS_VERTEX_DIMS = PSS_LAYOUT["vertex_base"], PSS_LAYOUT["vertex_dims"]
PSS_DEPTH_CAP = 64                           # bounces with stored coordinates (more: redrawn each step)
#: bootstrap samples per launch on one device (a stop keeps the launches done)
BOOT_PHASE_BATCH = 1 << 16


def pss_dims(depth: int) -> int:
    """Primary-sample dimensions of a path of ``depth`` bounces (kernels/integrators/pss.h)."""
    return PSS_VERTEX_BASE + PSS_VERTEX_DIMS * int(depth)


def run_pssmlt(ctx, settings: PssmltSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    max_depth, rr_depth, seed = begin(SPEC.settings, settings)
    p_large = float(settings.p_large)
    dev, ps = ctx.device, ctx.packed
    chosen = SPEC.choose(settings, dev)
    n_chains, n_boot = int(chosen.chains), int(chosen.bootstrap)
    depth_layout = min(max_depth, PSS_DEPTH_CAP)
    n_dims = pss_dims(depth_layout)
    w, h = ps.width, ps.height
    steps = pss_steps(settings, n_dims, w, h)

    # picklable: cluster workers build their own engines (mltcl/cluster_mlt.py)
    make = functools.partial(make_engine, max_depth=max_depth, rr_depth=rr_depth, n_dims=n_dims, steps=steps,
                             seed=seed, manifold_nee=bool(settings.manifold_nee))
    job = chain_job(ctx, "pssmlt", cluster=True)
    eng = chain_engine(job, make, n_chains, seed, n_dims, n_boot)
    t_start = _time.perf_counter()
    resumed = chains_resumed(job)
    if not resumed:
        bootstrap_phase(eng, n_boot, phases_of(job), image_of(ctx))
        phases_of(job).enter("start")
        eng.init_chains()
    film, budget = chain_film_budget(ctx, settings, progress, t_start)
    ckpts = ChainCheckpoints(job, eng, film, budget)
    if resumed:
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


def bootstrap_phase(eng, n_boot: int, phases, image) -> None:
    """eng's bootstrap of n_boot samples as the render's step "bootstrap" (mltcl/phases.py):
    on one device BOOT_PHASE_BATCH samples per launch, each launch's I and tags recorded and
    its samples added to the image's part "bootstrap" (a path-traced image: the samples'
    film positions are uniform); on several devices or a cluster all at once. A resumed
    render takes the recorded samples and renders the rest."""
    st = phases.enter("bootstrap")
    if st is not None and int(st["done"]):
        eng.set_bootstrap(np.asarray(st["I"], np.float32), np.asarray(st["tag"], np.uint32), float(st["seconds"]))
        return
    done = int(st["samples"]) if st is not None else 0
    seconds = float(st["seconds"]) if st is not None else 0.0
    I, tag = np.empty(n_boot, np.float32), np.empty(n_boot, np.uint32)
    if done:
        I[:done], tag[:done] = st["I"], st["tag"]
    if isinstance(eng, PrimarySampleChains):
        m_max = min(BOOT_PHASE_BATCH, max(n_boot - done, 1))
        film, L = np.empty((m_max, 2), np.float32), np.empty((m_max, 3), np.float32)
        for base in range(done, n_boot, m_max):
            m = min(m_max, n_boot - base)
            with critical():             # a stop signal waits for the launch: its samples are kept
                t0 = _time.perf_counter()
                eng.bootstrap_range(base, m, I[base:base + m], tag[base:base + m], film[:m], L[:m])
                seconds += _time.perf_counter() - t0
                image.add_uniform("bootstrap", film[:m], L[:m], m, 1.0)
                phases.put("bootstrap", I=I[:base + m], tag=tag[:base + m], samples=base + m, seconds=seconds)
        eng.set_bootstrap(I, tag, seconds)
    else:
        bs = eng.bootstrap(n_boot)
        with critical():
            image.add_uniform("bootstrap", bs.film[done:], bs.L[done:], n_boot - done, 1.0)
            bs.film = bs.L = None
            I, tag, seconds = bs.I, bs.tag, seconds + bs.seconds
    phases.put("bootstrap", done=True, I=I, tag=tag, samples=n_boot, seconds=seconds)


def make_engine(c, n: int, offset: int = 0, *, max_depth: int, rr_depth: int, n_dims: int, steps, seed: int,
                manifold_nee: bool = False):
    """The PrimarySampleChains of n chains from chain ``offset`` on RenderContext c (manifold_nee: the
    path tracer with manifold next-event estimation, path.h; it draws no other numbers)."""
    # the kernel gets the real max_depth: coordinates past the layout are redrawn
    # independently at every proposal (pss_value), which keeps the proposal symmetric
    defines = {"MLT_PATH_MANIFOLD_NEE": 1} if manifold_nee else {}
    return PrimarySampleChains(c.device, c.program(ENTRY, defines), PSSMLT_TARGET.bind(
        scene=c.scene_args, max_depth=max_depth, rr_depth=rr_depth), n_dims, steps, n, seed, chain_offset=offset)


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


SPEC = IntegratorSpec(
    "pssmlt", "primary-sample-space MLT (Kelemen et al. 2002) over the path tracer", run_pssmlt,
    COMMON + pss_settings(4096, bootstrap_setting("bootstrap samples: chain starts are resampled from them and b "
                                                  "is estimated from them", 16, 17),
                          p_large=0.3, step_s1=1.0 / 4096.0, step_s2=1.0 / 512.0) + (
        MANIFOLD_NEE,
        Setting("reference", str, None, "a reference image (EXR) of the same size: the time series in the "
                "statistics (history) then also records the relMSE after every launch", xml=False,
                metavar="REF", must="an image file name"),
    ),
    stats=PSS_STATS + (
        Stat("history", "time series: one record per launch (seconds, mutations, mutations_per_s, the "
                        "cumulative proposed/accepted large and small steps, b refined with its SE, relmse "
                        "given a reference); mltcl/diagnostics.py plots it"),
        Stat("bootstrap_history", "b and its standard error as the bootstrap grows: records of "
                                  "(samples, b, b_se) over doubling prefixes of the bootstrap")),
    summary=pss_summary, rank=2)
PssmltSettings = SPEC.settings_class()
