"""Host side of the Metropolis engine's primary-sample chains (kernels/mlt/engine.h,
kernels/mlt/primary_sample.h): bootstrap,
start-state resampling, chain launches, splat records and counters. Used by PSSMLT and by
the toy integrands (mltcl.toy), which differ only in the target compiled into the program.

Normalisation (DESIGN.md): pixel_j = (W H / N) * sum over records in j of mass, with
mass = w L / (I / b + p_mis) computed on the device, N the mutations executed.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import MLT_COUNT, NULL, PSS_KIND, SPLAT
from mltcl.device.kernel_args import PRIMARY_SAMPLE_BOOTSTRAP, PRIMARY_SAMPLE_INIT, PRIMARY_SAMPLE_RUN, Bound
from mltcl.errors import BootstrapError, ParameterError
from mltcl.integrators.chain_engine import NCOUNT, ChainEngine, EngineStats as _Stats, count_table

#: the chains' summed counters as reported (pss_counts: the engine's table, kinds PSS_KIND_*
#: x MLT_COUNT_*)
PSS_COUNT_NAMES = ("proposed_large", "accepted_large", "proposed_small", "accepted_small", "zero_proposals",
                   "nonfinite_proposals")

COUNT_NAMES = PSS_COUNT_NAMES       # the primary-sample chains' summed counters as reported (pss_counts)


def pss_counts(counts: np.ndarray) -> dict:
    """COUNT_NAMES of the primary-sample plug-in's summed counters (NCOUNT)."""
    t = count_table(counts)
    large, small = t[PSS_KIND["large"]], t[PSS_KIND["small"]]
    return {"proposed_large": int(large[MLT_COUNT["proposed"]]), "accepted_large": int(large[MLT_COUNT["accepted"]]),
            "proposed_small": int(small[MLT_COUNT["proposed"]]), "accepted_small": int(small[MLT_COUNT["accepted"]]),
            "zero_proposals": int(t[:, MLT_COUNT["zero"]].sum()),
            "nonfinite_proposals": int(t[:, MLT_COUNT["nonfinite"]].sum())}


@dataclass
class Bootstrap:
    n: int
    I: np.ndarray            # float32 per sample
    b: float                 # mean weight
    b_se: float              # standard error of b
    seconds: float
    key: int
    tag: Optional[np.ndarray] = None   # uint32 per sample: MLT_TARGET_TAG (state space)
    film: Optional[np.ndarray] = None  # (n, 2) film positions and (n, 3) values, where the engine
    L: Optional[np.ndarray] = None     # kept them (several devices, a cluster: the bootstrap's image)

    def by_tag(self, tag: int):
        """(b, standard error, samples) of the samples with this tag."""
        w = self.I[self.tag == tag].astype(np.float64)
        if not len(w):
            return 0.0, 0.0, 0
        se = float(w.std(ddof=1) / np.sqrt(len(w))) if len(w) > 1 else 0.0
        return float(w.mean()), se, len(w)


class EngineStats(_Stats):
    """The engine's statistics, reported with the primary-sample kinds' names."""

    def as_dict(self):
        c = self.counts
        d = pss_counts(c)
        pl, al = d["proposed_large"], d["accepted_large"]
        ps, as_ = d["proposed_small"], d["accepted_small"]
        d["acceptance_large"] = float(al / pl) if pl else None
        d["acceptance_small"] = float(as_ / ps) if ps else None
        d["acceptance"] = float((al + as_) / max(1, pl + ps))
        d["zero_fraction"] = float(d["zero_proposals"] / max(1, pl + ps))
        d["mutations"] = int(self.mutations)
        d["mutations_per_s"] = self.mutations / self.seconds if self.seconds > 0 else 0.0
        return d


