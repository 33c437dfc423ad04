"""Work units of the sample-pass integrators (path, bdpt) and the loop that runs them on
one or several devices, checkpoints them and merges their results.

A unit is a run of samples per pixel, ``[sample_base, sample_base + spp)``, of a range of
pixels (the whole film unless the film is larger than a unit: then a unit is one sample
of ``tile`` consecutive pixels), keyed by its index. Its result is a pure function of (scene, settings, seed, unit): the kernels draw
sample ``k`` of pixel ``p`` from (seed, p, k) alone, and a unit is exactly one kernel
launch, so which device ran it, and when, does not change a bit of it. The schedule of
units depends only on the budget and the film size (never on timing or on the devices):
unit i has ``min(cap, 2^i)`` spp, the last one cut to the sample budget. The host film
(float64 sums plus the counts that normalise them) adds the units' results strictly in
unit-index order, since float64 addition is not associative: the image of a render is the
same whether one device or four ran it, and whether it ran through or was resumed from a
checkpoint (tests/scale).

A *pass* is the integrator's side (mltcl/integrators/passes.py PixelPass, BdptPass):

    spp_cap, tile                the unit size cap (spp) and pixels per unit (unit_shape)
    plan(devices)                memory needed, as mltcl.memory.Need rows (checked before
                                 anything is allocated)
    new_film()                   an empty host Film
    prepare(ctx)                 per-device state (kernel, buffers) on a RenderContext
    run_unit(state, unit)        the unit's raw result: {"out": host arrays, "nonfinite": n}
    start_unit(state, unit),     optional, with IN_FLIGHT: run_unit in two halves, enqueue
    finish_unit(state)           and wait; a lane then keeps IN_FLIGHT units on its device,
                                 each in its own state, so that the device runs the next
                                 while the host reads back the last (passes.py SamplePass)
    merge(film, raw, unit)       add a unit's raw result to the film
    image(film, n_samples)       the developed image
    stats(n_samples, seconds)    the integrator's statistics

:func:`run_units` drives a pass over lanes: one thread per local device, each taking the
next unit when it is free (a faster device does more units), or a Dask cluster
(mltcl/cluster.py) whose tasks are units.
"""
from __future__ import annotations

import queue
import threading
import time as _time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from mltcl.errors import DeviceError, MltclError
from mltcl.integrators.base import RenderResult
from mltcl.signals import critical

#: camera samples per unit at most (spp x pixels): a unit takes about 0.05 to 0.5 s on a
#: CPU, so several devices share the work evenly to the end (the last unit is the only
#: one a device may wait for) and a time budget is met within a unit; a film of more
#: pixels than this has 1-spp units
UNIT_SAMPLES = 1 << 18
#: units that may finish ahead of the first unmerged one (bounds the host memory they hold)
MAX_AHEAD_PER_LANE = 4
#: seconds between checkpoints by default (--checkpoint-every)
DEFAULT_CHECKPOINT_EVERY_S = 60.0


#: record bytes of one unit at most (splat records, host and device)
MAX_RECORD_BYTES = 64 << 20


@dataclass(frozen=True)
class Unit:
    index: int
    sample_base: int
    spp: int
    pixel_base: int = 0
    pixel_count: int = 0          # 0: the whole film


