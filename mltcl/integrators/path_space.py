"""The path-space plug-in of the Metropolis engine on the host (kernels/integrators/path_space.cl):
:class:`PathSpaceChains`, the chains' paths on one device, and what starts them; the
integrator ``mlt`` drives it (mltcl/integrators/mlt.py), mltcl/integrators/mlt_multi.py and
mltcl/cluster_mlt.py run it on several devices and on a cluster."""
from __future__ import annotations

from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK, PATH_SPACE_KIND
from mltcl.device.kernel_args import PATH_SPACE_CHECK, PATH_SPACE_INIT, PATH_SPACE_RUN
from mltcl.device.layout import PATH_VERTEX
from mltcl.errors import ParameterError
from mltcl.integrators.chain_engine import NCOUNT, ChainEngine

PATH_VERTEX_WORDS = PATH_VERTEX.size // 4     # MLT_PATH_VERTEX_WORDS
#: the settings that give kinds 1, 2, ... of PATH_SPACE_KIND their probabilities (kind 0 the rest)
KIND_P = tuple(f"p_{k}" for k in PATH_SPACE_KIND.names[1:])


class PathSpaceViews:
    """What PathSpaceChains and its wrappers (mltcl/integrators/mlt_multi.py MultiEngine,
    mltcl/cluster_mlt.py ClusterEngine) share: b (every chain's normalisation, through
    set_norm once there are chains: has_chains), the starts (start_paths over start and
    path_lengths) and the length share (over length_weights)."""

    norm_b = 0.0       # b's value; restoring a state sets it without renormalising the chains

    @property
    def b(self) -> float:
        """The normalisation of every chain: mass = b w f / I."""
        return self.norm_b

    @b.setter
    def b(self, value: float) -> None:
        self.norm_b = float(value)
        if self.norm_b > 0 and self.has_chains():
            self.set_norm(self.norm_b, 1.0)

    def has_chains(self) -> bool:
        return True

    def init(self, key_boot: int, boot_index: np.ndarray) -> int:
        """Start the chains from ``boot_index`` (start_paths); how many starts were replaced."""
        return start_paths(self, key_boot, boot_index)

    def length_share(self):
        return length_share(self.length_weights())