def kernel_steps(steps, n_dims: int) -> np.ndarray:
    """Small-step ranges (s1, s2) per dimension -> the kernel's (lr, s2) (pss_small_step4):
    s1 > 0: exponential between s1 and s2 (lr = log(s2/s1)); s1 == 0: uniform +-s2 with
    wrapping; s1 < 0: uniform +-s2 without wrapping."""
    st = np.asarray(steps, np.float64).reshape(n_dims, 2)
    s1, s2 = st[:, 0], st[:, 1]
    if not (np.isfinite(st).all() and (s2 > 0).all()) or (s1 > s2).any():
        raise ParameterError("small-step ranges need finite 0 < s1 <= s2 (or s1 <= 0 for uniform steps)")
    lr = np.where(s1 > 0, np.log(s2 / np.where(s1 > 0, s1, 1.0)), np.where(s1 == 0, 0.0, -1.0))
    lr = np.where((s1 > 0) & (lr == 0), 1e-12, lr)     # s1 == s2: a fixed step size, still exponential mode
    return np.ascontiguousarray(np.stack([lr, s2], 1).astype(np.float32).reshape(-1))


def systematic_resample(weights: np.ndarray, n: int, u: float) -> np.ndarray:
    """n indices drawn proportionally to weights by systematic resampling (one uniform u)."""
    cdf = np.cumsum(weights, dtype=np.float64)
    total = cdf[-1]
    pos = (np.arange(n, dtype=np.float64) + u) / n * total
    idx = np.searchsorted(cdf, pos, side="right")
    return np.minimum(idx, len(weights) - 1).astype(np.uint32)


def kept_starts(old: Optional[np.ndarray], new: np.ndarray) -> np.ndarray:
    """The chains' start indices after a restart from ``new``: where new is NULL_INDEX (the
    chain kept its state), ``old``."""
    new = np.ascontiguousarray(new, np.uint32)
    return new if old is None else np.where(new == NULL["NULL_INDEX"], old, new).astype(np.uint32)


def start_indices(bs: Bootstrap, n_chains: int, seed: int, indices=None) -> np.ndarray:
    """The bootstrap samples the chains start from: ``indices`` if given, else systematic
    resampling proportional to the samples' I (one uniform from the seed)."""
    if indices is None:
        u = np.random.default_rng([seed, 0x5EED]).random()
        indices = systematic_resample(bs.I.astype(np.float64), n_chains, u)
    return np.ascontiguousarray(indices, np.uint32)


