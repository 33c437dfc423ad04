"""Path-space Metropolis light transport (Veach and Guibas 1997; Veach's thesis, ch. 11):
chains whose state is a light path's vertices, mutated by the bidirectional mutation, the
lens perturbation and the caustic perturbation (kernels/integrators/path_space_mutations.h, path_space.cl).

Pipeline:
1. BDPT normalisation passes give b_k, the image of the paths of k segments integrated over
   the film, for k = 2 .. max_depth (mltcl/integrators/normalisation.py length_means; the
   bootstrap's mean only for a length BDPT saw no light on: b_per_length); b = sum of b_k.
2. The bootstrap is MMLT's (kernels/integrators/mmlt.cl): sample i is one BDPT strategy of
   path length 2 + i mod (max_depth - 1); its start weight g Y(f) / p is recomputed from the
   path its strategy drew (kernel path_space_check), and the chains start from samples resampled
   in proportion, each length's weights first scaled to its BDPT share b_k / b, stratified
   over the film (stratified_starts), each from its path (path_space_init), which removes
   start-up bias up to the bootstrap's resolution.
3. Chains: each mutation proposes y from x with the real T(x -> y) and is accepted with
   a = min(1, f(y) T(y -> x) / (f(x) T(x -> y))); both states are recorded (expected-value
   splats, mass = b w f / I(f)); pixel = (W H / N) * sum of masses.
4. A side part is path traced apart at direct_spp samples per pixel (side_image); the
   chains, their b and their starts leave it out:
   - the paths on which the camera sees an emitter directly or through specular bounces
     alone (E L, E S+ L; path_space_split.h path_specular_only). Only a lens perturbation or a whole new
     path could move such a chain, and they are bright (on glass-enclosed, a lamp seen
     through a window, 45% of the image mean), so they took as large a share of the chains
     and mutations;
   - the share 1 - h of the paths whose first edge between non-delta vertices a b is
     followed by a delta vertex (a b S ...) and shorter than d0 = short_edge x the scene's
     radius (path_space_split.h path_short_edge_h): the chains' target is f h, bounded where f's 1 / d^2
     is not. Where two walls meet, chains sat on such paths for thousands of mutations on
     one pixel (a new b must be sampled from a, and the specular tail after b found again):
     the box's edges held most of the top error pixels of glass-enclosed.
"""
from __future__ import annotations

import dataclasses
import functools
import time as _time
from typing import NamedTuple, Optional

import numpy as np

from mltcl.checkpoint import ChainCheckpoints
from mltcl.cluster_mlt import ClusterEngine
from mltcl.device.constants import MLT_COUNT, PATH_SPACE_BOOT, PATH_SPACE_CHECK_RECORD as CHECK, PATH_SPACE_KIND
from mltcl.device.kernel_args import MLT_CHAIN_LENGTHS, MLT_SIDE_PIXELS, MLT_SIDE_RECORDS, PATH_SPACE_TARGET
from mltcl.errors import BootstrapError, ParameterError
from mltcl.integrators.importance import importance
from mltcl.integrators.mlt_multi import MultiEngine
from mltcl.integrators.base import ProgressFn, RenderResult, begin, keep_partial
from mltcl.integrators.chain_engine import RNG_BOOTSTRAP, count_table, u32_key
from mltcl.integrators.chain_setup import bootstrap_setting, chain_job, chains_setting
from mltcl.integrators.normalisation import (NORM_SAMPLES, NORM_TIME_SHARE, NORM_TIME_SHARE_MAX, LengthKernel,
                                            length_means, norm_max_samples)
from mltcl.integrators.passes import UNBOUNDED_CAP, PathSettings, PixelPass, side_image as pass_image, world_sphere
from mltcl.integrators.path_space import KIND_P, PathSpaceChains
from mltcl.integrators.primary_sample import chain_film_budget, run_chains, systematic_resample
from mltcl.integrators.spec import COMMON, UNBOUNDED_DEPTH, IntegratorSpec, Setting, Stat, int_setting, positive_float
from mltcl.phases import chains_resumed, phases_of
from mltcl.signals import critical

ENTRY = "integrators/path_space.cl"
SIDE_ENTRY = "integrators/mlt_side.cl"      # the side pass: the path tracer with its hook

#: chains on a CPU device (60 s, seeds 1, 2, relMSE with 4096 -> 8192 chains: glass-enclosed
#: 0.018, 0.022-0.028 -> 0.015, 0.023; slit 0.044, 0.039 -> 0.045, 0.038; ajar 0.0071 -> 0.0062)
CPU_CHAINS = 8192
#: bootstrap samples per check launch (2^BOOT_BATCH_LOG2); the default bootstrap's least size
BOOT_BATCH_LOG2 = 18
BOOT_BATCH = 1 << BOOT_BATCH_LOG2
#: with a time budget and no bootstrap size given, the bootstrap grows past its least size
#: while it takes at most this share of the budget, up to BOOT_MAX samples: each chain start
#: is a sample, so a region's share of the chains, which slow-mixing chains keep, follows b
#: only as closely as the bootstrap resolves it (glass-enclosed at 2^18 samples: 1469
#: distinct starts for 4096 chains, one sample copied to 127; 60 s, seed 2, relMSE at 2^18,
#: 2^21, 2^22 samples 0.046, 0.029, 0.018)
BOOT_TIME_SHARE = 0.1
BOOT_MAX = 1 << 23
#: the camera pool's bit in a bootstrap sample's index (draw_bootstrap)
BOOT_CAMERA = PATH_SPACE_BOOT["camera"]