def unit_shape(n_pixels: int, spp_max: int, sample_bytes: int = 0, largest_sample_bytes: int = 0,
               launch_bytes: int = 0, max_alloc: int = 1 << 62):
    """(tile, spp_cap): pixels and samples per pixel of a unit. A unit has at most
    UNIT_SAMPLES samples, at most MAX_RECORD_BYTES of records (``sample_bytes`` per pixel
    sample, in all its buffers) and no buffer above ``max_alloc`` (``largest_sample_bytes``
    per pixel sample in the largest, ``launch_bytes`` per pixel whatever the spp). A film
    that fits is one tile; a larger one is cut into tiles of 1-spp units."""
    limit = UNIT_SAMPLES
    if sample_bytes:
        limit = min(limit, MAX_RECORD_BYTES // sample_bytes, max_alloc // max(1, largest_sample_bytes))
    if launch_bytes:
        limit = min(limit, max_alloc // launch_bytes) if n_pixels > max_alloc // launch_bytes else limit
    limit = max(1, limit)
    if n_pixels <= limit:
        return n_pixels, max(1, min(int(spp_max), limit // n_pixels))
    return limit, 1


class Schedule:
    """Units in index order from (next_index, next_base); ``total_spp`` None = open-ended
    (a time budget); indices in ``skip`` were done already (merged past a gap). One tile
    (``tile`` >= n_pixels): unit i has min(cap, 2^i) spp; several: unit i is sample
    i // n_tiles of tile i % n_tiles."""

    def __init__(self, cap: int, total_spp: Optional[int], next_index: int = 0, next_base: int = 0,
                 skip=(), n_pixels: int = 1, tile: int = 1):
        self.cap = int(cap)
        self.total = None if total_spp is None else int(total_spp)
        self.index, self.base = int(next_index), int(next_base)
        self.skip = {int(u[0]): int(u[2]) for u in skip}      # index -> spp (of (index, base, spp))
        self.n_pixels, self.tile = int(n_pixels), max(1, int(tile))
        self.n_tiles = -(-self.n_pixels // self.tile) if self.tile < self.n_pixels else 1

    def size(self, index: int) -> int:
        return min(self.cap, 1 << min(index, 30))

    def next(self) -> Optional[Unit]:
        if self.n_tiles > 1:
            return self._next_tile()
        while True:
            n = self.size(self.index)
            if self.total is not None:
                n = min(n, self.total - self.base)
                if n <= 0:
                    return None
            u = Unit(self.index, self.base, n, 0, self.n_pixels)
            self.index += 1
            if u.index in self.skip:
                self.base += self.skip[u.index]
                continue
            self.base += n
            return u

    def _next_tile(self) -> Optional[Unit]:
        while True:
            k, t = divmod(self.index, self.n_tiles)
            if self.total is not None and k >= self.total:
                return None
            first = t * self.tile
            u = Unit(self.index, k, 1, first, min(self.tile, self.n_pixels - first))
            self.index += 1
            self.base = self.index // self.n_tiles
            if u.index not in self.skip:
                return u


@dataclass
class Job:
    """How a render runs besides its settings: devices, checkpointing, resumption, cluster."""
    contexts: list = field(default_factory=list)   # RenderContexts, one per local device
    checkpoint: Optional[str] = None
    checkpoint_every_s: float = DEFAULT_CHECKPOINT_EVERY_S
    resume: Optional[object] = None                 # mltcl.checkpoint.Checkpoint
    client: Optional[object] = None                 # a dask.distributed.Client
    scene_hash: str = ""
    scene: Optional[object] = None                  # the Scene (sent to cluster workers)
    host: Optional[object] = None                   # with a cluster: this process's RenderContext
    header: dict = field(default_factory=dict)      # what a checkpoint records besides the state
    pass_image: Optional[object] = None             # a Metropolis render's image before its chains (phases.PhaseImage)
    phases: Optional[object] = None                 # its steps before the chains (mltcl/phases.py Phases)
    side: bool = False                              # a side pass (side_pass): a stop ends the whole render


def job_of(ctx) -> Job:
    """The Job a RenderContext carries (mltcl/render.py), or one for that context alone."""
    job = getattr(ctx, "job", None)
    return job if job is not None else Job(contexts=[ctx])


@contextmanager
def side_pass(ctx, job: Job):
    """ctx.job while a Metropolis render runs a pass of its own (mmlt's direct image, mlt's
    specular image): ``job``'s devices and cluster without its checkpoint or resumption (the
    pass's result goes into the caller's checkpoint)."""
    saved, ctx.job = ctx.job, Job(contexts=job.contexts, client=job.client, scene=job.scene,
                                  scene_hash=job.scene_hash, side=True)
    try:
        yield
    finally:
        ctx.job = saved


class _Dispatch:
    """Hands out units in order to whichever lane asks (under a lock); lost units go out
    again first."""

    def __init__(self, schedule: Schedule, time_s: Optional[float], t0: float, max_ahead: int):
        self.lock = threading.Lock()
        self.schedule = schedule
        self.time_s, self.t0 = time_s, t0
        self.retry: List[Unit] = []
        self.stopped = False
        self.max_ahead = max_ahead
        self.merged_next = schedule.index            # first unmerged index (set by the merger)

    def take(self, wait: bool = True) -> Optional[Unit]:
        while True:
            with self.lock:
                if self.retry:
                    return self.retry.pop(0)
                if self.stopped:
                    return None
                if self.time_s is not None and _time.perf_counter() - self.t0 >= self.time_s:
                    self.stopped = True
                    return None
                if self.schedule.index < self.merged_next + self.max_ahead:
                    u = self.schedule.next()
                    if u is None:
                        self.stopped = True
                    return u
            if not wait:
                return False
            _time.sleep(0.005)

    def give_back(self, unit: Unit) -> None:
        with self.lock:
            self.retry.append(unit)
            self.retry.sort(key=lambda u: u.index)

    def stop(self) -> None:
        with self.lock:
            self.stopped = True


@dataclass
class LaneStats:
    name: str
    label: str = ""               # short, for the progress line (default: the name's first word)
    units: int = 0
    spp: int = 0
    seconds: float = 0.0
    error: Optional[str] = None

    def __post_init__(self):
        self.label = self.label or self.name.split(" ")[0]


def lane_name(device) -> str:
    info = getattr(device, "info", None)
    return f"[{info.index}] {device.name}" if info is not None else device.name


def in_flight(pass_) -> int:
    """Units a local lane keeps on its device at once (see the module docstring)."""
    return int(getattr(pass_, "IN_FLIGHT", 1)) if hasattr(pass_, "start_unit") else 1


def _local_lane(pass_, ctx, lane: LaneStats, dispatch: _Dispatch, results: "queue.Queue"):
    """A local device's thread: up to in_flight(pass_) units enqueued at once, each in its
    own state, finished in the order they started, so that the device need not wait for
    the host's reading of the last one."""
    if hasattr(pass_, "start_unit"):
        start, finish = pass_.start_unit, pass_.finish_unit
    else:                              # a pass with run_unit only: one unit at a time
        def start(state, unit):
            state["unit"] = unit

        def finish(state):
            return pass_.run_unit(state["state"], state.pop("unit"))
    flying: List[tuple] = []           # (state, unit), oldest first
    try:
        free = [pass_.prepare(ctx) for _ in range(in_flight(pass_))]
        if not hasattr(pass_, "start_unit"):
            free = [{"state": s} for s in free]
    except BaseException as e:  # noqa: B902 - reported by the merger
        results.put(("dead", lane, None, e))
        return
    busy_since = None                  # the device has had work since then
    unit = None
    try:
        while True:
            while free:
                unit = dispatch.take(wait=not flying)
                if not unit:           # None: no more units; False: too far ahead for now
                    break
                start(free[-1], unit)
                flying.append((free.pop(), unit))
                busy_since = busy_since if busy_since is not None else _time.perf_counter()
            if not flying:
                break
            state, unit = flying.pop(0)
            raw = finish(state)
            free.append(state)
            now = _time.perf_counter()
            lane.seconds += now - busy_since
            busy_since = now if flying else None
            results.put(("done", lane, unit, raw))
    except BaseException as e:  # noqa: B902
        for u in {id(u): u for u in [unit] + [u for _, u in flying] if u}.values():
            dispatch.give_back(u)
        results.put(("dead", lane, unit, e))
        return
    results.put(("exit", lane, None, None))


class RunState:
    """What the merger holds: the film of the merged units and the counts."""

    def __init__(self, pass_, resume):
        self.film = pass_.new_film()
        self.n_pixels = pass_.n_pixels
        self.pixel_samples = 0
        self.nonfinite = 0
        self.seconds_before = 0.0
        self.next_index, self.next_base = 0, 0
        self.beyond: List[tuple] = []       # merged units past the first gap: (index, base, spp)
        if resume is not None:
            resume.restore_film(self.film)
            h = resume.header
            self.pixel_samples, self.nonfinite = int(h["pixel_samples"]), int(h["nonfinite"])
            self.seconds_before = float(h["seconds"])
            self.next_index, self.next_base = int(h["next_index"]), int(h["next_base"])
            self.beyond = [tuple(u) for u in h.get("beyond", [])]

    @property
    def n_samples(self):
        """Samples per pixel done (a fraction while a pass over the tiles is partial)."""
        q, r = divmod(self.pixel_samples, self.n_pixels)
        return q if r == 0 else self.pixel_samples / self.n_pixels

    def add(self, pass_, unit: Unit, raw) -> None:
        pass_.merge(self.film, raw, unit)
        self.pixel_samples += unit.spp * unit.pixel_count
        self.nonfinite += int(raw["nonfinite"])
        if unit.index == self.next_index:
            self.next_index, self.next_base = unit.index + 1, unit.sample_base + unit.spp
            done = {u[0]: u for u in self.beyond}
            while self.next_index in done:               # a gap closed
                u = done.pop(self.next_index)
                self.next_index, self.next_base = u[0] + 1, u[1] + u[2]
            self.beyond = sorted(done.values())
        else:
            self.beyond = sorted(self.beyond + [(unit.index, unit.sample_base, unit.spp)])


def run_units(pass_, settings, progress, job: Job, spp_word: str = "samples/s") -> RenderResult:
    """Run ``pass_``'s units for the budget in ``settings`` (spp: total samples per pixel,
    or time: seconds of this run) on ``job``'s lanes; see the module docstring."""
    from mltcl import checkpoint as ckpt
    from mltcl import memory
    contexts = job.contexts
    if job.client is not None:
        from mltcl import cluster
        n_lanes = cluster.task_slots(job.client)
    else:
        n_lanes = len(contexts)
    memory.check(pass_.plan([c.device for c in contexts]), [c.device for c in contexts],
                 host_copies=1 + MAX_AHEAD_PER_LANE * max(1, n_lanes) + in_flight(pass_) * max(1, n_lanes))
    st = RunState(pass_, job.resume)
    if job.resume is not None and [job.resume.header.get("spp_cap"), job.resume.header.get("tile")] != \
            [pass_.spp_cap, pass_.tile]:
        raise ckpt.CheckpointError(f"checkpoint {job.resume.path!r} has units of up to {job.resume.header.get('spp_cap')} "
                                   f"spp of {job.resume.header.get('tile')} pixels, this render "
                                   f"{pass_.spp_cap} spp of {pass_.tile} pixels (devices with less memory?)")
    npix = pass_.n_pixels
    total = None if settings.spp is None else int(settings.spp)
    schedule = Schedule(pass_.spp_cap, total, st.next_index, st.next_base, st.beyond, npix, pass_.tile)
    t0 = _time.perf_counter()
    result = RenderResult(image=None)
    results: "queue.Queue" = queue.Queue()
    inline = False
    if job.client is not None:      # Dask: a thread per task slot, each waiting on its task
        slots = n_lanes
        lanes: List[LaneStats] = []
        dispatch = _Dispatch(schedule, settings.time, t0, MAX_AHEAD_PER_LANE * slots)
        runner = cluster.lane_runner(job.client, pass_, job, lanes, LaneStats)
        threads = [threading.Thread(target=runner, args=(dispatch, results, i), daemon=True,
                                    name=f"mltcl-dask-{i}") for i in range(slots)]
    else:
        lanes = [LaneStats(lane_name(c.device)) for c in contexts]
        # a device that takes host calls from its context's thread only (Device.host_thread_only:
        # Oclgrind checking uninitialised values) runs its lanes here, one after the other,
        # before the merger (so with no bound on the units ahead of it)
        inline = any(getattr(c.device, "host_thread_only", False) for c in contexts)
        dispatch = _Dispatch(schedule, settings.time, t0,
                             1 << 62 if inline else MAX_AHEAD_PER_LANE * len(lanes))
        threads = [threading.Thread(target=_local_lane, args=(pass_, c, lane, dispatch, results),
                                    daemon=True, name=f"mltcl-{lane.name}") for c, lane in zip(contexts, lanes)]
    for t in threads:
        if inline:
            t.run()
        else:
            t.start()
    live = len(threads)
    pending: Dict[int, tuple] = {}
    errors: List[BaseException] = []
    last_ckpt = _time.perf_counter()
    every = float(job.checkpoint_every_s)

    def merge_ready(all_of_them=False):
        while pending and (st.next_index in pending or all_of_them):
            idx = st.next_index if st.next_index in pending else min(pending)
            unit, raw = pending.pop(idx)
            st.add(pass_, unit, raw)
        dispatch.merged_next = st.next_index

    def save():
        if job.checkpoint:
            ckpt.save_samples(job.checkpoint, job, pass_, st, _time.perf_counter() - t0, settings)

    def report():
        if progress is None:
            return
        el = _time.perf_counter() - t0
        fr = max(st.pixel_samples / (total * npix) if total else 0.0, el / settings.time if settings.time else 0.0)
        fr = min(1.0, fr)
        rate = st.pixel_samples / (el + st.seconds_before) if el > 0 else 0.0
        word = spp_word
        done = sum(ln.units for ln in lanes)
        if len(lanes) > 1 and done:     # each device's (or worker's) share of the units so far
            word += " (" + ", ".join(f"{ln.label} {100 * ln.units / done:.0f}%" for ln in lanes) + ")"
        progress(fr, rate, el * (1 - fr) / fr if fr > 0 else float("inf"), word)

    def handle(msg):
        nonlocal live
        kind, lane, unit, payload = msg
        if kind == "done":
            lane.units += 1
            lane.spp += unit.spp
            pending[unit.index] = (unit, payload)
            merge_ready()
            report()
        elif kind == "dead":
            lane.error = f"{type(payload).__name__}: {payload}"
            errors.append(payload)
            live -= 1
        else:
            live -= 1

    try:
        while live > 0:
            try:
                msg = results.get(timeout=0.1)
            except queue.Empty:
                msg = None
            with critical():            # a stop signal waits until the film and counts agree
                if msg is not None:
                    handle(msg)
                if job.checkpoint and _time.perf_counter() - last_ckpt >= every:
                    save()
                    last_ckpt = _time.perf_counter()
    except KeyboardInterrupt as e:
        result.interrupted = True
        result.stop_signal = getattr(e, "signal", None)
        dispatch.stop()
        try:          # the lanes finish the unit they run (a second Ctrl-C abandons them)
            while live > 0:
                try:
                    msg = results.get(timeout=0.1)
                except queue.Empty:
                    continue
                with critical():
                    handle(msg)
        except KeyboardInterrupt:
            pass
        if job.side:      # the Metropolis render it is part of stops (mltcl/render.py keeps what it can)
            raise
    merge_ready(all_of_them=True)
    if errors and st.pixel_samples == 0 and not result.interrupted:
        e = errors[0]
        if isinstance(e, MltclError):
            raise e
        raise DeviceError(f"{type(e).__name__}: {e}") from e
    if errors and (dispatch.retry or not dispatch.stopped):        # every lane died with work left
        e = errors[0]
        result.error = e if isinstance(e, MltclError) else DeviceError(f"error mid-render: {type(e).__name__}: {e}")
    el = _time.perf_counter() - t0
    save()
    result.image = pass_.image(st.film, st.n_samples)
    seconds = st.seconds_before + el
    result.stats = pass_.stats(st.n_samples, seconds)
    result.stats.update({
        "nonfinite_samples": st.nonfinite, "units": st.next_index + len(st.beyond),
        "samples_per_s": st.pixel_samples / seconds if seconds > 0 else 0.0,
        "device_share": [{"device": ln.name, "units": ln.units, "spp": ln.spp,
                          "seconds": round(ln.seconds, 3), **({"error": ln.error} if ln.error else {})}
                         for ln in lanes],
    })
    if job.resume is not None:
        result.stats["resumed_from_spp"] = job.resume.header["n_samples"]
    return result