class PrimarySampleChains(ChainEngine):
    """Chains of one target in primary sample space on one device (the engine's
    primary-sample plug-in, kernels/mlt/primary_sample.h).

    The chains' state is :meth:`state_buffers` plus :data:`STATE_HOST` and the bootstrap;
    :meth:`state` / :meth:`load_state` save and restore all of it (checkpoints,
    mltcl/checkpoint.py), whatever the target.

    program: built from an entry file that includes mlt/primary_sample.h; target: the
    values of its MLT_TARGET_PARAMS, bound by name (e.g. ``PSSMLT_TARGET.bind(scene=...,
    max_depth=8, rr_depth=5)``, mltcl/device/kernel_args.py); steps: float32 (n_dims, 2)
    small-step ranges (s1, s2) per dim.
    """

    #: host values carried from launch to launch (besides the bootstrap)
    STATE_HOST = ("large_sum", "large_sum_chain", "tags", "iteration", "boot_index")
    RUN = PRIMARY_SAMPLE_RUN

    def __init__(self, device, program, target: Bound, n_dims: int, steps: np.ndarray,
                 n_chains: int, seed: int, chain_offset: int = 0, aos: bool | None = None):
        if not isinstance(target, Bound):
            raise ParameterError("PrimarySampleChains: target must be a bound target group (e.g. PSSMLT_TARGET.bind(...))")
        if int(n_dims) * int(n_chains) >= 1 << 32:
            raise ParameterError(f"{n_chains} chains x {n_dims} PSS dimensions exceed 32-bit indexing; use fewer chains")
        super().__init__(device, program, target, n_chains, seed, chain_offset, aos)
        self.n_dims = int(n_dims)
        self.steps_buf = device.buffer(kernel_steps(steps, self.n_dims))
        nc = self.n_chains
        self.u_buf = device.buffer(np.zeros(self.n_dims * nc, np.float32), writable=True)  # unread dims stay 0
        self.I_buf = device.empty(4 * nc)
        self.L_buf = device.empty(12 * nc)
        self.film_buf = device.empty(8 * nc)
        self.large_buf = device.empty(4 * nc)
        self.tag_buf = device.buffer(np.zeros(nc, np.uint32), writable=True)
        self.large_sum = 0.0       # float64 sum of I over all large steps (refines b)
        self.large_sum_chain = np.zeros(nc, np.float64)   # the same per chain
        self.tags = np.zeros(nc, np.uint32)               # each chain's MLT_TARGET_TAG
        self.stats = EngineStats()
        self._k_boot = cl.Kernel(program, PRIMARY_SAMPLE_BOOTSTRAP.name)
        self._k_init = cl.Kernel(program, PRIMARY_SAMPLE_INIT.name)
        self.bootstrap_result: Optional[Bootstrap] = None
        self.boot_index: Optional[np.ndarray] = None
        self._run_opts = (0.0, 0)

    def state_buffers(self):
        return {"u_buf": (np.float32, self.n_dims), "I_buf": (np.float32, 1), "L_buf": (np.float32, 3),
                "film_buf": (np.float32, 2), "cnt_buf": (np.uint32, NCOUNT), "tag_buf": (np.uint32, 1),
                "norm_buf": (np.float32, 2)}

    def layout(self):
        return [self.n_chains, self.n_dims, self.seed]

    def to_chain_major(self, name, a):
        if name == "u_buf" and not self.aos:
            return a.reshape(self.n_dims, self.n_chains).T.reshape(-1).copy()
        return a

    def from_chain_major(self, name, a):
        if name == "u_buf" and not self.aos:
            return np.ascontiguousarray(a.reshape(self.n_chains, self.n_dims).T)
        return a

    def run_args(self):
        p_large, use_mis = self._run_opts
        return dict(n_dims=self.n_dims, aos=int(self.aos), u_cur=self.u_buf, chain_I=self.I_buf,
                    chain_L=self.L_buf, chain_film=self.film_buf, chain_tag=self.tag_buf, steps=self.steps_buf,
                    p_large=p_large, use_mis=use_mis, large_I=self.large_buf)

    # ------------------------------------------------------------------ bootstrap
    def bootstrap(self, n: int, batch: int = 1 << 18) -> Bootstrap:
        if n < self.n_chains:
            raise ParameterError(f"bootstrap samples ({n}) must be at least the number of chains ({self.n_chains})")
        t0 = _time.perf_counter()
        out = np.empty(n, np.float32)
        tags = np.empty(n, np.uint32)
        for base in range(0, n, batch):
            m = min(batch, n - base)
            self.bootstrap_range(base, m, out[base:base + m], tags[base:base + m])
        return self.set_bootstrap(out, tags, _time.perf_counter() - t0)

    def bootstrap_range(self, base: int, m: int, out_I: np.ndarray, out_tag: np.ndarray,
                        out_film: Optional[np.ndarray] = None, out_L: Optional[np.ndarray] = None) -> None:
        """Bootstrap samples [base, base + m) into out_I, out_tag, and where given their film
        positions (m, 2) and values (m, 3) into out_film, out_L (each sample is a pure
        function of its index: ranges can run on any device, in any order)."""
        if getattr(self, "_boot_cap", 0) < m:
            self._boot_buf, self._boot_tag_buf, self._boot_cap = self.dev.empty(4 * m), self.dev.empty(4 * m), m
            self._boot_film_buf, self._boot_L_buf = self.dev.empty(8 * m), self.dev.empty(12 * m)
        self.dev.launch(self._k_boot, m, *PRIMARY_SAMPLE_BOOTSTRAP.bind(
            target=self.target, key=self.key_boot, index_base=base, n=m, out_I=self._boot_buf,
            out_tag=self._boot_tag_buf, out_film=self._boot_film_buf, out_L=self._boot_L_buf))
        if out_film is not None:
            cl.enqueue_copy(self.dev.queue, out_film, self._boot_film_buf)
        if out_L is not None:
            cl.enqueue_copy(self.dev.queue, out_L, self._boot_L_buf)
        cl.enqueue_copy(self.dev.queue, out_tag, self._boot_tag_buf)
        cl.enqueue_copy(self.dev.queue, out_I, self._boot_buf).wait()

    def set_bootstrap(self, out: np.ndarray, tags: np.ndarray, seconds: float) -> Bootstrap:
        """The bootstrap from all its samples' I and tags (b, its standard error)."""
        n = len(out)
        w = out.astype(np.float64)
        b = float(w.mean())
        se = float(w.std(ddof=1) / np.sqrt(n)) if n > 1 else 0.0
        if not b > 0:
            raise BootstrapError(f"bootstrap found no light-carrying path in {n} samples; "
                                 "is every emitter occluded or black?")
        self.bootstrap_result = Bootstrap(n, out, b, se, seconds, self.key_boot, tags)
        return self.bootstrap_result

    def init_chains(self, indices: Optional[np.ndarray] = None) -> np.ndarray:
        """Start chains from bootstrap samples (systematic resampling ∝ w_i unless given)."""
        indices = start_indices(self.bootstrap_result, self.n_chains, self.seed, indices)
        self.boot_index = indices
        self.dev.launch(self._k_init, self.n_chains, *PRIMARY_SAMPLE_INIT.bind(
            target=self.target, key=self.key_boot, n_chains=self.n_chains, n_dims=self.n_dims,
            aos=int(self.aos), boot_index=self.dev.buffer(indices), u_cur=self.u_buf, chain_I=self.I_buf,
            chain_L=self.L_buf, chain_film=self.film_buf, chain_tag=self.tag_buf))
        cl.enqueue_copy(self.dev.queue, self.tags, self.tag_buf).wait()
        self.set_norm(np.full(self.n_chains, self.bootstrap_result.b), np.ones(self.n_chains))
        return indices

    def restart_chains(self, indices: np.ndarray) -> None:
        """Start the chains afresh from ``indices`` (as init_chains), keeping their counters,
        iteration and large-step sums."""
        self.init_chains(indices)

    def chain_I(self) -> np.ndarray:
        out = np.empty(self.n_chains, np.float32)
        cl.enqueue_copy(self.dev.queue, out, self.I_buf).wait()
        return out

    def chain_u(self) -> np.ndarray:
        """Current PSS states, (n_chains, n_dims)."""
        out = np.empty(self.n_dims * self.n_chains, np.float32)
        cl.enqueue_copy(self.dev.queue, out, self.u_buf).wait()
        if self.aos:
            return out.reshape(self.n_chains, self.n_dims).copy()
        return out.reshape(self.n_dims, self.n_chains).T.copy()

    # ------------------------------------------------------------------ state
    def state(self) -> dict:
        """Everything the chains carry between launches, as numpy arrays and scalars."""
        out = self.read_buffers()
        for name in self.STATE_HOST:
            v = getattr(self, name)
            out["host_" + name] = np.zeros(0, np.uint32) if v is None else np.asarray(v)
        bs = self.bootstrap_result
        out.update(boot_I=bs.I, boot_tag=bs.tag if bs.tag is not None else np.zeros(0, np.uint32),
                   boot_scalars=np.array([bs.n, bs.b, bs.b_se, bs.seconds, bs.key], np.float64),
                   stats_counts=self.stats.counts, stats_scalars=np.array([self.stats.mutations, self.stats.seconds]),
                   layout=np.array(self.layout(), np.int64))
        return out

    def load_state(self, st) -> None:
        """Restore :meth:`state` (same target, chains, dimensions and seed; any device)."""
        self.check_layout(st)
        self.write_buffers(st)
        self.tags = np.array(st["host_tags"], np.uint32)
        restore_host_state(self, st)

    def check_layout(self, st) -> None:
        layout = [int(v) for v in st["layout"]]
        if layout != [self.n_chains, self.n_dims, self.seed]:
            raise ParameterError(f"chain state of (chains, dims, seed) = {tuple(layout)} does not fit "
                                 f"{(self.n_chains, self.n_dims, self.seed)}")

    # ------------------------------------------------------------------ chains
    def run(self, n_iter: int, p_large: float, use_mis: bool = False) -> np.ndarray:
        """Advance all chains n_iter steps; returns the non-empty splat records (M, SPLAT.floats),
        masses normalised as set by :meth:`set_norm` (by default: b of the bootstrap)."""
        self._run_opts = (float(p_large), 1 if use_mis else 0)
        rec = self.launch_run(n_iter)
        large = np.empty(self.n_chains, np.float32)
        cl.enqueue_copy(self.dev.queue, large, self.large_buf).wait()
        self.last_large_I = large
        self.large_sum_chain += large
        self.large_sum += float(large.astype(np.float64).sum())
        return rec

    def refined_b(self):
        """b from the bootstrap and every large step so far (all independent uniform samples
        of the PSS): (estimate, number of samples)."""
        bs = self.bootstrap_result
        self.counters()
        n_large = pss_counts(self.stats.counts)["proposed_large"]
        total = float(bs.I.astype(np.float64).sum()) + self.large_sum
        return total / (bs.n + n_large), bs.n + n_large