class PathSpaceChains(PathSpaceViews, ChainEngine):
    """The chains' paths on one device (the engine's path-space plug-in,
    kernels/integrators/path_space.cl), and the launches that start and advance them. Its whole
    state is :meth:`state_buffers` plus :data:`STATE_HOST` (:meth:`state`,
    :meth:`load_state`: checkpoints)."""

    STATE_HOST = ("iteration", "b", "epoch")
    RUN = PATH_SPACE_RUN

    def __init__(self, device, program, target, n_chains: int, cap: int, seed: int, film_size: tuple,
                 aos: Optional[bool] = None, chain_offset: int = 0):
        super().__init__(device, program, target, n_chains, seed, chain_offset, aos)
        self.cap = int(cap)
        self.max_v = self.cap + 1
        nc = self.n_chains
        self.verts = device.empty(4 * PATH_VERTEX_WORDS * self.max_v * nc)
        self.chain_n = device.buffer(np.zeros(nc, np.uint32), writable=True)
        self.chain_time = device.empty(4 * nc)
        self.chain_log_I = device.empty(4 * nc)
        self.chain_film = device.empty(8 * nc)
        self.len_weight = device.buffer(np.zeros((self.max_v + 1) * nc, np.float32), writable=True)
        self.key = self.key_chain
        self.norm_b = 0.0
        self.epoch = 0               # restarts so far (Restarts)
        self._kind_p = (None, None)             # kind_p as last uploaded, its buffer
        self.kinds = dict(dict.fromkeys(KIND_P, 0.0), lens_r1=0.1, lens_r2=10.0, caustic_t1=1e-4, caustic_t2=0.1)
        self.width, self.height = (int(v) for v in film_size)
        self.n_pixels = self.width * self.height
        self.set_importance(None)
        self._k_init = cl.Kernel(program, PATH_SPACE_INIT.name)
        self._k_check = cl.Kernel(program, PATH_SPACE_CHECK.name)

    def state_buffers(self):
        return {"verts": (np.uint32, PATH_VERTEX_WORDS * self.max_v), "chain_n": (np.uint32, 1),
                "chain_time": (np.float32, 1), "chain_log_I": (np.float32, 1), "chain_film": (np.float32, 2),
                "cnt_buf": (np.uint32, NCOUNT), "len_weight": (np.float32, self.max_v + 1),
                "norm_buf": (np.float32, 2)}

    def layout(self):
        return [self.n_chains, self.max_v, self.seed]

    def to_chain_major(self, name, a):
        if name == "verts" and not self.aos:      # word-major slots (path_space.cl PATH_SPACE_SLOT_*)
            return a.reshape(PATH_VERTEX_WORDS, self.n_chains, self.max_v).transpose(1, 2, 0).reshape(-1).copy()
        return a

    def from_chain_major(self, name, a):
        if name == "verts" and not self.aos:
            return np.ascontiguousarray(a.reshape(self.n_chains, self.max_v, PATH_VERTEX_WORDS).transpose(2, 0, 1))
        return a

    def _state_args(self):
        return dict(n_chains=self.n_chains, aos=int(self.aos), verts=self.verts, chain_n=self.chain_n,
                    chain_time=self.chain_time, chain_log_I=self.chain_log_I, chain_film=self.chain_film)

    def run_args(self):
        a = self._state_args()
        del a["n_chains"]
        p = {k: v for k, v in self.kinds.items() if k not in KIND_P}
        kind_p = np.array([0.0] + [self.kinds[n] for n in KIND_P], np.float32)
        if self._kind_p[0] is None or not np.array_equal(self._kind_p[0], kind_p):
            self._kind_p = (kind_p, self.dev.buffer(kind_p))
        return dict(a, max_vertices=self.max_v, len_weight=self.len_weight, importance=self.g_buf,
                    kind_p=self._kind_p[1], **p)

    def set_importance(self, g: Optional[np.ndarray]) -> None:
        """The target's factor per pixel (mltcl/integrators/importance.py; None: 1)."""
        self.g = None if g is None else np.ascontiguousarray(g, np.float32).ravel()
        if self.g is not None and self.g.size != self.n_pixels:
            raise ParameterError(f"importance of {self.g.size} pixels for a film of {self.n_pixels}")
        self.g_buf = self.dev.buffer(self.g if self.g is not None else np.ones(self.n_pixels, np.float32))

    def check(self, key_boot: int, index_base: int, n: int, batch: int = 1 << 18) -> np.ndarray:
        """(n, PATH_SPACE_CHECK_RECORD.floats) per bootstrap sample (kernel path_space_check, record PATH_SPACE_CHECK_RECORD):
        MMLT's I, the same recomputed from its path times g (0 for a path E S+ L), its
        strategy s, its vertex count, its film position and whether it is E S+ L."""
        out = np.empty((n, CHECK.floats), np.float32)
        buf = self.dev.empty(CHECK.nbytes * min(batch, max(n, 1)))
        for off in range(0, n, batch):
            m = min(batch, n - off)
            self.dev.launch(self._k_check, m, *PATH_SPACE_CHECK.bind(
                target=self.target, key=key_boot, index_base=index_base + off, n=m, importance=self.g_buf, out=buf))
            cl.enqueue_copy(self.dev.queue, out[off:off + m], buf).wait()
        return out

    def start(self, key_boot: int, boot_index: np.ndarray) -> None:
        """Chain c starts from bootstrap sample boot_index[c] (kernel path_space_init)."""
        self.dev.launch(self._k_init, self.n_chains, *PATH_SPACE_INIT.bind(
            target=self.target, key=key_boot, boot_index=self.dev.buffer(np.ascontiguousarray(boot_index, np.uint32)),
            importance=self.g_buf, **self._state_args()))

    def path_lengths(self) -> np.ndarray:
        n = np.empty(self.n_chains, np.uint32)
        cl.enqueue_copy(self.dev.queue, n, self.chain_n).wait()
        return n

    def film_log_I(self) -> np.ndarray:
        """(n_chains, 3) float64: each chain's film position and log I."""
        film = np.empty(2 * self.n_chains, np.float32)
        log_i = np.empty(self.n_chains, np.float32)
        cl.enqueue_copy(self.dev.queue, film, self.chain_film)
        cl.enqueue_copy(self.dev.queue, log_i, self.chain_log_I).wait()
        return np.column_stack([film.reshape(-1, 2), log_i]).astype(np.float64)

    def run(self, n_iter: int, p_large: float = 0.0, use_mis: bool = False) -> np.ndarray:
        """Advance every chain n_iter mutations; the non-empty splat records. (p_large and
        use_mis: run_chains' signature; path space has no large steps.)"""
        return self.launch_run(n_iter)

    def length_weights(self) -> np.ndarray:
        """(n_chains, max_v + 1) float64: each chain's recorded weight per vertex count."""
        lw = np.empty((self.max_v + 1) * self.n_chains, np.float32)
        cl.enqueue_copy(self.dev.queue, lw, self.len_weight).wait()
        return lw.reshape(self.n_chains, -1).astype(np.float64)

    def state(self) -> dict:
        out = self.read_buffers()
        for name in self.STATE_HOST:
            out["host_" + name] = np.asarray(getattr(self, name))
        out["stats_scalars"] = np.array([self.stats.mutations, self.stats.seconds])
        out["layout"] = np.array(self.layout(), np.int64)
        return out

    def load_state(self, st) -> None:
        layout_ = [int(v) for v in st["layout"]]
        if layout_ != self.layout():
            raise ParameterError(f"path chains of (chains, vertices, seed) = {tuple(layout_)} do not fit "
                                 f"{(self.n_chains, self.max_v, self.seed)}")
        self.write_buffers(st)
        restore_path_host(self, st)


