"""The Metropolis engine on several devices of one process: one bootstrap for all of them,
its index ranges handed to whichever device is free (each sample is a pure function of
its index), then the chains split into contiguous blocks, one per device, sized by each
device's share of the bootstrap (a faster device runs more chains). Each launch advances
every block at once, a thread per device.

A chain's random numbers depend on its global index (the kernel's chain_offset) and its
records are chain-major, so the blocks' records concatenated in chain order are the
one-device records, and the large-step sums are added over the chains in the same order:
the image, b and the counters equal the one-device render's bit for bit, however the
chains are split (tests/scale/test_devices.py). The state (PrimarySampleChains.state, stored
chain-major) is the concatenation of the blocks', so a checkpoint resumes on any number
of devices.

:class:`MultiEngine` wraps one device's engine (mltcl/integrators/chain_engine.py
ChainEngine, either plug-in): it has the interface of mltcl/integrators/primary_sample.py
PrimarySampleChains that pssmlt, mmlt and run_chains use, and that of mltcl/integrators/mlt.py
PathSpaceChains that mlt uses (the bootstrap checks split over the devices as the
primary-sample bootstrap is, the starts in blocks, a failed start replaced over all chains).
"""
from __future__ import annotations

import threading
import time as _time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, List, Optional

import numpy as np

from mltcl.errors import ParameterError
from mltcl.integrators.primary_sample import EngineStats, PrimarySampleChains, kept_starts, start_indices
from mltcl.integrators.path_space import PathSpaceViews

#: bootstrap ranges per device at least (how its speed is measured)
BOOT_RANGES_PER_DEVICE = 16

#: host arrays of the primary-sample engine's state with one value per chain
_HOST_PER_CHAIN = {"host_large_sum_chain": 1, "host_tags": 1, "host_boot_index": 1}


def per_chain(eng) -> dict:
    """State array -> values per chain, of engine eng's state (ChainEngine.state_buffers)."""
    out = {"buf_" + k: per for k, (_, per) in eng.state_buffers().items()}
    return dict(out, **{k: 1 for k in _HOST_PER_CHAIN if k[5:] in eng.STATE_HOST})


