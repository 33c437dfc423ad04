"""Rendering on a Dask cluster (the optional extra ``mltcl[cluster]``: the ``distributed``
package). The work units of path and bdpt (mltcl/integrators/units.py) become Dask tasks
(the Metropolis integrators' bootstrap and chains too: mltcl/cluster_mlt.py): each worker loads the scene once (sent to it once), compiles it for its own default
OpenCL device (``MLTCL_DEVICE`` in the worker's environment), and returns the raw results
of the units it is given; this process merges them in unit-index order, so the image is
the one this process would render on a device of the same kind. Dask reruns the task of a
worker that dies on another one: nothing is lost, and since the merge is keyed by unit
index nothing is counted twice.

    mltcl render scene.xml --cluster tcp://scheduler:8786 -o out.exr
    mltcl render scene.xml --cluster local:2 -o out.exr      # a LocalCluster of 2 processes
    mltcl.render(scene, client=dask.distributed.Client(...))
"""
from __future__ import annotations

import inspect
import os
import threading
import time as _time
from typing import Any, Callable, Dict, List

from mltcl.device import select_device
from mltcl.errors import DeviceError, MltclError, ParameterError
from mltcl.render_context import RenderContext

#: submissions of a task from here after Dask gave up on it (Dask reruns a task whose
#: worker died by itself, up to its distributed.scheduler.allowed-failures)
RETRIES = 2
#: tasks in flight per worker thread (one runs, one waits: the worker is never idle)
TASKS_PER_THREAD = 2

worker_lock = threading.Lock()       # one task at a time on a worker's device
worker_cache: Dict[str, tuple] = {}      # scene hash -> (RenderContext, {pass key: state})


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ParameterError("rendering on a cluster needs the distributed package: "
                             "pip install 'mltcl[cluster]'") from None
    return distributed


def connect(address: str):
    """A Client for ``address``: a scheduler (``tcp://HOST:PORT``) or ``local:N`` (a
    LocalCluster of N single-threaded worker processes on this machine)."""
    distributed = _distributed()
    address = str(address).strip()
    if address.startswith("local:"):
        try:
            n = int(address[6:])
        except ValueError:
            n = 0
        if n < 1:
            raise ParameterError(f"--cluster local:N needs a positive number of workers, got {address!r}")
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=":0")
        return distributed.Client(cluster)
    try:
        return distributed.Client(address, timeout=30)
    except (OSError, TimeoutError) as e:
        raise DeviceError(f"cannot reach the Dask scheduler {address!r}: {e}") from None


def close(client) -> None:
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def _workers(client) -> Dict[str, Any]:
    info = client.scheduler_info(n_workers=-1) if _accepts_n_workers(client) else client.scheduler_info()
    return info.get("workers", {})


def task_slots(client) -> int:
    """Tasks to keep in flight: TASKS_PER_THREAD per worker thread (at least 1)."""
    threads = sum(int(w.get("nthreads", 1)) for w in _workers(client).values())
    if threads < 1:
        client.wait_for_workers(1, timeout=60)
        return task_slots(client)
    return TASKS_PER_THREAD * threads


def worker_threads(client) -> List[str]:
    """The address of every worker thread now (a worker of n threads n times), in a fixed
    order: task i of a set given ``workers=[slots[i % len(slots)]]`` spreads the set over the
    cluster, where the scheduler alone may put all of it on the worker it saw first."""
    return [a for a, w in sorted(_workers(client).items()) for _ in range(max(1, int(w.get("nthreads", 1))))]


def _accepts_n_workers(client) -> bool:
    try:
        return "n_workers" in inspect.signature(client.scheduler_info).parameters
    except (TypeError, ValueError):
        return False