#: mlt's b: BDPT passes (mmlt's NORM_SAMPLES, NORM_TIME_SHARE .. NORM_TIME_SHARE_MAX) go on
#: while b's relative standard error is above this. Looser than mmlt's NORM_REL_SE: mlt's
#: chains are one for all lengths, their relMSE pays for b's time, and b's error barely
#: shows in it (60 s, seed 1, 0.003 -> 0.005: glass-enclosed relMSE 0.0118 -> 0.0100, the
#: BDPT passes 15.1 s -> 7.4 s, b's SE 0.35% -> 0.49%; slit and ajar unchanged: slit's b
#: stays above 0.5% to the time cap, ajar's is below at the least share)
MLT_NORM_REL_SE = 0.005
#: with split_direct, the BDPT passes behind b stop at this share of a time budget (not
#: NORM_TIME_SHARE_MAX), and the bootstrap grows while it takes at most SPLIT_BOOT_TIME_SHARE
#: (not BOOT_TIME_SHARE): b is then the hard paths' alone, whose relative SE stays above
#: MLT_NORM_REL_SE to the cap (glass-ball: 2.5% at 15 s), and the side pass takes its time
#: from the chains (glass-ball, 60 s, seed 1, relMSE: side_share 0.25, BDPT passes' cap 0.25
#: -> 0.12: 0.0069 -> 0.0050, b's SE 2.5% -> 3.4%; side_share 0.15, cap 0.12, bootstrap share
#: 0.1 -> 0.05: 0.0051 -> 0.0040, chains 31 s -> 40 s)
SPLIT_NORM_TIME_SHARE_MAX = 0.12
SPLIT_BOOT_TIME_SHARE = 0.05
#: side_share when not given: with split_direct alone, and with manifold_nee, whose side pass
#: carries E S* D T* L too (60 s: glass-ball 0.15 and 0.25 within noise alone, 0.25 5% better
#: with manifold_nee; glass-enclosed with manifold_nee 0.0294 -> 0.0223 and 0.0143 -> 0.0111,
#: 0.4 0.0234; docs/manifold.md)
SIDE_SHARE = 0.15
SIDE_SHARE_MNEE = 0.25


class Restarts:
    """Every ``every`` mutations per chain, every chain starts again from a fresh bootstrap:
    n_boot new independent samples (the bootstrap stream's next index range), resampled in
    proportion to their weights, as the first start. Each epoch is a start-up-bias-free
    run of the same target, so the image (all epochs' splats over all mutations) stays
    consistent; a bootstrap sample far heavier than its share of b (a BDPT firefly that
    takes many chains to a small, bright caustic region they mix out of slowly) then
    weighs on one epoch only."""

    def __init__(self, chains: "PathSpaceChains", key_boot: int, n_boot: int, every: Optional[int], seed: int,
                 depths: list, b_len: np.ndarray, camera: float = 0.0):
        self.chains, self.key_boot, self.n_boot, self.every, self.seed = chains, key_boot, n_boot, every, seed
        self.camera = camera           # draw_bootstrap's camera share
        self.depths, self.b_len = depths, b_len        # the lengths' shares of the starts (stratified_starts)
        self.failures = 0
        self.seconds = 0.0

    def __call__(self, _eng=None) -> None:
        c = self.chains
        if not self.every or c.iteration < (c.epoch + 1) * self.every:
            return
        t0 = _time.perf_counter()
        c.epoch += 1
        # the epochs' index ranges cycle through the 2^31 indices below BOOT_CAMERA (an MMLT
        # index at or past it would be read as a camera-pool sample's, one past 2^32 is no
        # uint): epoch e + 2^31 // n_boot draws epoch e's samples again, with its own u
        base = c.epoch % max(BOOT_CAMERA // self.n_boot, 1) * self.n_boot
        boot = draw_bootstrap(c, self.key_boot, base, self.n_boot, self.n_boot, 0.0, camera=self.camera,
                              n_depths=len(self.depths))
        if boot.weights.max() > 0:
            u = np.random.default_rng([self.seed, 0x5EED, c.epoch]).random()
            idx = stratified_starts(boot.weights, boot.film, c.n_chains, u, boot.length_index(self.depths),
                                    self.b_len)
            self.failures += c.init(self.key_boot, boot.indices()[idx])
        self.seconds += _time.perf_counter() - t0


class Autocorrelation:
    """The chains' autocorrelation between consecutive launches (lag: the launch's mutations
    per chain): Pearson correlation over the chains of each state's film position and of
    its log I with the same chain's state one launch later, averaged over launches. Near 1:
    chains hardly move between launches (streaks, blotches); near 0: they mix."""

    def __init__(self, chains: "PathSpaceChains"):
        self.chains, self.prev, self.it_prev = chains, None, chains.iteration
        self.sums = np.zeros(3)
        self.lags, self.n = 0, 0

    def _read(self):
        return self.chains.film_log_I()

    def __call__(self, _eng=None) -> None:
        cur = self._read()
        if self.prev is not None:
            ok = np.all(np.isfinite(cur), 1) & np.all(np.isfinite(self.prev), 1)
            if ok.sum() > 2:
                a, b = self.prev[ok], cur[ok]
                sa, sb = a.std(0), b.std(0)
                r = np.where((sa > 0) & (sb > 0), ((a - a.mean(0)) * (b - b.mean(0))).mean(0) / np.maximum(sa * sb, 1e-300),
                             1.0)
                self.sums += r
                self.lags += self.chains.iteration - self.it_prev
                self.n += 1
        self.prev, self.it_prev = cur, self.chains.iteration

    def as_dict(self):
        if not self.n:
            return None
        r = self.sums / self.n
        return {"lag_mutations": self.lags / self.n, "film_x": float(r[0]), "film_y": float(r[1]), "log_I": float(r[2])}


@dataclasses.dataclass(frozen=True)
class Split:
    """Which paths the side pass takes besides E L, E S+ L and the short edges' share 1 - h, the
    chains the rest (path_space_split.h): with ``direct`` (the split_direct setting) the paths
    E S* D L, with ``mnee`` too (manifold_nee) the paths E S* D T* L (T a refraction on a smooth
    dielectric, path_split_refraction: what manifold next-event estimation builds from D), with
    ``solved`` (split_solved) of those with a T only the ones manifold next-event estimation
    from D makes (path_mnee_solves). ParameterError for mnee without direct, solved without mnee."""
    direct: bool = False
    mnee: bool = False
    solved: bool = False

    def __post_init__(self):
        if self.mnee and not self.direct:
            raise ParameterError("manifold_nee is for mlt's side pass, which renders the paths E S* D T* L only "
                                 "with split_direct: set split_direct too")
        if self.solved and not self.mnee:
            raise ParameterError("split_solved narrows the side pass's paths E S* D T* L, which it renders only "
                                 "with manifold_nee: set manifold_nee (and split_direct) too")

    @classmethod
    def of(cls, settings) -> "Split":
        """The split mlt's settings ask for."""
        return cls(bool(settings.split_direct), bool(settings.manifold_nee), bool(settings.split_solved))

    def defines(self) -> dict:
        """The kernels' defines of the split (path_space_split.h)."""
        if not self.direct:
            return {}
        if not self.mnee:
            return {"MLT_SPLIT_DIRECT": 1}
        d = {"MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1}
        return dict(d, MLT_SPLIT_DIRECT_SOLVED=1) if self.solved else d

    def side_defines(self) -> dict:
        """The side pass's defines (kernels/integrators/mlt_side.cl): defines', with mnee also the
        path tracer's manifold next-event estimation."""
        d = self.defines()
        return dict(d, MLT_PATH_MANIFOLD_NEE=1) if self.mnee else d


#: the side pass's paths with no split_direct: E L, E S+ L and the short edges' share
NO_SPLIT = Split()


def check_paths(ctx, cap: int, n: int, seed: int = 0, short_edge: float = 0.0, split: Split = NO_SPLIT,
                index_base: int = 0) -> np.ndarray:
    """(n, PATH_SPACE_CHECK_RECORD.floats) per MMLT bootstrap sample of paths of 2 .. cap segments: MMLT's target I, the
    same recomputed from the sample's path by path_space_mutations.h (f, densities, BDPT's MIS weight; times
    h with short_edge > 0, path_space_split.h path_short_edge_h; 0 for the side pass's paths), its strategy s and
    its vertex count (kernel path_space_check, g = 1): the two must agree. Samples index_base .. + n (with
    BOOT_CAMERA: camera-pool samples, draw_bootstrap)."""
    prg = ctx.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap, **split.defines()})
    target = PATH_SPACE_TARGET.bind(scene=ctx.scene_args, world=world_sphere(ctx.scene), depth_lo=2, n_depths=cap - 1,
                                    short_edge=short_edge)
    chains = PathSpaceChains(ctx.device, prg, target, 1, cap, seed, film_size=(ctx.packed.width, ctx.packed.height))
    return chains.check(u32_key(seed, RNG_BOOTSTRAP), index_base, n)