def restore_host_state(eng, st) -> None:
    """The host side of :meth:`PrimarySampleChains.state` back into eng (an PrimarySampleChains or anything that
    keeps the same state, mltcl/cluster_mlt.py ClusterEngine): b's large-step sums, the
    iteration, the chain starts, the bootstrap and the counters."""
    eng.large_sum = float(st["host_large_sum"])
    eng.large_sum_chain = np.array(st["host_large_sum_chain"], np.float64)
    eng.iteration = int(st["host_iteration"])
    eng.boot_index = np.array(st["host_boot_index"], np.uint32) if st["host_boot_index"].size else None
    n, b, se, secs, key = st["boot_scalars"]
    tag = np.array(st["boot_tag"], np.uint32) if st["boot_tag"].size else None
    eng.bootstrap_result = Bootstrap(int(n), np.array(st["boot_I"], np.float32), float(b), float(se),
                                     float(secs), int(key), tag)
    eng.stats.counts = np.array(st["stats_counts"], np.int64)
    eng.stats.mutations, eng.stats.seconds = int(st["stats_scalars"][0]), float(st["stats_scalars"][1])


def chain_film_budget(ctx, settings, progress, t_start: float):
    """The splat film and the mutation budget of a Metropolis render (settings.spp mutations
    per pixel, or settings.time seconds counted from t_start, the bootstrap included)."""
    from mltcl.film import Film
    from mltcl.integrators.base import Budget
    w, h = ctx.packed.width, ctx.packed.height
    film = Film(w, h, ctx.rfilter, radius=ctx.rfilter_radius, stddev=ctx.rfilter_stddev)
    total = None if settings.spp is None else int(settings.spp) * w * h
    budget = Budget(total, settings.time, progress, "mutations/s")
    if settings.time is not None:
        budget.time_s = max(1e-3, settings.time - (_time.perf_counter() - t_start))
    return film, budget