class MultiEngine(PathSpaceViews):
    """Chains of one target over several devices; ``make(ctx, n_chains, chain_offset)``
    builds one device's PrimarySampleChains (its program and target bound on that device)."""

    def __init__(self, contexts: list, make: Callable, n_chains: int, seed: int):
        if n_chains < len(contexts):
            raise ParameterError(f"chains ({n_chains}) must be at least the number of devices ({len(contexts)})")
        self.contexts, self.make = contexts, make
        self.n_chains, self.seed = int(n_chains), int(seed)
        self.pool = ThreadPoolExecutor(max_workers=len(contexts), thread_name_prefix="mltcl-mlt")
        # a one-chain engine per device runs its share of the bootstrap
        self.probes: List[PrimarySampleChains] = [make(c, 1, 0) for c in contexts]
        self.n_dims = getattr(self.probes[0], "n_dims", None)     # primary sample space
        self.engines: List[PrimarySampleChains] = []
        self.bootstrap_result = None
        self.boot_share = np.ones(len(contexts))
        self.large_sum = 0.0
        self.iteration = 0
        self.epoch = 0          # path space: restarts so far
        self.g = None
        self.stats = EngineStats()

    # ------------------------------------------------------------------ bootstrap
    def bootstrap(self, n: int):
        if n < self.n_chains:
            raise ParameterError(f"bootstrap samples ({n}) must be at least the number of chains ({self.n_chains})")
        t0 = _time.perf_counter()
        out = np.empty(n, np.float32)
        tags = np.empty(n, np.uint32)
        film, L = np.empty((n, 2), np.float32), np.empty((n, 3), np.float32)
        self._ranges(n, lambda e, base, m: e.bootstrap_range(base, m, out[base:base + m], tags[base:base + m],
                                                             film[base:base + m], L[base:base + m]))
        self.bootstrap_result = self.probes[0].set_bootstrap(out, tags, _time.perf_counter() - t0)
        self.bootstrap_result.film, self.bootstrap_result.L = film, L
        return self.bootstrap_result

    def _ranges(self, n: int, fn) -> None:
        """fn(probe, base, m) for index ranges [base, base + m) covering [0, n), each on
        whichever device is free; the devices' speeds set boot_share."""
        batch = max(1024, min(1 << 18, n // (BOOT_RANGES_PER_DEVICE * len(self.contexts))))
        ranges = [(b, min(batch, n - b)) for b in range(0, n, batch)]
        lock = threading.Lock()
        done = np.zeros(len(self.contexts))
        busy = np.zeros(len(self.contexts))

        def worker(i):
            while True:
                with lock:
                    if not ranges:
                        return
                    base, m = ranges.pop(0)
                t = _time.perf_counter()
                fn(self.probes[i], base, m)
                busy[i] += _time.perf_counter() - t
                done[i] += m

        list(self.pool.map(worker, range(len(self.contexts))))
        # each device's speed in samples/s (one that got no range: the mean of the others)
        speed = np.where(busy > 0, done / np.maximum(busy, 1e-9), np.nan)
        speed = np.where(np.isfinite(speed), speed, np.nanmean(speed))
        self.boot_share = speed / speed.sum()

    def _blocks(self) -> List[tuple]:
        """(offset, count) per device: proportional to its bootstrap share, at least 1."""
        k = len(self.contexts)
        want = np.maximum(1, np.floor(self.boot_share * self.n_chains).astype(int))
        want[np.argmax(want)] += self.n_chains - int(want.sum())
        offs = np.concatenate([[0], np.cumsum(want)[:-1]])
        return [(int(offs[i]), int(want[i])) for i in range(k)]

    def _build(self, blocks) -> None:
        self.blocks = blocks
        self.engines = [self.make(c, n, off) for c, (off, n) in zip(self.contexts, blocks)]
        for e in self.engines:
            e.bootstrap_result = self.bootstrap_result
            if self.norm_b > 0:
                e.b = self.norm_b
            if self.g is not None:
                e.set_importance(self.g)

    def _split(self, a: np.ndarray) -> list:
        """A per-chain array in the engines' blocks."""
        return [a[off:off + n] for off, n in self.blocks]

    def _each(self, fn):
        return list(self.pool.map(fn, range(len(self.engines))))

    def init_chains(self, indices: Optional[np.ndarray] = None) -> np.ndarray:
        indices = start_indices(self.bootstrap_result, self.n_chains, self.seed, indices)
        self._build(self._blocks())
        self._each(lambda i: self.engines[i].init_chains(indices[self.blocks[i][0]:sum(self.blocks[i])]))
        self.boot_index = indices
        return indices

    def restart_chains(self, indices: np.ndarray) -> None:
        """Start every device's block of chains afresh from its part of ``indices``."""
        indices = np.ascontiguousarray(indices, np.uint32)
        self._each(lambda i: self.engines[i].restart_chains(indices[self.blocks[i][0]:sum(self.blocks[i])]))
        self.boot_index = kept_starts(self.boot_index, indices)

    # ------------------------------------------------------------------ path space
    def check(self, key_boot: int, index_base: int, n: int) -> np.ndarray:
        """PathSpaceChains.check over the devices (each row a pure function of its index)."""
        parts = {}
        self._ranges(n, lambda e, base, m: parts.__setitem__(base, e.check(key_boot, index_base + base, m)))
        return np.concatenate([parts[b] for b in sorted(parts)] or [self.probes[0].check(key_boot, index_base, 0)])

    def start(self, key_boot: int, boot_index: np.ndarray) -> None:
        """PathSpaceChains.start, each device its block (built at the first start)."""
        if not self.engines:
            self._build(self._blocks())
        idx = self._split(np.ascontiguousarray(boot_index, np.uint32))
        self._each(lambda i: self.engines[i].start(key_boot, idx[i]))

    def path_lengths(self) -> np.ndarray:
        return np.concatenate([e.path_lengths() for e in self.engines])

    def film_log_I(self) -> np.ndarray:
        return np.concatenate([e.film_log_I() for e in self.engines])

    def length_weights(self) -> np.ndarray:
        return np.concatenate([e.length_weights() for e in self.engines])

    def has_chains(self) -> bool:
        return bool(self.engines)

    def set_importance(self, g) -> None:
        for e in self.probes + self.engines:
            e.set_importance(g)
        self.g = self.probes[0].g

    # ------------------------------------------------------------------ per-chain views
    @property
    def tags(self) -> np.ndarray:
        return np.concatenate([e.tags for e in self.engines])

    @property
    def large_sum_chain(self) -> np.ndarray:
        return np.concatenate([e.large_sum_chain for e in self.engines])

    def set_norm(self, b, scale) -> None:
        b = np.broadcast_to(b, self.n_chains)
        scale = np.broadcast_to(scale, self.n_chains)
        for e, (off, n) in zip(self.engines, self.blocks):
            e.set_norm(b[off:off + n], scale[off:off + n])

    def chain_counters(self) -> np.ndarray:
        return np.concatenate([e.chain_counters() for e in self.engines])

    def chain_u(self) -> np.ndarray:
        return np.concatenate([e.chain_u() for e in self.engines])

    def device_share(self) -> list:
        from mltcl.integrators.units import lane_name
        return [{"device": lane_name(c.device), "chains": n, "bootstrap_share": round(float(s), 4)}
                for c, (_, n), s in zip(self.contexts, self.blocks, self.boot_share)]

    # ------------------------------------------------------------------ chains
    def run(self, n_iter: int, p_large: float, use_mis: bool = False) -> np.ndarray:
        t0 = _time.perf_counter()
        recs = self._each(lambda i: self.engines[i].run(n_iter, p_large, use_mis))
        if hasattr(self.engines[0], "last_large_I"):
            large = np.concatenate([e.last_large_I for e in self.engines])
            self.large_sum += float(large.astype(np.float64).sum())     # over all chains, as one device does
        self.iteration += n_iter
        self.stats.mutations += self.n_chains * n_iter
        self.stats.seconds += _time.perf_counter() - t0
        return np.concatenate(recs)

    # the same bookkeeping as one engine's (they read bootstrap_result, stats, large_sum, chain_counters)
    refined_b = PrimarySampleChains.refined_b
    counters = PrimarySampleChains.counters

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        """The engines' states joined in chain order (one engine's format)."""
        parts = self._each(lambda i: self.engines[i].state())
        out = dict(parts[0])
        for k in per_chain(self.engines[0]):
            out[k] = np.concatenate([p[k] for p in parts])
        for name in self.engines[0].STATE_HOST:
            if "host_" + name not in _HOST_PER_CHAIN:
                out["host_" + name] = np.asarray(getattr(self, name))
        if "stats_counts" in out:
            out["stats_counts"] = sum(p["stats_counts"] for p in parts)
        out["stats_scalars"] = np.array([self.stats.mutations, self.stats.seconds])
        out["layout"] = np.array([self.n_chains, *self.probes[0].layout()[1:]], np.int64)
        return out

    def load_state(self, st) -> None:
        layout = [int(v) for v in st["layout"]]
        if layout[0] != self.n_chains or layout[1:] != self.probes[0].layout()[1:]:
            raise ParameterError(f"chain state of layout {tuple(layout)} does not fit {self.n_chains} chains "
                                 "of this render")
        # blocks of equal size
        k = len(self.contexts)
        self.boot_share = np.full(k, 1.0 / k)
        self._build(self._blocks())
        keys = per_chain(self.engines[0])
        for e, (off, n) in zip(self.engines, self.blocks):
            part = dict(st)
            for key, per in keys.items():
                if st[key].size:
                    part[key] = st[key][off * per:(off + n) * per]
            if "host_large_sum" in part:
                part["host_large_sum"] = np.asarray(0.0)
            if "stats_counts" in part:
                part["stats_counts"] = np.zeros_like(st["stats_counts"])
            part["stats_scalars"] = np.array([0, 0.0])
            part["layout"] = np.array([n, *layout[1:]], np.int64)
            e.load_state(part)
        self.iteration = int(st["host_iteration"])
        self.stats.mutations, self.stats.seconds = int(st["stats_scalars"][0]), float(st["stats_scalars"][1])
        if "host_b" in st:                        # path space
            self.norm_b, self.epoch = float(st["host_b"]), int(st["host_epoch"])
            return
        self.bootstrap_result = self.engines[0].bootstrap_result
        for e in self.engines:
            e.bootstrap_result = self.bootstrap_result
        self.large_sum = float(st["host_large_sum"])
        self.boot_index = np.array(st["host_boot_index"], np.uint32)
        self.stats.counts = np.array(st["stats_counts"], np.int64)
