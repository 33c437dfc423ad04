"""The host side of the Metropolis engine (kernels/mlt/engine.h), whatever its plug-in: the
chains of one device, their state in device buffers declared by the plug-in, the engine's
counter table and per-chain normalisation, and the run launches.

A plug-in's engine (mltcl/integrators/primary_sample.py PrimarySampleChains: primary sample space;
mltcl/integrators/mlt.py PathSpaceChains: path space) subclasses :class:`ChainEngine` and
declares

- :meth:`ChainEngine.state_buffers`: device buffer attribute -> (dtype, values per chain),
  every buffer that carries state from launch to launch, stored chain-major in
  :meth:`state` whatever the device's layout; mltcl/integrators/mlt_multi.py and
  mltcl/cluster_mlt.py split and join the chains' state by it;
- ``STATE_HOST``: host values carried between launches;
- ``RUN``: the run kernel's signature and :meth:`run_args`, its plug-in's arguments.

The engine's own buffers are ``cnt_buf`` (kind x MLT_COUNT_* per chain) and ``norm_buf``
((b, scale) per chain: :meth:`set_norm`).
"""
from __future__ import annotations

import time as _time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import numpy as np
import pyopencl as cl

from mltcl.device.constants import MLT_COUNTERS, RNG_PURPOSE, SPLAT
from mltcl.errors import ParameterError

NCOUNT = MLT_COUNTERS["ncount"]     # MLT_NCOUNT counters per chain: kind x MLT_COUNT_*

RNG_BOOTSTRAP = RNG_PURPOSE["bootstrap"]
RNG_CHAIN = RNG_PURPOSE["chain"]


def u32_key(seed: int, purpose: int) -> int:
    """Same as rng_key() in kernels/common/rng.h: (pcg4d of (seed, purpose, 0, 0)).x."""
    M = 0xFFFFFFFF
    x, y, z, w = ((v * 1664525 + 1013904223) & M for v in (seed, purpose, 0, 0))
    x = (x + y * w) & M; y = (y + z * x) & M; z = (z + x * y) & M; w = (w + y * z) & M
    x ^= x >> 16; y ^= y >> 16; z ^= z >> 16; w ^= w >> 16
    return (x + y * w) & M


def count_table(counts: np.ndarray) -> np.ndarray:
    """(..., MLT_MAX_KINDS, len(MLT_COUNT)) view of counters laid out MLT_CSTRIDE * kind + MLT_COUNT_*
    (last axis NCOUNT)."""
    c = np.asarray(counts)
    return c.reshape(c.shape[:-1] + (MLT_COUNTERS["max_kinds"], MLT_COUNTERS["cstride"]))


@dataclass
class EngineStats:
    counts: np.ndarray = field(default_factory=lambda: np.zeros(NCOUNT, np.int64))
    mutations: int = 0
    seconds: float = 0.0