def restore_path_host(chains, st) -> None:
    """The host values of PathSpaceChains.state into chains (one engine or several)."""
    chains.iteration = int(st["host_iteration"])
    chains.norm_b = float(st["host_b"])
    chains.epoch = int(st["host_epoch"])
    chains.stats.mutations, chains.stats.seconds = int(st["stats_scalars"][0]), float(st["stats_scalars"][1])


def length_share(per: np.ndarray):
    """Share of the recorded weight (all chains, all mutations) at each vertex count, and
    its standard error over the chains (of the ratio of sums; the chains taken as
    independent, which the copies of one start are not quite); per: length_weights."""
    W = per.sum(1)
    share = per.sum(0) / max(W.sum(), 1e-300)
    n = len(per)
    resid = per - np.outer(W, share)
    se = np.sqrt((resid ** 2).sum(0) / max(n * (n - 1), 1)) / max(W.mean(), 1e-300)
    return share, se


def start_paths(chains, key_boot: int, boot_index: np.ndarray) -> int:
    """Start chain c from bootstrap sample boot_index[c] (``chains``: PathSpaceChains or
    several of them, with start and path_lengths). A sample whose path does not evaluate
    again (path_space_mutations.h finds f = 0 where BDPT found light: a grazing specular bounce beyond
    bsdf_delta_eval's tolerance, about 1 in 10^5 samples on cbox-spheres) is replaced by the
    start of the chain before it. Returns how many were replaced."""
    idx = np.ascontiguousarray(boot_index, np.uint32)
    failed = np.zeros(chains.n_chains, bool)
    for _ in range(2):
        chains.start(key_boot, idx)
        bad = chains.path_lengths() == 0
        failed |= bad
        if not bad.any() or bad.all():
            break
        good = np.flatnonzero(~bad)
        pos = np.searchsorted(good, np.flatnonzero(bad)) - 1       # the chain before it (wrapping)
        idx = idx.copy()
        idx[bad] = idx[good[pos]]
    return int(failed.sum())
