"""The Metropolis engine on a Dask cluster (pssmlt, mmlt, mlt with ``--cluster`` /
``client=``): :class:`ClusterEngine` wraps one worker's engine (mltcl/integrators/
chain_engine.py ChainEngine, either plug-in); it has the interface of
mltcl/integrators/primary_sample.py PrimarySampleChains that pssmlt, mmlt, run_chains and the checkpoints
use, and that of mltcl/integrators/path_space.py PathSpaceChains that mlt uses, and runs its
work as Dask tasks.

- The bootstrap: index ranges, each a task (a bootstrap sample is a pure function of its
  index, PrimarySampleChains.bootstrap_range, PathSpaceChains.check), merged here in index order.
- The chains: contiguous blocks of chains (as many as the cluster has task slots, sizes
  differing by at most one), advanced by rounds. A round is one task per block, whose
  inputs are the block's chain state (every ChainEngine.state_buffers array, chain-major),
  the iteration and the launch size, and whose result is the block's splat records, its
  large-step I and its new state: a pure function of (scene, seed, block, round), since a
  chain's random numbers depend on its global index (the kernel's chain_offset) and
  iteration alone. This process keeps every block's state, merges a round when all its
  blocks are back (records concatenated in chain order, as mltcl/integrators/mlt_multi.py
  does, so the film, b and the counters equal the one-process render's bit for bit), then
  starts the next round (mmlt changes the chains' normalisation between rounds).

A worker that dies mid-task has its task rerun by Dask on another worker, from the inputs
the scheduler holds; a task that still fails is resubmitted from here (cluster.RETRIES
times, with the scene scattered again if it went with the worker: cluster.Shared). A
result is merged once per (block, round), so nothing is counted twice or lost. The chain
state held here is also what a checkpoint writes (ChainCheckpoints: PrimarySampleChains.state's
format), so a cluster render resumes on one process or on a cluster, and back.

Each worker builds one engine per block size (its chain_offset set per task) from the
render's ``make`` (a picklable ``make(ctx, n_chains, chain_offset)``), on the scene
compiled once per worker (mltcl/cluster.py worker_context).
"""
from __future__ import annotations

import time as _time
import uuid
from typing import Dict, List, Optional

import numpy as np

from mltcl import cluster
from mltcl.errors import DeviceError, MltclError, ParameterError
from mltcl.integrators.chain_engine import NCOUNT, RNG_BOOTSTRAP, u32_key
from mltcl.integrators.primary_sample import (Bootstrap, EngineStats, PrimarySampleChains, kept_starts, restore_host_state,
                                          start_indices)
from mltcl.integrators.path_space import PathSpaceViews, restore_path_host

#: bootstrap ranges per task slot at least (so that every worker gets several)
BOOT_RANGES_PER_SLOT = 4



# ----------------------------------------------------------------------------- on a worker
def _worker_engine(scene, scene_hash: str, hide_emitters, make, token: str, n: int):
    """The worker's engine of n chains for this render (built once; the lock is held)."""
    ctx, store = cluster.worker_context(scene, scene_hash, hide_emitters)
    cache = store.setdefault("mlt", {})
    if cache.get("token") != token:            # another render: its engines go
        cache.clear()
        cache["token"] = token
    if n not in cache:
        eng = make(ctx, n, 0)
        if isinstance(eng, PrimarySampleChains):
            eng.bootstrap_result = Bootstrap(0, np.zeros(0, np.float32), 1.0, 0.0, 0.0, eng.key_boot)
        cache[n] = eng
    return cache[n]


def _buffers(eng) -> Dict[str, np.ndarray]:
    return eng.read_buffers()


def _load(eng, bufs, iteration: int) -> None:
    """Put a block's state into the engine (its host values empty)."""
    eng.write_buffers(bufs)
    eng.iteration = int(iteration)
    if isinstance(eng, PrimarySampleChains):
        eng.tags = np.array(bufs["buf_tag_buf"], np.uint32)