class ChainEngine(ABC):
    """Chains of one plug-in on one device (see the module docstring). ``chain_offset``: the
    global index of chain 0 (a chain's random numbers depend on its global index, so blocks
    of chains on several devices are the one-device chains)."""

    STATE_HOST: Tuple[str, ...] = ()
    RUN = None

    def __init__(self, device, program, target, n_chains: int, seed: int, chain_offset: int = 0,
                 aos: Optional[bool] = None):
        if n_chains <= 0:
            raise ParameterError(f"chains must be a positive integer, got {n_chains}")
        self.dev, self.prg, self.target = device, program, target
        self.n_chains, self.seed, self.chain_offset = int(n_chains), int(seed), int(chain_offset)
        # chain-major on CPUs (each work-item reads contiguous memory), value-major on GPUs
        # (neighbouring work-items read neighbouring words)
        self.aos = (not device.is_gpu) if aos is None else bool(aos)
        self.key_boot = u32_key(self.seed, RNG_BOOTSTRAP)
        self.key_chain = u32_key(self.seed, RNG_CHAIN)
        nc = self.n_chains
        self.cnt_buf = device.buffer(np.zeros(NCOUNT * nc, np.uint32), writable=True)
        self.norm_buf = device.empty(8 * nc)
        self.iteration = 0
        self.stats = EngineStats()
        self.rec_buf, self.rec_cap = None, 0
        self._k_run = cl.Kernel(program, self.RUN.name)

    # ------------------------------------------------------------------ the plug-in's declaration
    @abstractmethod
    def state_buffers(self) -> Dict[str, tuple]:
        """Device buffer attribute -> (dtype, values per chain), the engine's own included."""

    @abstractmethod
    def run_args(self) -> dict:
        """The run kernel's arguments besides the engine's (target, key, n_chains,
        chain_offset, chain_norm, iter_base, n_iter, rec, counters)."""

    @abstractmethod
    def layout(self) -> list:
        """[n_chains, the plug-in's size, seed]: what a saved state must match."""

    def to_chain_major(self, name: str, a: np.ndarray) -> np.ndarray:
        """State buffer ``name`` as the device holds it -> chain-major (a plug-in whose layout
        depends on the device says how)."""
        return a

    def from_chain_major(self, name: str, a: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`to_chain_major`."""
        return a

    # ------------------------------------------------------------------ normalisation, counters
    def set_norm(self, b, scale) -> None:
        """Per-chain normalisation for the following launches (the engine's chain_norm)."""
        norm = np.stack([np.broadcast_to(b, self.n_chains), np.broadcast_to(scale, self.n_chains)], 1)
        if not (np.isfinite(norm).all() and (norm[:, 0] > 0).all()):
            raise ValueError("chain normalisation needs finite b > 0")
        cl.enqueue_copy(self.dev.queue, self.norm_buf, np.ascontiguousarray(norm, np.float32)).wait()

    def counters(self) -> np.ndarray:
        self.stats.counts = self.chain_counters().sum(0)
        return self.stats.counts

    def chain_counters(self) -> np.ndarray:
        """(n_chains, NCOUNT) int64: each chain's counters (count_table)."""
        c = np.empty(NCOUNT * self.n_chains, np.uint32)
        cl.enqueue_copy(self.dev.queue, c, self.cnt_buf).wait()
        return c.reshape(self.n_chains, NCOUNT).astype(np.int64)

    # ------------------------------------------------------------------ launches
    def launch_run(self, n_iter: int, **extra) -> np.ndarray:
        """One run launch of n_iter iterations; the non-empty splat records."""
        nc = self.n_chains
        floats = SPLAT.floats * (2 * n_iter + 1) * nc
        if floats > self.rec_cap:
            self.rec_buf, self.rec_cap = self.dev.empty(4 * floats), floats
        t0 = _time.perf_counter()
        self.dev.launch(self._k_run, nc, *self.RUN.bind(
            target=self.target, key=self.key_chain, n_chains=nc, chain_offset=self.chain_offset,
            chain_norm=self.norm_buf, iter_base=self.iteration, n_iter=n_iter, rec=self.rec_buf,
            counters=self.cnt_buf, **self.run_args(), **extra))
        rec = np.empty(floats, np.float32)
        cl.enqueue_copy(self.dev.queue, rec, self.rec_buf).wait()
        self.iteration += n_iter
        self.stats.mutations += nc * n_iter
        self.stats.seconds += _time.perf_counter() - t0
        return SPLAT.kept(rec)

    # ------------------------------------------------------------------ state
    def read_buffers(self) -> dict:
        """``buf_<name>``: a host copy of each state buffer, chain-major."""
        out = {}
        for name, (dtype, per) in self.state_buffers().items():
            buf = getattr(self, name)
            a = np.empty(buf.size // np.dtype(dtype).itemsize, dtype)
            cl.enqueue_copy(self.dev.queue, a, buf)
            out["buf_" + name] = a
        self.dev.queue.finish()
        return {k: self.to_chain_major(k[4:], v) for k, v in out.items()}

    def write_buffers(self, st) -> None:
        """The state buffers from ``buf_<name>`` (chain-major) in st."""
        for name, (dtype, per) in self.state_buffers().items():
            a = np.ascontiguousarray(self.from_chain_major(name, np.asarray(st["buf_" + name], dtype)), dtype)
            if a.nbytes != getattr(self, name).size:
                raise ParameterError(f"chain state {name}: {a.nbytes} bytes, the engine's buffer {getattr(self, name).size}")
            cl.enqueue_copy(self.dev.queue, getattr(self, name), a)
        self.dev.queue.finish()
