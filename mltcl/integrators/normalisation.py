"""The normalisation passes of the Metropolis integrators (mmlt, mlt): b, the image of each
path length integrated over the film, from BDPT's samples (length_means, on the render's
device or its cluster), and how long they run (NORM_*)."""
from __future__ import annotations

import time as _time
import uuid
from collections import deque
from typing import Any, NamedTuple, Optional, Tuple

import numpy as np
import pyopencl as cl

from mltcl import cluster
from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import BDPT_TRACE_LENGTHS, Kernel
from mltcl.errors import DeviceError, MltclError
from mltcl.integrators import units
from mltcl.integrators.passes import BDPT_ENTRY, world_sphere
from mltcl.phases import image_of, phases_of
from mltcl.signals import critical

# b (mmlt: b_k per path length) comes from BDPT passes over the film: at least NORM_SAMPLES
# samples, and with a time budget at least NORM_TIME_SHARE of it; then on while the relative
# standard error of b is above NORM_REL_SE, up to NORM_TIME_SHARE_MAX of the budget (the
# image mean is b: its 1% accuracy needs it; ajar at 60 s, 8% of the time: b's error over 8 seeds had an SD of 0.8%)
NORM_SAMPLES = 1 << 17
# with an spp budget, past NORM_SAMPLES the passes go on while b's relative SE is above
# NORM_REL_SE, up to one sample per NORM_MUTATIONS_PER_SAMPLE mutations of the budget (slit
# at 256 mutations per pixel: b from 2^17 samples alone was 5.3% low)
NORM_MUTATIONS_PER_SAMPLE = 4
NORM_TIME_SHARE = 0.08
NORM_TIME_SHARE_MAX = 0.25
NORM_REL_SE = 0.003