def run_chains(eng: PrimarySampleChains, film, budget, p_large: float, use_mis: bool, n_iter: int = 4,
               after_launch=None, round_end=None) -> None:
    """Launch eng's chains until ``budget`` (mltcl.integrators.base.Budget, in mutations) is
    spent, adding each launch's splats to ``film``. The first launch runs n_iter iterations
    per chain; later ones follow budget.next_chunk, at most ~64 MiB of splat records each.
    after_launch(eng), if given, runs after every launch (e.g. to refine the normalisation);
    round_end(eng), if given, is an iteration no launch runs past (or None)."""
    n_chains = eng.n_chains
    per_mut_s = None
    max_iter = max(1, min(512, ((64 << 20) // (SPLAT.nbytes * n_chains) - 1) // 2))
    from mltcl.signals import critical
    while not budget.finished():
        if per_mut_s is not None or (budget.launches and budget.time_s is None):   # resumed: its schedule
            units = budget.next_chunk(per_mut_s or 1e-6, target_s=0.5, cap=max_iter * n_chains)
            n_iter = -(-units // n_chains)
        end = round_end(eng) if round_end is not None else None
        if end is not None and end > eng.iteration:
            n_iter = min(n_iter, end - eng.iteration)
        with critical():      # a stop signal waits until the film, chains and budget agree
            t0 = _time.perf_counter()
            rec = eng.run(n_iter, p_large, use_mis)
            film.add_splats(*SPLAT.film_rgb(rec))
            per_mut_s = (_time.perf_counter() - t0) / (n_iter * n_chains)
            budget.advance(n_iter * n_chains, eng.stats.mutations)
            if after_launch is not None:
                after_launch(eng)


def check_p_large(p_large) -> float:
    if not isinstance(p_large, (int, float)) or not np.isfinite(p_large) or not 0.0 <= p_large <= 1.0:
        raise ParameterError(f"p_large must be in [0, 1], got {p_large!r}")
    return float(p_large)


def check_positive_int(name, v):
    if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v <= 0:
        raise ParameterError(f"{name} must be a positive integer, got {v!r}")
    return int(v)