def chain_lengths(short_edge: float, split: Split = NO_SPLIT) -> LengthKernel:
    """length_means' kernel for b: the chains' share of each path length, without the side pass's
    paths (E S+ L and those of the split), each path times h when
    short_edge > 0 (path_space_split.h path_short_edge_h; kernels/integrators/mlt_side.cl
    mlt_chain_lengths)."""
    return LengthKernel(SIDE_ENTRY, MLT_CHAIN_LENGTHS, (("short_edge", float(short_edge)),),
                        tuple(split.defines().items()))


def side_image(ctx, job, spp: Optional[int], seed: int, cap: int, rr_depth: int, short_edge: float,
               split: Split = NO_SPLIT, seconds: Optional[float] = None) -> np.ndarray:
    """The part of path space the chains leave out: the paths on which the camera sees an
    emitter directly or through specular bounces alone (E L, E S+ L; path_space_split.h
    path_specular_only), those of the split (Split; E S* D T* L rendered with manifold next-event
    estimation), and the
    share 1 - h of the paths whose first edge between non-delta vertices is followed by a
    delta vertex and shorter than short_edge (path_space_split.h path_short_edge_h). Path
    traced apart (kernels/integrators/mlt_side.cl) for spp samples per pixel or, with spp
    None, for ``seconds``, on the render's devices or cluster (without its checkpoint: the
    result goes into the mlt checkpoint)."""
    side = functools.partial(PixelPass, entry=SIDE_ENTRY, kernels=(MLT_SIDE_PIXELS, MLT_SIDE_RECORDS),
                             defines=split.side_defines(),
                             args={"short_edge": float(short_edge)})
    return pass_image(ctx, job, side, PathSettings(spp=spp, time=seconds if spp is None else None, seed=seed,
                                                   max_depth=cap, rr_depth=rr_depth))


def side_budget(settings, split: Split) -> tuple:
    """The side pass's budget (spp, seconds): with split.direct and a time budget, the share
    side_share of the time (not given: SIDE_SHARE, with split.mnee SIDE_SHARE_MNEE); else
    direct_spp samples per pixel."""
    if split.direct and settings.time is not None:
        share = settings.side_share
        if share is None:
            share = SIDE_SHARE_MNEE if split.mnee else SIDE_SHARE
        return None, float(share) * float(settings.time)
    return int(settings.direct_spp), None