def bootstrap_task(scene, scene_hash, hide_emitters, make, token, base: int, m: int) -> dict:
    """Bootstrap samples [base, base + m)."""
    with cluster.worker_lock:
        eng = _worker_engine(scene, scene_hash, hide_emitters, make, token, 1)
        t0 = _time.perf_counter()
        I, tag = np.empty(m, np.float32), np.empty(m, np.uint32)
        film, L = np.empty((m, 2), np.float32), np.empty((m, 3), np.float32)
        eng.bootstrap_range(base, m, I, tag, film, L)
        seconds = _time.perf_counter() - t0
    return {"I": I, "tag": tag, "film": film, "L": L, "seconds": seconds, "worker": cluster.worker_address()}


def check_task(scene, scene_hash, hide_emitters, make, token, key_boot: int, base: int, m: int) -> dict:
    """Path space: the bootstrap samples' rows [base, base + m) (PathSpaceChains.check)."""
    with cluster.worker_lock:
        eng = _worker_engine(scene, scene_hash, hide_emitters, make, token, 1)
        t0 = _time.perf_counter()
        rows = eng.check(key_boot, base, m)
        seconds = _time.perf_counter() - t0
    return {"rows": rows, "seconds": seconds, "worker": cluster.worker_address()}


def start_task(scene, scene_hash, hide_emitters, make, token, offset: int, n: int, key_boot: int, indices,
               bufs=None, iteration: int = 0) -> dict:
    """Path space: a block's n chains started from bootstrap samples ``indices``
    (PathSpaceChains.start), from state ``bufs`` (a restart: counters kept) or a new one."""
    with cluster.worker_lock:
        eng = _worker_engine(scene, scene_hash, hide_emitters, make, token, n)
        eng.chain_offset = offset
        t0 = _time.perf_counter()
        if bufs is None:
            bufs = {"buf_" + k: np.zeros(n * per, dt) for k, (dt, per) in eng.state_buffers().items()}
        _load(eng, bufs, iteration)
        eng.start(key_boot, np.asarray(indices, np.uint32))
        out = {"bufs": _buffers(eng), "layout": eng.layout(), "seconds": _time.perf_counter() - t0}
    out["worker"] = cluster.worker_address()
    return out


def init_task(scene, scene_hash, hide_emitters, make, token, offset: int, indices, b: float, bufs=None,
              iteration: int = 0) -> dict:
    """A block's chains started from candidates or bootstrap samples ``indices``, normalised
    by b; with ``bufs`` (a restart), from that state first: a chain whose index is NULL_INDEX
    keeps it, and the counters are kept."""
    with cluster.worker_lock:
        eng = _worker_engine(scene, scene_hash, hide_emitters, make, token, len(indices))
        eng.chain_offset = offset
        t0 = _time.perf_counter()
        if bufs is not None:
            _load(eng, bufs, iteration)
        eng.bootstrap_result = Bootstrap(0, np.zeros(0, np.float32), float(b), 0.0, 0.0, eng.key_boot)
        eng.init_chains(np.asarray(indices, np.uint32))
        out = {"bufs": _buffers(eng), "seconds": _time.perf_counter() - t0}
    out["worker"] = cluster.worker_address()
    return out