def norm_max_samples(settings, n_pixels: int) -> int:
    """With an spp budget, the most BDPT samples behind b (one per NORM_MUTATIONS_PER_SAMPLE
    mutations, at least NORM_SAMPLES); 0 with a time budget (a share of the time instead)."""
    if settings.spp is None:
        return 0
    return max(NORM_SAMPLES, int(settings.spp) * n_pixels // NORM_MUTATIONS_PER_SAMPLE)


class LengthKernel(NamedTuple):
    """The kernel length_means runs: ``sig`` (BDPT_TRACE_LENGTHS's parameters, then those of
    ``args``) of ``entry``, built with -D MLT_BDPT_MAX_DEPTH and ``defines``."""
    entry: str = BDPT_ENTRY
    sig: Kernel = BDPT_TRACE_LENGTHS
    args: Tuple[Tuple[str, Any], ...] = ()
    defines: Tuple[Tuple[str, Any], ...] = ()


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


class LengthPlan(NamedTuple):
    """What every chunk of one length_means run shares: the kernel, the path-length cap, the
    chunk size (samples per pixel per launch), the factor g per pixel (None: 1), the seed,
    rr_depth, and whether the chunks return their samples' image records."""
    kernel: LengthKernel
    cap: int
    chunk: int
    importance: Optional[np.ndarray]
    seed: int
    rr_depth: int
    image: bool


class LengthChunks:
    """length_means' kernel, buffers and uniforms on one device: run(base, m) renders the m
    samples per pixel from sample index base and returns their per-length sums (float64, the
    same additions wherever it runs) and, with plan.image, the samples' image records."""

    def __init__(self, ctx, plan: LengthPlan):
        dev, npix, cap, chunk = ctx.device, ctx.packed.width * ctx.packed.height, plan.cap, plan.chunk
        self.ctx, self.plan, self.npix = ctx, plan, npix
        prg = ctx.program(plan.kernel.entry, {"MLT_BDPT_MAX_DEPTH": cap, **dict(plan.kernel.defines)})
        self.knl = cl.Kernel(prg, plan.kernel.sig.name)
        self.bufs = {"out_cam": dev.empty(SPLAT.nbytes * npix * chunk),
                     "out_splat": dev.empty(SPLAT.nbytes * npix * chunk * cap),
                     "out_len": dev.empty(4 * cap * npix * chunk)}
        self.bad = dev.buffer(np.zeros(1, np.uint32), writable=True)
        self.use_g = plan.importance is not None
        self.g_buf = dev.buffer(np.ascontiguousarray(plan.importance, np.float32).ravel() if self.use_g
                                else np.ones(1, np.float32))
        self.world = world_sphere(ctx.scene)

    def run(self, base: int, m: int) -> dict:
        ctx, plan, npix, cap, dev = self.ctx, self.plan, self.npix, self.plan.cap, self.ctx.device
        dev.launch(self.knl, npix, *plan.kernel.sig.bind(
            scene=ctx.scene_args, world=self.world, seed=plan.seed, sample_base=base, spp=m, pixel_base=0,
            pixel_count=npix, max_depth=cap, rr_depth=plan.rr_depth, n_nonfinite=self.bad,
            use_importance=int(self.use_g), importance=self.g_buf, **dict(plan.kernel.args), **self.bufs))
        out = np.empty(cap * npix * m, np.float32)
        cl.enqueue_copy(dev.queue, out, self.bufs["out_len"]).wait()
        part = {"m": m}
        if plan.image:
            part["cam"] = np.empty(SPLAT.floats * npix * m, np.float32)
            part["splats"] = np.empty(SPLAT.floats * npix * m * cap, np.float32)
            cl.enqueue_copy(dev.queue, part["cam"], self.bufs["out_cam"])
            cl.enqueue_copy(dev.queue, part["splats"], self.bufs["out_splat"]).wait()
        x = out.reshape(-1, cap).astype(np.float64)
        part["total"], part["total_sq"] = x.sum(0), (x * x).sum(0)
        part["sum_sq"] = float(np.square(x.sum(1)).sum())
        return part


def length_task(scene, scene_hash: str, hide_emitters, plan: LengthPlan, token: str, base: int, m: int) -> dict:
    """On a cluster worker: LengthChunks.run of the render's plan (its kernel and buffers made
    once per worker and render, ``token``)."""
    with cluster.worker_lock:
        ctx, store = cluster.worker_context(scene, scene_hash, hide_emitters)
        if store.get("lengths_token") != token:
            store["lengths"], store["lengths_token"] = LengthChunks(ctx, plan), token
        part = store["lengths"].run(base, m)
    part["worker"] = cluster.worker_address()
    return part


class _LocalChunks:
    """Chunks run here, one at a time, when their result is asked for."""
    window = 1

    def __init__(self, ctx, plan: LengthPlan):
        self.chunks = LengthChunks(ctx, plan)

    def submit(self, base: int, m: int):
        return base, m

    def result(self, handle) -> dict:
        return self.chunks.run(*handle)

    def cancel(self, handle) -> None:
        pass


class _ClusterChunks:
    """Chunks as tasks on the render's cluster, a few per worker thread in flight; a task
    Dask could not finish is submitted again (cluster.RETRIES)."""

    def __init__(self, job, plan: LengthPlan):
        self.client, self.plan = job.client, plan
        self.scene = cluster.Shared(self.client, job.scene)
        self.args = (job.scene_hash, job.header.get("settings", {}).get("hide_emitters"), plan, uuid.uuid4().hex[:16])
        self.window = cluster.task_slots(self.client) * cluster.TASKS_PER_THREAD

    def _submit(self, base: int, m: int, attempt: int, scene_f):
        return self.client.submit(length_task, scene_f, *self.args, base, m, pure=False,
                                  key=f"mltcl-lengths-{self.args[-1]}-{base}-{attempt}")

    def submit(self, base: int, m: int):
        scene_f = self.scene.future()
        return base, m, scene_f, self._submit(base, m, 0, scene_f)

    def result(self, handle) -> dict:
        base, m, used, fut = handle
        for attempt in range(1, cluster.RETRIES + 2):
            try:
                part = fut.result()
                part.pop("worker")
                return part
            except MltclError:
                raise
            except Exception as e:  # noqa: B902 - Dask could not finish it (its workers died)
                if attempt > cluster.RETRIES:
                    raise DeviceError(f"cluster task failed {attempt} times: {type(e).__name__}: {e}") from None
                used = self.scene.renew(used)
                fut = self._submit(base, m, attempt, used)

    def cancel(self, handle) -> None:
        handle[3].cancel()


def length_means(ctx, cap: int, n_samples: int, seed: int, rr_depth: int, min_seconds: float = 0.0,
                 max_seconds: float = 0.0, rel_se: float = 0.0, other_var: float = 0.0, max_samples: int = 0,
                 importance: Optional[np.ndarray] = None, kernel: Optional["LengthKernel"] = None,
                 step: Optional[str] = None):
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
    the target g Y(f) (mltcl/integrators/importance.py). ``kernel``: a hooked program's
    kernel in place of bdpt.cl's bdpt_trace_lengths (kernels/integrators/bdpt_sample.h's
    length hook: mlt's chains' share, mltcl/integrators/mlt.py chain_lengths). The samples'
    image (out_cam, out_splat: BDPT's, without importance or the hook's weight) goes into the
    render's PhaseImage (mltcl/phases.py). ``step``: the name under which the passes' sums are
    recorded after every pass in the render's Phases (a resumed render goes on from them; a
    finished step runs no more passes).

    The passes run in chunks (sample ranges) on this device, or as tasks on the render's
    cluster, merged here in sample order: the chunks and the sums are the same either way,
    and a chunk past the last one the stopping rule asks for is dropped."""
    npix = ctx.packed.width * ctx.packed.height
    acc = image_of(ctx)
    phases = phases_of(ctx.job) if step is not None and getattr(ctx, "job", None) is not None else None
    spp = max(1, -(-int(n_samples) // npix))
    per_spp = npix * (SPLAT.nbytes * (1 + cap) + 4 * cap)
    chunk = max(1, min(spp, units.MAX_RECORD_BYTES // per_spp))
    plan = LengthPlan(kernel or LengthKernel(), int(cap), chunk,
                      None if importance is None else np.ascontiguousarray(importance, np.float32),
                      int(seed), int(rr_depth), acc is not None)
    job = units.job_of(ctx)
    runner = _ClusterChunks(job, plan) if job.client is not None else _LocalChunks(ctx, plan)
    total, total_sq = np.zeros(cap), np.zeros(cap)
    sum_sq = 0.0                     # of each sample's sum over the lengths
    done = 0
    t0 = _time.perf_counter()
    before = phases.enter(step, "normalisation") if phases is not None else None
    if before is not None:              # a resumed render: the passes so far
        total, total_sq = np.array(before["total"], np.float64), np.array(before["total_sq"], np.float64)
        sum_sq, done = float(before["sum_sq"]), int(before["passes_spp"])
        t0 -= float(before["seconds"])

    def more() -> bool:
        if before is not None and int(before["done"]):
            return False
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
    pending: deque = deque()
    submitted = done                 # samples per pixel handed out
    while more():
        while len(pending) < runner.window:
            m = min(chunk, spp - submitted) if submitted < spp else 1
            pending.append(runner.submit(submitted, m))
            submitted += m
        with critical():                 # a stop signal waits for the pass: its samples are kept
            part = runner.result(pending.popleft())
            if acc is not None:
                acc.add(part["cam"], part["splats"], part["m"])
            total += part["total"]
            total_sq += part["total_sq"]
            sum_sq += part["sum_sq"]
            done += part["m"]
            if phases is not None:
                phases.put(step, total=total.copy(), total_sq=total_sq.copy(), sum_sq=sum_sq, passes_spp=done,
                           seconds=_time.perf_counter() - t0)
    for h in pending:
        runner.cancel(h)
    if phases is not None and not (before is not None and int(before["done"])):
        phases.put(step, done=True, total=total, total_sq=total_sq, sum_sq=sum_sq, passes_spp=done,
                   seconds=_time.perf_counter() - t0)
    n = done * npix
    mean = total / n
    var = np.maximum(total_sq / n - mean * mean, 0.0) / max(n - 1, 1)
    var_total = max(sum_sq / n - float(mean.sum()) ** 2, 0.0) / max(n - 1, 1)
    return LengthMeans(mean, var, n, var_total)