def morton2(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Z-order (Morton) codes of non-negative integer coordinates below 2^16."""
    def spread(v):
        v = v.astype(np.uint32) & 0xFFFF
        v = (v | (v << 8)) & 0x00FF00FF
        v = (v | (v << 4)) & 0x0F0F0F0F
        v = (v | (v << 2)) & 0x33333333
        return (v | (v << 1)) & 0x55555555
    return spread(x) | (spread(y) << 1)


def stratified_starts(weights: np.ndarray, film: np.ndarray, n: int, u: float,
                      lengths: Optional[np.ndarray] = None, b_len: Optional[np.ndarray] = None) -> np.ndarray:
    """n sample indices drawn in proportion to ``weights`` by systematic resampling along the
    Z-order of the samples' pixels (``film``: (N, 2) positions in pixels): every sample keeps
    its expected count n w_i / sum w, and any region of the film that is one run of that
    order gets its expected number of chains to within one. (In the samples' own order, a
    region's count is a multinomial draw: a dim region of 1% of b gets 4096 chains' 41 +- 6,
    and its brightness on the image is off by as much while the chains mix out of it
    slowly.)

    With ``lengths`` (each sample's path length - depths[0]) and ``b_len`` (BDPT's b per
    length), the weights of each length are first scaled together so that the length draws
    chains in proportion to BDPT's share of b (a length with no bootstrap weight draws none),
    within it still in proportion to the weights. BDPT, whose every sample tries every
    strategy, knows a length's share far better than the bootstrap, whose sample tries one,
    and a chain mixes out of a bright region slowly, so the region keeps its start share on
    the image (slit: a caustic of 15% of the image that light tracing alone finds; seed 3's
    2^23 samples put 23% of b there, one path of 5 segments 41% of it; its 60 s image had 7%
    of its energy too much there and length 5 held 13% of the chains' weight against BDPT's
    8%)."""
    wt = np.asarray(weights, np.float64)
    if lengths is not None and b_len is not None:
        k = np.asarray(lengths, np.int64)
        want = np.maximum(np.asarray(b_len, np.float64), 0.0)
        have = np.bincount(k, weights=wt, minlength=len(want))[:len(want)]
        want = np.where(have > 0, want, 0.0)
        if want.sum() > 0:
            scale = np.divide(want / want.sum() * wt.sum(), have, out=np.zeros_like(want), where=have > 0)
            wt = wt * scale[k]
    pix = np.clip(np.floor(film), 0, 0xFFFF).astype(np.uint32)
    order = np.argsort(morton2(pix[:, 0], pix[:, 1]), kind="stable")
    return order[systematic_resample(wt[order], n, u)].astype(np.uint32)


class PathBootstrap(NamedTuple):
    """Bootstrap samples: their start weights g Y(f) / p and film positions (kernel
    path_space_check), the seconds they took and their indices in the bootstrap stream
    (``index``; None: base .. base + n). An index with PATH_SPACE_BOOT_CAMERA is a
    camera-pool sample (draw_bootstrap's ``camera``), whose weight is scaled here to the
    MMLT samples' (see draw_bootstrap)."""
    base: int
    weights: np.ndarray
    film: np.ndarray
    seconds: float
    index: Optional[np.ndarray] = None

    @property
    def n(self) -> int:
        return len(self.weights)

    def indices(self) -> np.ndarray:
        """Each sample's index in the bootstrap stream (uint32; path_space_init's boot_index)."""
        if self.index is not None:
            return self.index
        return (self.base + np.arange(self.n, dtype=np.int64)).astype(np.uint32)

    def camera_pool(self) -> np.ndarray:
        """True for the camera-pool samples."""
        return (self.indices() & np.uint32(BOOT_CAMERA)) != 0

    def lengths(self, depths: list) -> np.ndarray:
        """The samples' path lengths (segments): sample i is MMLT's, one BDPT strategy of a
        path of depths[i mod len(depths)] segments (kernels/integrators/mmlt.cl), i its whole
        index (a camera-pool one's with its bit)."""
        return depths[0] + self.indices().astype(np.int64) % len(depths)

    def length_index(self, depths: list) -> np.ndarray:
        """The samples' path lengths as indices into ``depths`` (stratified_starts)."""
        return self.lengths(depths) - depths[0]


def draw_bootstrap(chains: PathSpaceChains, key: int, base: int, n_min: int, n_max: int, seconds: float,
                   phases=None, camera: float = 0.0, n_depths: int = 1) -> PathBootstrap:
    """Bootstrap samples from index ``base``, BOOT_BATCH at a time: n_min of them, then more
    while they take less than ``seconds`` in all, up to n_max. With ``phases`` (the render's,
    mltcl/phases.py), the samples are its step "bootstrap", recorded after every batch (a
    resumed render goes on from them).

    ``camera`` > 0 (the boot_camera setting): that share of each batch is camera-pool samples,
    indices base, base + 1, ... with PATH_SPACE_BOOT_CAMERA: MMLT's sample of the index with
    strategy s = 0 alone (its camera subpath ending on an emitter, BDPT-MIS-weighted), and the
    MMLT samples' own s = 0 paths weigh 0. An MMLT sample tries s = 0 with probability
    1 / n_strat (MMLT's), so the paths only s = 0 finds (the camera seeing a diffuse point
    through glass that is lit through glass) come from few, heavy samples, each copied to tens
    of chains that stay where it lies (glass-ball, 2^21 samples: every length's heaviest start
    an s = 0 one, 29-58 chains of 8192, the other strategies' at most 1). Each pool estimates
    its part of each length's b_k; a camera-pool weight is scaled by the length's MMLT count
    over its camera count, so that the union's weights of a length sum to the MMLT count times
    both parts (n_depths: the lengths MMLT's samples cycle through)."""
    t0 = _time.perf_counter()
    weights, film, index = [], [], []
    done = 0
    st = phases.enter("bootstrap") if phases is not None else None
    if st is not None:
        weights, film, done = [np.asarray(st["weights"])], [np.asarray(st["film"])], int(st["samples"])
        index = [np.asarray(st["index"], np.uint32) if "index" in st
                 else (base + np.arange(done, dtype=np.int64)).astype(np.uint32)]
        t0 -= float(st["seconds"])
    n_cam = int(np.count_nonzero(index[0] & np.uint32(BOOT_CAMERA))) if index else 0
    while not (st is not None and int(st["done"])) and (
            done < n_min or (done < n_max and _time.perf_counter() - t0 < seconds)):
        m = min(BOOT_BATCH, (n_min if done < n_min else n_max) - done)
        m_cam = int(round(camera * m))
        with critical():             # a stop signal waits for the batch: its samples are kept
            for first, count in ((base + done - n_cam, m - m_cam), (BOOT_CAMERA | (base + n_cam), m_cam)):
                if not count:
                    continue
                rows = chains.check(key, first, count)
                w = rows[:, CHECK["weight"]].copy()
                if camera > 0 and not first & BOOT_CAMERA:
                    w[rows[:, CHECK["strategy"]] == 0] = 0.0
                weights.append(w)
                film.append(CHECK.cols(rows, "film_x", "film_y").copy())
                index.append((first + np.arange(count, dtype=np.int64)).astype(np.uint32))
            done += m
            n_cam += m_cam
            if phases is not None:
                weights, film, index = [np.concatenate(weights)], [np.concatenate(film)], [np.concatenate(index)]
                phases.put("bootstrap", weights=weights[0], film=film[0], index=index[0], samples=done,
                           seconds=_time.perf_counter() - t0)
    raw = PathBootstrap(base, np.concatenate(weights), np.concatenate(film), _time.perf_counter() - t0,
                        np.concatenate(index))
    if phases is not None and not (st is not None and int(st["done"])):
        phases.put("bootstrap", done=True, weights=raw.weights, film=raw.film, index=raw.index, samples=done,
                   seconds=raw.seconds)
    return camera_scaled(raw, n_depths)


def camera_scaled(boot: PathBootstrap, n_depths: int) -> PathBootstrap:
    """boot with each camera-pool weight times its length's MMLT sample count over its
    camera-pool count (draw_bootstrap)."""
    cam = boot.camera_pool()
    if not cam.any():
        return boot
    k = boot.indices().astype(np.int64) % n_depths
    n_mmlt = np.bincount(k[~cam], minlength=n_depths).astype(np.float64)
    n_cam = np.bincount(k[cam], minlength=n_depths).astype(np.float64)
    scale = np.divide(n_mmlt, n_cam, out=np.zeros_like(n_mmlt), where=n_cam > 0)
    w = boot.weights.astype(np.float64)
    w[cam] *= scale[k[cam]]
    return boot._replace(weights=w.astype(np.float32))


def _or_empty(a: Optional[np.ndarray]) -> np.ndarray:
    return np.zeros(0, np.float32) if a is None else a


def b_per_length(boot: PathBootstrap, depths, bd):
    """b_k per length, with its standard error, and the standard error of b = their sum:
    BDPT's estimate (``bd``: length_means, every strategy of a sample counts; its lengths
    covary, var_total); the bootstrap's mean of the start weights only for a length BDPT saw
    no light on. (Not their inverse-variance combination: with heavy-tailed weights, as
    caustics give, the bootstrap's variance estimate is small exactly when its mean is low,
    and the combination leans low: cbox-spheres, 2^20 bootstrap samples, b 1.6% under
    BDPT's.)"""
    I = boot.weights.astype(np.float64)
    lengths = boot.lengths(depths)
    cam = boot.camera_pool()
    b, se = {}, {}
    var_total = float(bd.var_total)
    for k in depths:
        if bd.var[k - 1] > 0 or bd.mean[k - 1] > 0:
            b[k], se[k] = float(bd.mean[k - 1]), float(np.sqrt(bd.var[k - 1]))
        else:
            # the sum of each pool's mean of its part (a camera-pool weight carries its length's
            # MMLT count over its camera count: camera_scaled)
            w_m, w_c = I[(lengths == k) & ~cam], I[(lengths == k) & cam]
            if len(w_c):
                w_c = w_c * (len(w_c) / max(len(w_m), 1))
            b[k], var_k = 0.0, 0.0
            for w in (w_m, w_c):
                b[k] += float(w.mean()) if len(w) else 0.0
                var_k += float(w.var(ddof=1) / len(w)) if len(w) > 1 else 0.0
            se[k] = float(np.sqrt(var_k))
            var_total += var_k
    return b, se, float(np.sqrt(var_total))


def make_path_chains(c, n: int, offset: int = 0, *, cap: int, seed: int, depths: list, short_edge: float,
                     kinds: dict, importance: Optional[np.ndarray], split: Split = NO_SPLIT) -> PathSpaceChains:
    """The PathSpaceChains of n chains from chain ``offset`` on RenderContext c (a worker's
    too: mltcl/cluster_mlt.py)."""
    target = PATH_SPACE_TARGET.bind(scene=c.scene_args, world=world_sphere(c.scene), depth_lo=depths[0],
                                    n_depths=len(depths), short_edge=short_edge)
    chains = PathSpaceChains(c.device, c.program(ENTRY, {"MLT_BDPT_MAX_DEPTH": cap, **split.defines()}),
                             target, n, cap, seed,
                             film_size=(c.packed.width, c.packed.height), chain_offset=offset)
    chains.kinds.update(kinds)
    chains.set_importance(importance)
    return chains


def path_chain_engine(job, make, n_chains: int, seed: int):
    """One device: its PathSpaceChains; several: a MultiEngine over them; a cluster: a
    ClusterEngine (as pssmlt.py chain_engine)."""
    if job.client is not None:
        return ClusterEngine(job, make, n_chains, seed)
    if len(job.contexts) == 1:
        return make(job.contexts[0], n_chains)
    return MultiEngine(job.contexts, make, n_chains, seed)


def kind_probabilities(settings) -> dict:
    """p of each mutation kind but the bidirectional (KIND_P): the settings', p_manifold 0
    unless manifold_walk is on."""
    p = {n: float(getattr(settings, n)) for n in KIND_P}
    if not settings.manifold_walk:
        p["p_manifold"] = 0.0
    return p


def run_path_space_mlt(ctx, settings: PathSpaceSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    max_depth, rr_depth, seed = begin(SPEC.settings, settings)
    cap = UNBOUNDED_CAP if max_depth == UNBOUNDED_DEPTH else max_depth
    kind_p = kind_probabilities(settings)
    if sum(kind_p.values()) > 1.0:
        raise ParameterError(f"{' + '.join(KIND_P)} must be at most 1 (the rest is the bidirectional mutation), "
                             f"got {' + '.join(str(v) for v in kind_p.values())}")
    dev, ps = ctx.device, ctx.packed
    w, h = ps.width, ps.height
    chosen = SPEC.choose(settings, dev)
    n_chains, n_boot = int(chosen.chains), int(chosen.bootstrap)
    if n_boot < n_chains:
        raise ParameterError(f"bootstrap samples ({n_boot}) must be at least the number of chains ({n_chains})")
    job = chain_job(ctx, "mlt", cluster=True)
    t_start = _time.perf_counter()
    depths = list(range(2, cap + 1))
    world = world_sphere(ctx.scene)
    short_edge = float(settings.short_edge) * float(world[3])
    split = Split.of(settings)
    side_spp, side_s = side_budget(settings, split)
    direct = None
    side_seconds = 0.0
    result = RenderResult(image=None)
    if not depths:                    # max_depth 1: the camera sees the emitters, nothing else
        result.image = side_image(ctx, job, int(settings.direct_spp), seed, cap, rr_depth, short_edge, split)
        result.stats = _stats(settings, seed, n_chains, 0, None, {}, {}, [], 0, _time.perf_counter() - t_start, cap,
                              short_edge)
        return result
    kinds = dict(kind_p, lens_r1=0.1, lens_r2=float(np.sqrt(0.05 * w * h / np.pi)),
                 caustic_t1=float(settings.caustic_theta1), caustic_t2=float(settings.caustic_theta2))
    key_boot = u32_key(seed, RNG_BOOTSTRAP)
    resumed = chains_resumed(job)
    phases = phases_of(job)
    if not resumed:
        g = phases.run("importance", lambda: {"g": _or_empty(importance(ctx, job, settings.target, cap, seed,
                                                                        rr_depth))})["g"]
        g = g if g.size else None
    else:
        g = np.asarray(ChainCheckpoints.extra_of(job.resume).get("importance", np.zeros(0)))
        g = g if g.size else None
    make = functools.partial(make_path_chains, cap=cap, seed=seed, depths=depths, short_edge=short_edge, kinds=kinds,
                             importance=g, split=split)
    chains = path_chain_engine(job, make, n_chains, seed)
    if not resumed:
        budget_s = settings.time or 0.0
        bd = length_means(ctx, cap, NORM_SAMPLES, seed, rr_depth, min_seconds=NORM_TIME_SHARE * budget_s,
                          max_seconds=(SPLIT_NORM_TIME_SHARE_MAX if split.direct else NORM_TIME_SHARE_MAX) * budget_s,
                          rel_se=MLT_NORM_REL_SE,
                          max_samples=norm_max_samples(settings, w * h), importance=g,
                          kernel=chain_lengths(short_edge, split), step="normalisation")
        # after the normalisation passes, whose BDPT image a stop from here on keeps (mltcl/render.py)
        t_side = _time.perf_counter()
        direct = phases.run("side", lambda: {"image": side_image(ctx, job, side_spp, seed, cap, rr_depth, short_edge,
                                                                  split, side_s)})["image"]
        side_seconds = _time.perf_counter() - t_side
    film, budget = chain_film_budget(ctx, settings, progress, t_start)
    failures = 0
    if not resumed:
        grow = settings.bootstrap is None and settings.time is not None
        boot_share = SPLIT_BOOT_TIME_SHARE if split.direct else BOOT_TIME_SHARE
        boot = draw_bootstrap(chains, key_boot, 0, n_boot, max(n_boot, BOOT_MAX) if grow else n_boot,
                              boot_share * float(settings.time or 0.0), phases=phases,
                              camera=float(settings.boot_camera), n_depths=len(depths))
        phases.enter("start")
        b_k, b_se, b_se_total = b_per_length(boot, depths, bd)
        if not (sum(b_k.values()) > 0 and boot.weights.max() > 0):
            raise BootstrapError(f"the bootstrap found no light-carrying path of 2 or more segments in {boot.n} "
                                 "samples; is every emitter occluded or black?")
        chains.b = float(sum(b_k.values()))
        u = np.random.default_rng([seed, 0x5EED]).random()
        b_len = np.array([b_k[k] for k in depths])
        failures = chains.init(key_boot, boot.indices()[stratified_starts(boot.weights, boot.film, n_chains, u,
                                                                          boot.length_index(depths), b_len)])
        extra = dict(direct=direct, b_k=b_len, b_se=np.array([b_se[k] for k in depths]),
                     b_se_total=np.array([b_se_total]),
                     boot_scalars=np.array([boot.n, boot.seconds, failures]),
                     importance=g if g is not None else np.zeros(0, np.float32))
    ckpts = ChainCheckpoints(job, chains, film, budget, extra=extra if not resumed else None)
    if resumed:
        ckpts.restore()
        extra = ChainCheckpoints.extra_of(job.resume)
        ckpts.extra = extra
        direct = extra["direct"]
        failures = int(extra["boot_scalars"][2])
    b_k = dict(zip(depths, (float(v) for v in extra["b_k"])))
    b_se = dict(zip(depths, (float(v) for v in extra["b_se"])))
    acf = Autocorrelation(chains)
    acf()
    restarts = Restarts(chains, key_boot, int(extra["boot_scalars"][0]), settings.restart, seed,
                        depths=depths, b_len=extra["b_k"], camera=float(settings.boot_camera))

    def after_launch(eng):
        acf()
        epoch = chains.epoch
        restarts()
        if chains.epoch != epoch:
            acf.prev = None            # a restart is no step of the chains
        ckpts(eng)
    with keep_partial(result, budget):
        run_chains(chains, film, budget, 0.0, False, after_launch=after_launch)
    ckpts.save()
    n_mut = chains.stats.mutations
    image = film.develop_splat(w * h / n_mut) if n_mut else np.zeros((h, w, 3), np.float32)
    result.image = (image + direct).astype(np.float32)
    el = _time.perf_counter() - t_start + ckpts.seconds_before
    b_se_total = (float(extra["b_se_total"][0]) if "b_se_total" in extra     # older checkpoints: lengths as
                  else float(np.sqrt(sum(v * v for v in b_se.values()))))     # independent
    result.stats = _stats(settings, seed, n_chains, int(extra["boot_scalars"][0]), chains, b_k, b_se, depths,
                          failures, el, cap, short_edge, b_se_total)
    result.stats["autocorrelation"] = acf.as_dict()
    result.stats["side_seconds"] = side_seconds
    share, share_se = chains.length_share()
    for d in result.stats["depths"]:        # where the chains were, against b_k / b
        d["chain_share"] = float(share[d["depth"] + 1])
        d["chain_share_se"] = float(share_se[d["depth"] + 1])
    result.stats["spp"] = n_mut / (w * h)          # mutations per pixel (the budget's unit)
    result.stats["restarts"] = int(chains.epoch)
    result.stats["start_failures"] += restarts.failures
    if job.resume is not None:
        result.stats["resumed_from_spp"] = job.resume.header["n_samples"]
    if hasattr(chains, "device_share"):
        result.stats["device_share"] = chains.device_share()
    return result


def _stats(settings, seed, n_chains, n_boot, chains, b_k, b_se, depths, failures, seconds, cap, short_edge,
           b_se_total: float = 0.0) -> dict:
    w_h = None
    st = {"integrator": "mlt", "seed": seed, "seconds": seconds, "chains": n_chains, "bootstrap_samples": n_boot,
          "boot_camera": float(settings.boot_camera),
          "b": float(sum(b_k.values())), "b_se": float(b_se_total),
          "depths": [{"depth": k, "b": b_k[k], "b_se": b_se[k]} for k in depths],
          "start_failures": failures, "direct_spp": int(settings.direct_spp), "max_depth": settings.max_depth,
          "max_depth_effective": cap, **kind_probabilities(settings),
          "target": settings.target, "short_edge_d0": short_edge, "split_direct": bool(settings.split_direct),
          "manifold_nee": bool(settings.manifold_nee), "split_solved": bool(settings.split_solved),
          "side_seconds": 0.0}
    kinds = {}
    mutations = 0
    if chains is not None:
        c = count_table(chains.chain_counters().sum(0))
        for kind in PATH_SPACE_KIND.names:
            row = {name: int(c[PATH_SPACE_KIND[kind], MLT_COUNT[name]]) for name in MLT_COUNT.names}
            row["acceptance"] = row["accepted"] / row["proposed"] if row["proposed"] else None
            kinds[kind] = row
        mutations = chains.stats.mutations
        w_h = mutations / max(chains.stats.seconds, 1e-9)
    st["mutation_kinds"] = kinds
    st["autocorrelation"] = None
    st["restarts"] = 0
    acc = sum(k["accepted"] for k in kinds.values())
    st["acceptance"] = acc / mutations if mutations else None
    st["mutations"] = mutations
    st["mutations_per_s"] = w_h or 0.0
    return st


def summary(st: dict) -> str:
    """Extra lines of the CLI's summary (SPEC.summary)."""
    lines = [f"  b = {st['b']:.4g} +- {st['b_se']:.2g} over {len(st['depths'])} path lengths, "
             f"{st['chains']} chains, {st['mutations_per_s']:.3g} mutations/s"]
    for kind, row in st.get("mutation_kinds", {}).items():
        if row["proposed"]:
            acc = row["acceptance"]
            lines.append(f"  {kind:8s}: {row['proposed']} proposed, {100 * acc:4.1f}% accepted, "
                         f"{100 * row['not_applicable'] / row['proposed']:4.1f}% not applicable or no path, "
                         f"{100 * row['zero'] / row['proposed']:4.1f}% f = 0")
    ac = st.get("autocorrelation")
    if ac:
        lines.append(f"  autocorrelation over {ac['lag_mutations']:.0f} mutations: film x {ac['film_x']:.2f}, "
                     f"y {ac['film_y']:.2f}, log I {ac['log_I']:.2f}")
    if st.get("start_failures"):
        lines.append(f"  {st['start_failures']} chains found no start path")
    return "\n".join(lines)


#: the chains' targets (mltcl/integrators/importance.py)
TARGETS = ("luminance", "relative")

SPEC = IntegratorSpec(
    "mlt", "path-space MLT (Veach and Guibas 1997): chains over path vertices; bidirectional mutation, "
           "lens and caustic perturbations",
    run_path_space_mlt, COMMON + (
        chains_setting(CPU_CHAINS),
        bootstrap_setting("bootstrap samples (MMLT's BDPT strategies) the chain starts are resampled from", 64,
                          BOOT_BATCH_LOG2, f", and with a time budget more while they take under "
                          f"{BOOT_TIME_SHARE:.0%} of it, up to 2^{BOOT_MAX.bit_length() - 1}"),
        Setting("boot_camera", float, 0.0, "share of the bootstrap samples that are camera paths ending on an "
                "emitter (BDPT's strategy s = 0 alone, MIS-weighted; MMLT's samples, which try it with probability "
                "1 / (k + 1), then leave it out): the paths only the camera's own walk finds (a diffuse point seen "
                "and lit through glass) start from many light-weight samples instead of a few heavy ones",
                minimum=0.0, maximum=0.9, must="in [0, 0.9]", metavar="F"),
        # 20 s, seed 1, relMSE with (p_lens, p_caustic) = (0.25, 0.25) -> (0.5, 0.1): ajar 0.025 ->
        # 0.016, cbox-spheres 0.029 -> 0.021, slit 0.14 -> 0.16 (within its seed-to-seed spread)
        Setting("p_lens", float, 0.5, "probability of a lens perturbation (paths E S* D ..., with the multi-chain "
                                      "extension)", minimum=0.0,
                maximum=1.0, must="in [0, 1]", metavar="P"),
        Setting("p_caustic", float, 0.1, "probability of a caustic perturbation (paths E D S+ D); the rest "
                                          "is the bidirectional mutation", minimum=0.0, maximum=1.0,
                must="in [0, 1]", metavar="P"),
        Setting("manifold_walk", bool, False, "manifold exploration (Jakob and Marschner 2012): on paths E S* D "
                "S+ L, move the film point and walk the light-side specular chain to the held emitter point by "
                "Newton's method (kernels/integrators/manifold_walk.h), with probability p_manifold"),
        Setting("p_manifold", float, 0.3, "probability of a manifold walk where it applies (with manifold_walk on)",
                minimum=0.0, maximum=1.0, must="in [0, 1]", metavar="P"),
        int_setting("restart", None, "restart every chain from a fresh bootstrap after this many mutations per "
                                     "chain", metavar="M", default_words="never"),
        int_setting("direct_spp", 64, "samples per pixel of the path-traced part rendered apart from the chains: "
                                      "the paths on which the camera sees an emitter directly or through specular "
                                      "bounces alone (E L, E S+ L), and the share 1 - h of the paths with a short "
                                      "edge (with split_direct and a time budget: side_share instead)"),
        Setting("split_direct", bool, False, "leave direct lighting at the first non-delta vertex (paths E S* D L) "
                                             "to the path-traced part, the chains the rest (Veach and Guibas 1997)"),
        Setting("manifold_nee", bool, False, "with split_direct: the path-traced part also renders the paths "
                "E S* D T* L (T a refraction on a smooth dielectric, up to 4), with manifold next-event estimation "
                "from D (Hanika et al. 2015) MIS-weighted against BSDF sampling; the chains the rest"),
        Setting("split_solved", bool, False, "with manifold_nee: of the paths E S* D T+ L, the path-traced part "
                "renders only those its manifold next-event estimation from D makes (the solve from D and the "
                "emitter point gives their chain back); the chains the rest, which BSDF sampling alone would "
                "render (caustics round an occluder)"),
        Setting("side_share", float, None, "with split_direct and a time budget, the share of the time the "
                                            "path-traced part renders for", minimum=0.01, maximum=1.0,
                default_words=f"{SIDE_SHARE}, with manifold_nee {SIDE_SHARE_MNEE}",
                must="in [0.01, 1]", metavar="F"),
        Setting("short_edge", float, 0.02, "length d0, as a fraction of the radius of a sphere around the scene, "
                                           "below which a path's first edge between non-delta vertices, when a "
                                           "delta vertex follows it, makes the path partly the path tracer's: "
                                           "the chains take the share h = smoothstep(d / d0) (0: none)",
                minimum=0.0, must="0 or more", metavar="F"),
        positive_float("caustic_theta1", 1e-4, "smallest caustic perturbation angle (radians)", metavar="RAD"),
        positive_float("caustic_theta2", 0.1, "largest caustic perturbation angle (radians)", metavar="RAD"),
        # 60 s, seeds 1, 2, relMSE luminance -> relative: slit 0.090, 0.035 -> 0.117, 0.048 (image mean
        # -0.5%, -6.2%); glass-enclosed 0.063, 0.075 -> 0.069, 0.059 (-1.4%, +5.8%); 30 s: ajar 0.025 ->
        # 0.018, cbox-spheres 0.026 -> 0.012. Relative gives the bright regions, which carry the image
        # mean, few mutations: lower relMSE where chains mix, a noisier image mean everywhere.
        Setting("target", str, "luminance", "the chains' target: luminance (Y(f), Veach's) or relative (Y(f) over "
                                            "a pilot's brightness per 8 x 8 pixels: effort where relMSE measures "
                                            "the error)", special=TARGETS,
                must=" or ".join(TARGETS), metavar="NAME"),
    ),
    stats=(Stat("chains", "number of chains"), Stat("bootstrap_samples", "bootstrap samples"),
           Stat("b", "normalisation b (sum of b per path length)"),
           Stat("b_se", "its standard error (of the sum: the lengths covary)"),
           Stat("depths", "per path length of 2 or more segments: b and its standard error, and the share of "
                          "the chains' recorded weight at that length (chain_share; it estimates b_k / b) with its "
                          "standard error over the chains (chain_share_se)"),
           Stat("start_failures", "chains whose start path did not evaluate again (they record nothing)"),
           Stat("direct_spp", "samples per pixel of the part path traced apart from the chains (E L, E S+ L, "
                              "and 1 - h of the paths with a short edge)"),
           Stat("split_direct", "whether the paths E S* D L are the path-traced part's (the split_direct setting)"),
           Stat("manifold_nee", "whether the paths E S* D T* L are the path-traced part's too, rendered with "
                                "manifold next-event estimation (the manifold_nee setting)"),
           Stat("split_solved", "whether, of those with a refraction, only the ones manifold next-event estimation "
                                "from D makes are (the split_solved setting)"),
           Stat("side_seconds", "seconds the path-traced part took in this run (0 when resumed)"),
           Stat("short_edge_d0", "the short-edge split's length d0 in scene units (0: none)"),
           Stat("max_depth_effective", "the path-length capacity compiled (max_depth, or 32 for -1)"),
           Stat("p_lens", "lens perturbation probability"), Stat("p_caustic", "caustic perturbation probability"),
           Stat("p_manifold", "manifold walk probability (0 with manifold_walk off)"),
           Stat("target", "the chains' target (relative or luminance)"),
           Stat("mutation_kinds", "per mutation kind (bidir, lens, caustic, manifold): proposed, accepted, invalid (the kind "
                                  "does not apply or made no path), zero (f = 0) and the acceptance rate"),
           Stat("acceptance", "accepted / all mutations"), Stat("mutations", "mutations executed"),
           Stat("mutations_per_s", "mutations per second"),
           Stat("restarts", "times every chain restarted from a fresh bootstrap (the restart setting)"),
           Stat("autocorrelation", "the chains' correlation between consecutive launches (lag_mutations apart): "
                                   "of the film position (film_x, film_y) and of log I; near 1: the chains "
                                   "hardly move")),
    summary=summary, rank=4)
PathSpaceSettings = SPEC.settings_class()