def round_task(scene, scene_hash, hide_emitters, make, token, offset: int, bufs, iteration: int,
               n_iter: int, p_large: float, use_mis: bool) -> dict:
    """One round of a block: n_iter iterations of its chains from state ``bufs``."""
    with cluster.worker_lock:
        eng = _worker_engine(scene, scene_hash, hide_emitters, make, token, len(bufs["buf_norm_buf"]) // 2)
        eng.chain_offset = offset
        t0 = _time.perf_counter()
        _load(eng, bufs, iteration)
        rec = eng.run(n_iter, p_large, use_mis)
        large = eng.last_large_I.copy() if isinstance(eng, PrimarySampleChains) else None
        out = {"rec": rec, "large": large, "bufs": _buffers(eng), "seconds": _time.perf_counter() - t0}
    out["worker"] = cluster.worker_address()
    return out


# ----------------------------------------------------------------------------- here
class ClusterEngine(PathSpaceViews):
    """Chains of one target on a Dask cluster (see the module docstring)."""

    def __init__(self, job, make, n_chains: int, seed: int, n_dims: Optional[int] = None):
        """n_dims: the primary-sample plug-in's dimensions; None: path space."""
        self.client = job.client
        slots = cluster.task_slots(self.client)
        self.n_chains, self.seed = int(n_chains), int(seed)
        self.n_dims = None if n_dims is None else int(n_dims)
        if self.n_dims is not None and self.n_dims * self.n_chains >= 1 << 32:
            raise ParameterError(f"{n_chains} chains x {n_dims} PSS dimensions exceed 32-bit indexing; use fewer chains")
        self.slots = slots
        edges = np.linspace(0, self.n_chains, min(self.n_chains, slots) + 1).astype(np.int64)
        self.blocks = [(int(a), int(b - a)) for a, b in zip(edges[:-1], edges[1:])]
        self.key_boot = u32_key(self.seed, RNG_BOOTSTRAP)
        self.token = uuid.uuid4().hex[:16]
        self.scene = cluster.Shared(self.client, job.scene)
        self.args = (job.scene_hash, job.header.get("settings", {}).get("hide_emitters"), make, self.token)
        self.bufs: List[Dict[str, np.ndarray]] = []
        self.bootstrap_result = None
        self.boot_index = None
        self.large_sum = 0.0
        self.large_sum_chain = np.zeros(self.n_chains, np.float64)
        self.iteration = 0
        self.stats = EngineStats()
        self.rounds = 0
        self.share: Dict[str, dict] = {}      # worker address -> its tasks and seconds
        self.threads: List[str] = []          # cluster.worker_threads at the last task set
        self.epoch = 0                        # path space: restarts so far
        self.path_layout = None               # path space: PathSpaceChains.layout of a block

    # the same bookkeeping as one engine's
    set_bootstrap = PrimarySampleChains.set_bootstrap
    refined_b = PrimarySampleChains.refined_b
    counters = PrimarySampleChains.counters
    check_layout = PrimarySampleChains.check_layout

    def _tasks(self, fn, kind: str, calls: list) -> list:
        """Run ``fn(scene, *self.args, *call)`` for every call as tasks; their results in order."""
        scene_f = self.scene.future()
        self.threads = cluster.worker_threads(self.client)
        futs = [self._submit(fn, kind, i, 0, c, scene_f) for i, c in enumerate(calls)]
        out = []
        for i, (fut, c) in enumerate(zip(futs, calls)):
            used = scene_f
            for attempt in range(1, cluster.RETRIES + 2):
                try:
                    r = fut.result()
                    break
                except MltclError:
                    raise
                except Exception as e:  # noqa: B902 - Dask could not finish it (its workers died)
                    if attempt > cluster.RETRIES:
                        raise DeviceError(f"cluster task failed {attempt} times: {type(e).__name__}: {e}") from None
                    used = self.scene.renew(used)      # the scene may have gone with the worker
                    fut = self._submit(fn, kind, i, attempt, c, used)
            w = self.share.setdefault(r.pop("worker"), {"tasks": 0, "bootstrap_ranges": 0, "seconds": 0.0})
            w["tasks"] += 1
            w["bootstrap_ranges"] += kind in ("boot", "check")
            w["seconds"] += r.pop("seconds")
            out.append(r)
        return out

    def _submit(self, fn, kind: str, i: int, attempt: int, call, scene_f):
        import warnings
        with warnings.catch_warnings():        # a block's state is part of its task (so Dask can rerun it)
            warnings.filterwarnings("ignore", message=".*[Ll]arge.*")
            # the first try on a worker of its own (block i on thread i of the cluster); a retry,
            # or a task whose worker has gone, wherever the scheduler can run it
            where = dict(workers=[self.threads[i % len(self.threads)]], allow_other_workers=True) \
                if attempt == 0 and self.threads else {}
            return self.client.submit(fn, scene_f, *self.args, *call, pure=False,
                                      key=f"mltcl-mlt-{self.token}-{kind}{self.rounds}-{i}-{attempt}", **where)

    # ------------------------------------------------------------------ bootstrap
    def bootstrap(self, n: int):
        if n < self.n_chains:
            raise ParameterError(f"bootstrap samples ({n}) must be at least the number of chains ({self.n_chains})")
        t0 = _time.perf_counter()
        batch = max(1024, min(1 << 18, n // (BOOT_RANGES_PER_SLOT * self.slots)))
        ranges = [(b, min(batch, n - b)) for b in range(0, n, batch)]
        parts = self._tasks(bootstrap_task, "boot", ranges)
        bs = self.set_bootstrap(np.concatenate([p["I"] for p in parts]), np.concatenate([p["tag"] for p in parts]),
                                _time.perf_counter() - t0)
        bs.film, bs.L = np.concatenate([p["film"] for p in parts]), np.concatenate([p["L"] for p in parts])
        return bs

    def init_chains(self, indices=None) -> np.ndarray:
        indices = start_indices(self.bootstrap_result, self.n_chains, self.seed, indices)
        b = self.bootstrap_result.b
        parts = self._tasks(init_task, "init", [(off, indices[off:off + n], b) for off, n in self.blocks])
        self.bufs = [p["bufs"] for p in parts]
        self.boot_index = indices
        return indices

    def restart_chains(self, indices: np.ndarray) -> None:
        """Start the chains afresh from ``indices`` (NULL_INDEX: keep the chain), keeping their
        counters."""
        b = self.bootstrap_result.b
        parts = self._tasks(init_task, "restart", [(off, indices[off:off + n], b, bufs, self.iteration)
                                                   for (off, n), bufs in zip(self.blocks, self.bufs)])
        self.bufs = [p["bufs"] for p in parts]
        self.rounds += 1
        self.boot_index = kept_starts(self.boot_index, indices)

    # ------------------------------------------------------------------ path space
    def check(self, key_boot: int, index_base: int, n: int) -> np.ndarray:
        """PathSpaceChains.check as tasks over index ranges."""
        batch = max(1024, min(1 << 18, n // (BOOT_RANGES_PER_SLOT * self.slots)))
        calls = [(key_boot, index_base + b, min(batch, n - b)) for b in range(0, n, batch)]
        return np.concatenate([p["rows"] for p in self._tasks(check_task, "check", calls)])

    def start(self, key_boot: int, boot_index: np.ndarray) -> None:
        """PathSpaceChains.start, a task per block (from its state, if it has one)."""
        idx = np.ascontiguousarray(boot_index, np.uint32)
        calls = [(off, n, key_boot, idx[off:off + n], self.bufs[i] if self.bufs else None, self.iteration)
                 for i, (off, n) in enumerate(self.blocks)]
        parts = self._tasks(start_task, "start", calls)
        self.bufs = [p["bufs"] for p in parts]
        self.path_layout = parts[0]["layout"]
        self.rounds += 1
        if self.norm_b > 0:
            self.set_norm(self.norm_b, 1.0)

    def path_lengths(self) -> np.ndarray:
        return self._cat("buf_chain_n")

    def film_log_I(self) -> np.ndarray:
        return np.column_stack([self._cat("buf_chain_film").reshape(-1, 2), self._cat("buf_chain_log_I")]
                               ).astype(np.float64)

    def length_weights(self) -> np.ndarray:
        return self._cat("buf_len_weight").reshape(self.n_chains, -1).astype(np.float64)

    def has_chains(self) -> bool:
        return bool(self.bufs)

    # ------------------------------------------------------------------ per-chain views
    def _cat(self, key: str) -> np.ndarray:
        return np.concatenate([b[key] for b in self.bufs])

    @property
    def tags(self) -> np.ndarray:
        return self._cat("buf_tag_buf")

    def set_norm(self, b, scale) -> None:
        norm = np.stack([np.broadcast_to(b, self.n_chains), np.broadcast_to(scale, self.n_chains)], 1)
        if not (np.isfinite(norm).all() and (norm[:, 0] > 0).all()):
            raise ValueError("chain normalisation needs finite b > 0")
        norm = norm.astype(np.float32)
        for bufs, (off, n) in zip(self.bufs, self.blocks):
            bufs["buf_norm_buf"] = np.ascontiguousarray(norm[off:off + n].reshape(-1))

    def chain_counters(self) -> np.ndarray:
        return self._cat("buf_cnt_buf").reshape(self.n_chains, NCOUNT).astype(np.int64)

    def chain_u(self) -> np.ndarray:
        return self._cat("buf_u_buf").reshape(self.n_chains, self.n_dims).copy()

    def device_share(self) -> list:
        return [{"device": f"dask worker {w}", "units": s["tasks"], "bootstrap_ranges": s["bootstrap_ranges"],
                 "seconds": round(s["seconds"], 3)} for w, s in sorted(self.share.items())]

    # ------------------------------------------------------------------ chains
    def run(self, n_iter: int, p_large: float, use_mis: bool = False) -> np.ndarray:
        t0 = _time.perf_counter()
        calls = [(off, bufs, self.iteration, int(n_iter), float(p_large), bool(use_mis))
                 for (off, _), bufs in zip(self.blocks, self.bufs)]
        parts = self._tasks(round_task, "round", calls)
        self.rounds += 1
        self.bufs = [p["bufs"] for p in parts]
        if parts[0]["large"] is not None:
            large = np.concatenate([p["large"] for p in parts])
            self.last_large_I = large
            self.large_sum_chain += large
            self.large_sum += float(large.astype(np.float64).sum())      # over all chains, as one device does
        self.iteration += n_iter
        self.stats.mutations += self.n_chains * n_iter
        self.stats.seconds += _time.perf_counter() - t0
        return np.concatenate([p["rec"] for p in parts])

    # ------------------------------------------------------------------ state (PrimarySampleChains.state's format)
    def state(self) -> dict:
        out = {k: self._cat(k) for k in self.bufs[0]}
        if self.n_dims is None:                  # path space (PathSpaceChains.state's format)
            out.update(host_iteration=np.asarray(self.iteration), host_b=np.asarray(self.norm_b),
                       host_epoch=np.asarray(self.epoch),
                       stats_scalars=np.array([self.stats.mutations, self.stats.seconds]),
                       layout=np.array([self.n_chains, *self.path_layout[1:]], np.int64))
            return out
        bs = self.bootstrap_result
        self.counters()
        out.update(host_large_sum=np.asarray(self.large_sum), host_large_sum_chain=self.large_sum_chain.copy(),
                   host_tags=self.tags, host_iteration=np.asarray(self.iteration),
                   host_boot_index=np.zeros(0, np.uint32) if self.boot_index is None else np.asarray(self.boot_index),
                   boot_I=bs.I, boot_tag=bs.tag if bs.tag is not None else np.zeros(0, np.uint32),
                   boot_scalars=np.array([bs.n, bs.b, bs.b_se, bs.seconds, bs.key], np.float64),
                   stats_counts=self.stats.counts, stats_scalars=np.array([self.stats.mutations, self.stats.seconds]),
                   layout=np.array([self.n_chains, self.n_dims, self.seed], np.int64))
        return out

    def load_state(self, st) -> None:
        if self.n_dims is None:
            layout = [int(v) for v in st["layout"]]
            if layout[0] != self.n_chains or layout[2] != self.seed:
                raise ParameterError(f"path chains of (chains, vertices, seed) = {tuple(layout)} do not fit "
                                     f"{self.n_chains} chains of seed {self.seed}")
            self.path_layout = layout
        else:
            self.check_layout(st)
        keys = [k for k in st if k.startswith("buf_")]
        self.bufs = [{k: np.ascontiguousarray(st[k][off * (st[k].size // self.n_chains):
                                                    (off + n) * (st[k].size // self.n_chains)]) for k in keys}
                     for off, n in self.blocks]
        if self.n_dims is None:
            restore_path_host(self, st)
        else:
            restore_host_state(self, st)