class Shared:
    """An object scattered to every worker, and scattered again when the cluster has lost
    it: Dask's memory manager keeps as few replicas as its tasks need, so a worker that dies
    can take the only one with it (its tasks then fail with "lost dependencies")."""

    def __init__(self, client, obj):
        self.client, self.obj = client, obj
        self._lock = threading.Lock()
        self._fut = self._scatter()

    def _scatter(self):
        return self.client.scatter(self.obj, broadcast=True, hash=False)

    def future(self):
        with self._lock:
            return self._fut

    def renew(self, used):
        """The future to resubmit with after a task given ``used`` failed: scattered anew
        if ``used`` is still the current one (once however many tasks failed with it)."""
        with self._lock:
            if self._fut is used:
                self._fut = self._scatter()
            return self._fut


def worker_context(scene, scene_hash: str, hide_emitters):
    """On a worker (its lock held): (RenderContext, a dict kept with it) of the scene,
    compiled for the worker's device once per worker process (the last scene only)."""
    entry = worker_cache.get(scene_hash)
    if entry is None:
        worker_cache.clear()
        ctx = RenderContext(scene, select_device(os.environ.get("MLTCL_DEVICE") or None),
                            hide_emitters=hide_emitters)
        entry = worker_cache[scene_hash] = (ctx, {})
    return entry


def worker_address() -> str:
    from distributed import get_worker
    return get_worker().address


def run_unit_task(scene, scene_hash: str, pass_, unit) -> dict:
    """On a worker: the raw result of ``unit`` (the scene compiled and the pass prepared
    once per worker process and kept)."""
    with worker_lock:             # one unit at a time on the worker's device
        ctx, states = worker_context(scene, scene_hash, pass_.settings.hide_emitters)
        key = repr(sorted(pass_.__getstate__()["settings"].items())) + pass_.name
        if key not in states:
            states[key] = pass_.prepare(ctx)
        t0 = _time.perf_counter()
        raw = pass_.run_unit(states[key], unit)
        raw["seconds"] = _time.perf_counter() - t0
    raw["worker"] = worker_address()
    return raw


def lane_runner(client, pass_, job, lanes: List, new_lane: Callable):
    """The body of one task slot's thread in run_units: take a unit, run it as a task, hand
    its result to the merger (as the lane of the worker that ran it: ``lanes`` gets one per
    worker, made by ``new_lane(name, label=...)``, run_units' LaneStats)."""
    scene_s, pass_s = Shared(client, job.scene), Shared(client, pass_)
    by_worker: Dict[str, Any] = {}
    lock = threading.Lock()

    def lane_of(worker: str):
        with lock:
            if worker not in by_worker:
                by_worker[worker] = new_lane(f"dask worker {worker}", label=worker.rsplit("/", 1)[-1])
                lanes.append(by_worker[worker])
            return by_worker[worker]

    threads = worker_threads(client)

    def run(dispatch, results, slot: int = 0):
        # the slot's first tries go to a worker thread of its own (as ClusterEngine's blocks)
        where = dict(workers=[threads[slot % len(threads)]], allow_other_workers=True) if threads else {}
        while True:
            unit = dispatch.take()
            if unit is None:
                break
            scene_f, pass_f = scene_s.future(), pass_s.future()
            for attempt in range(RETRIES + 1):
                fut = client.submit(run_unit_task, scene_f, job.scene_hash, pass_f, unit, pure=False,
                                    key=f"mltcl-unit-{job.scene_hash[:12]}-{unit.index}-{id(dispatch)}-{attempt}",
                                    **(where if attempt == 0 else {}))
                try:
                    raw = fut.result()
                    break
                except MltclError as e:
                    err = e
                except BaseException as e:  # noqa: B902 - a unit Dask could not finish anywhere
                    err = DeviceError(f"cluster task failed {attempt + 1} times: {type(e).__name__}: {e}")
                    if attempt < RETRIES:
                        scene_f, pass_f = scene_s.renew(scene_f), pass_s.renew(pass_f)
                        continue
                dispatch.give_back(unit)
                results.put(("dead", lane_of("(cluster)"), unit, err))
                return
            lane = lane_of(raw.pop("worker"))
            lane.seconds += raw.pop("seconds")
            results.put(("done", lane, unit, raw))
        results.put(("exit", None, None, None))

    return run
