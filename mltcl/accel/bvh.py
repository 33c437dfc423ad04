"""Binned-SAH BVH builder (host side, vectorised numpy; no OpenCL here).

Primitives are described only by their axis-aligned bounds, so the same
builder serves triangles, spheres and moving primitives (the caller passes the
union of the bounds at both shutter times).

Node layout (the OpenCL traversal relies on it exactly)
-------------------------------------------------------
* node 0 is the root;
* leaf:     ``count > 0``; its primitives are
  ``prim_index[left_first : left_first + count]``;
* internal: ``count == 0``; its children are nodes ``left_first`` and
  ``left_first + 1`` (always adjacent, the left one first);
* node boxes are float32 and conservatively contain their primitives' bounds
  (inputs are rounded outwards when cast to float32);
* empty input (N == 0): one node with ``count == 0``, ``left_first == 0`` and
  an inverted box (``bmin = +1e30``, ``bmax = -1e30``).  A slab test that
  picks each axis' near/far plane from the sign of the direction rejects it
  for every ray; a slab test that swaps t0/t1 per axis (min/max) would accept
  it and then read node 0 as internal with children 0 and 1, so such a kernel
  must skip traversal when ``Bvh.n_prims == 0`` (pass a flag / prim count);
* ``depth`` is the number of nodes on the longest root-to-leaf path (a lone
  root leaf has depth 1).  It is guaranteed to be <= 60, so a traversal stack
  of 64 entries never overflows.

Algorithm
---------
Breadth-first binned SAH (Wald 2007) over all open nodes of a level at once.
The active primitives are kept in three orderings, one per axis, each sorted
by centroid along that axis inside every node segment (presorted once, then
partitioned stably each level, which preserves the order).  Because of that,
each (node, bin) is a contiguous run of an ordering, so the bin bounds come
from ``np.minimum.reduceat``/``np.maximum.reduceat`` and a split is just "the
first ``nL`` primitives of the node in the chosen axis' ordering".  Cost model:
traversal 1, intersection 1.  Nodes with ``count <= max_leaf`` become leaves;
nodes up to ``max_sah_leaf`` primitives become leaves when the SAH says a split
costs more; larger nodes are always split.  When no bin split separates the
primitives (e.g. identical centroids) or the depth budget is running out, a
median split along the largest centroid extent is used, which halves the node
and therefore always terminates within the depth limit.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

__all__ = ["Bvh", "build_bvh", "triangle_bounds", "sah_cost", "MAX_DEPTH"]

#: Hard upper bound on ``Bvh.depth`` (the kernel's stack has 64 entries).
MAX_DEPTH = 60
_BIG = np.float32(1e30)
_F32_INF = np.float32(np.inf)


@dataclass
class Bvh:
    bmin: np.ndarray        # (M, 3) float32
    bmax: np.ndarray        # (M, 3) float32
    left_first: np.ndarray  # (M,) uint32: first child (internal) or first prim slot (leaf)
    count: np.ndarray       # (M,) uint32: 0 for internal nodes, #prims for leaves
    prim_index: np.ndarray  # (N,) uint32: primitive ids in leaf order
    depth: int              # nodes on the longest root-to-leaf path (<= MAX_DEPTH)
    #: per node: first prim_index slot and primitive count of its subtree (the builders
    #: know them; None: mltcl.accel.wide.subtree_ranges derives them)
    sub_start: Optional[np.ndarray] = None
    sub_count: Optional[np.ndarray] = None
    _sah: Optional[float] = field(default=None, repr=False)

    @property
    def sah_cost(self) -> float:
        """SAH cost (traversal 1, intersection 1) relative to the root area (:func:`sah_cost`,
        computed on first use: the renderer does not need it)."""
        if self._sah is None:
            self._sah = sah_cost(self)
        return self._sah

    @property
    def n_nodes(self) -> int:
        return int(self.count.shape[0])

    @property
    def n_prims(self) -> int:
        return int(self.prim_index.shape[0])


def triangle_bounds(v0, v1, v2):
    """Vectorised triangle AABBs: ``(bmin, bmax)``, each (N, 3) float64."""
    v0 = np.asarray(v0, dtype=np.float64)
    v1 = np.asarray(v1, dtype=np.float64)
    v2 = np.asarray(v2, dtype=np.float64)
    return (np.minimum(np.minimum(v0, v1), v2),
            np.maximum(np.maximum(v0, v1), v2))


def _box_area(lo, hi):
    d = np.maximum(hi - lo, 0)
    dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
    return 2.0 * (dx * dy + dy * dz + dz * dx)


def _area_from_ext(d):
    """Surface area from a (3, ...) array of box extents (negatives clipped)."""
    np.maximum(d, 0, out=d)
    dx, dy, dz = d[0], d[1], d[2]
    return 2.0 * (dx * dy + dy * dz + dz * dx)


def sah_cost(bvh: Bvh) -> float:
    """SAH cost of a BVH: sum over internal nodes of A(n)/A(root) * 1 plus sum
    over leaves of A(n)/A(root) * count.  With a zero-area root every ratio is
    taken as 1 (every ray reaching the root reaches every node)."""
    if bvh.prim_index.shape[0] == 0:
        return 0.0
    area = _box_area(bvh.bmin.astype(np.float64), bvh.bmax.astype(np.float64))
    a_root = area[0]
    ratio = area / a_root if a_root > 0 else np.ones_like(area)
    cnt = bvh.count.astype(np.float64)
    per_node = np.where(cnt > 0, cnt, 1.0)
    return float(np.sum(ratio * per_node))


def _to_f32_down(x):
    """float32 values <= x (x rounded towards -inf)."""
    f = x.astype(np.float32)
    if x.dtype != np.float32:
        f = np.where(f.astype(x.dtype) > x, np.nextafter(f, -_F32_INF), f)
    return f


def _to_f32_up(x):
    """float32 values >= x (x rounded towards +inf)."""
    f = x.astype(np.float32)
    if x.dtype != np.float32:
        f = np.where(f.astype(x.dtype) < x, np.nextafter(f, _F32_INF), f)
    return f


def column_min(a: np.ndarray) -> np.ndarray:
    """``a.min(axis=0)`` of an (N, 3) array, per column (numpy's axis-0 reduction over
    three-wide rows is ~10x slower)."""
    return np.array([a[:, k].min() for k in range(a.shape[1])], a.dtype)


def column_max(a: np.ndarray) -> np.ndarray:
    return np.array([a[:, k].max() for k in range(a.shape[1])], a.dtype)


def empty_bvh() -> Bvh:
    """The tree of no primitives: one leaf with an inverted box and no primitives."""
    return Bvh(bmin=np.full((1, 3), _BIG, np.float32),
               bmax=np.full((1, 3), -_BIG, np.float32),
               left_first=np.zeros(1, np.uint32),
               count=np.zeros(1, np.uint32),
               prim_index=np.zeros(0, np.uint32),
               depth=1)


def prepare_bounds(bmin, bmax, max_leaf: int = 4, n_bins: int = 16):
    """Checked float32 builder input: ``(lo32, hi32)``, the boxes rounded outwards
    (``None`` for an empty input). Raises ``ValueError`` on bad shapes, parameters or
    non-finite input. Shared by this builder and the device one (bvh_device.py)."""
    bmin = np.asarray(bmin)
    bmax = np.asarray(bmax)
    if bmin.ndim != 2 or bmin.shape[1] != 3 or bmax.shape != bmin.shape:
        raise ValueError(f"bmin/bmax must both be (N, 3); got {bmin.shape} and {bmax.shape}")
    if int(max_leaf) < 1:
        raise ValueError("max_leaf must be >= 1")
    if int(n_bins) < 2:
        raise ValueError("n_bins must be >= 2")
    n = bmin.shape[0]
    if n == 0:
        return None
    if n >= 2**31:
        raise ValueError("too many primitives")
    if not np.issubdtype(bmin.dtype, np.floating):
        bmin = bmin.astype(np.float64)
    if not np.issubdtype(bmax.dtype, np.floating):
        bmax = bmax.astype(np.float64)
    if not (np.isfinite(bmin).all() and np.isfinite(bmax).all()):
        raise ValueError("primitive bounds must be finite")

    lo32 = _to_f32_down(bmin)
    hi32 = _to_f32_up(bmax)
    # keep boxes well formed (an inverted prim box would still be "contained")
    lo32, hi32 = np.minimum(lo32, hi32), np.maximum(lo32, hi32)
    return lo32, hi32


def _centroids(lo32, hi32, centroid):
    if centroid is None:
        return (0.5 * (lo32.astype(np.float64) + hi32)).astype(np.float32)
    cent = np.asarray(centroid)
    if cent.shape != lo32.shape:
        raise ValueError(f"centroid must be (N, 3); got {cent.shape}")
    if not np.isfinite(cent).all():
        raise ValueError("centroids must be finite")
    return cent.astype(np.float32)


def build_bvh(bmin, bmax, centroid=None, max_leaf: int = 4, n_bins: int = 16,
              max_sah_leaf: int = 16) -> Bvh:
    """Build a binned-SAH BVH over primitives given by their AABBs.

    ``bmin``/``bmax``: (N, 3) primitive bounds; ``centroid``: (N, 3) split
    points (default: box centres).  ``max_leaf``: nodes with at most this many
    primitives always become leaves; ``max_sah_leaf``: nodes above this size
    are always split (in between, the SAH decides).  See the module docstring
    for the node layout.  Raises ``ValueError`` on bad shapes or non-finite
    input.
    """
    prepared = prepare_bounds(bmin, bmax, max_leaf, n_bins)
    if prepared is None:
        return empty_bvh()
    lo32, hi32 = prepared
    cent = _centroids(lo32, hi32, centroid)
    n = lo32.shape[0]
    max_leaf = int(max_leaf)
    nb = int(n_bins)
    max_sah_leaf = max(int(max_sah_leaf), max_leaf)
    cent_t = [np.ascontiguousarray(cent[:, a]) for a in range(3)]
    packed = np.concatenate([lo32, -hi32], axis=1)          # (N, 6): min-reducible
    gmin = lo32.min(axis=0).astype(np.float64)
    gmax = hi32.max(axis=0).astype(np.float64)
    gext = gmax - gmin
    span = float(gext.max()) if gext.max() > 0 else 1.0
    shift = np.concatenate([-gmin, gmax])                   # -> [lo - gmin, gmax - hi] >= 0

    idx_t = np.int32 if n < 2**30 else np.int64
    max_nodes = 2 * n - 1
    out_lo = np.empty((max_nodes, 3), np.float32)
    out_hi = np.empty((max_nodes, 3), np.float32)
    out_lf = np.zeros(max_nodes, np.uint32)
    out_cnt = np.zeros(max_nodes, np.uint32)
    out_start = np.zeros(max_nodes, np.int64)
    out_size = np.zeros(max_nodes, np.int64)
    prim_index = np.empty(n, np.uint32)

    # per-axis orderings of the active primitives, sorted by centroid in each node
    ords = [np.argsort(cent_t[a], kind="stable").astype(idx_t) for a in range(3)]
    # data carried along each ordering (kept physically permuted: partitions
    # then only move data locally instead of gathering it at random)
    cdat = [cent_t[a][ords[a]] for a in range(3)]
    pdat = [np.take(packed, ords[a], axis=0) for a in range(3)]
    del cent_t
    side_of_prim = np.zeros(n, bool)

    # open nodes of the current level
    cnt = np.array([n], np.int64)
    gstart = np.array([0], np.int64)
    nid = np.array([0], np.int64)
    next_id = 1
    level = 0
    depth = 1

    while cnt.size:
        K = cnt.size
        M = int(cnt.sum())
        seg_start = np.zeros(K, np.int64)
        np.cumsum(cnt[:-1], out=seg_start[1:])
        seg_last = seg_start + cnt - 1
        node_of = np.repeat(np.arange(K, dtype=idx_t), cnt)
        rank = np.arange(M, dtype=idx_t) - seg_start.astype(idx_t)[node_of]

        best_cost = np.full((3, K), np.inf)
        best_nl = np.zeros((3, K), np.int64)
        ext = np.empty((3, K))
        node_lo = node_hi = None
        key_base = node_of * np.int32(nb) if K * nb < 2**31 else node_of.astype(np.int64) * nb
        for a in range(3):
            c = cdat[a]
            cmin = c[seg_start].astype(np.float64)
            cmax = c[seg_last].astype(np.float64)
            e = cmax - cmin
            ext[a] = e
            scale = np.zeros(K)
            pos = e > 0
            scale[pos] = np.minimum(nb / e[pos], 1e37)   # stays finite in float32
            # monotone in c, so bins are non-decreasing along each node segment
            cmin32 = cmin.astype(np.float32)
            t = c - cmin32[node_of]
            t *= scale.astype(np.float32)[node_of]
            b = t.astype(np.int32)
            del t
            np.minimum(b, nb - 1, out=b)
            b += key_base
            flag = np.empty(M, bool)
            flag[0] = True
            np.not_equal(b[1:], b[:-1], out=flag[1:])
            rs = np.flatnonzero(flag)              # starts of (node, bin) runs
            del b, c, flag
            R = rs.size
            rb = np.minimum.reduceat(pdat[a], rs, axis=0)   # (R, 6): lo, -hi (exact)
            rnode = node_of[rs]
            if R == K:          # every node has a single run: no bin split anywhere
                if node_lo is None:
                    node_lo, node_hi = rb[:, :3], -rb[:, 3:]
                continue
            nflag = np.empty(R, bool)
            nflag[0] = True
            np.not_equal(rnode[1:], rnode[:-1], out=nflag[1:])
            nrs = np.flatnonzero(nflag)            # first run of every node (K of them)
            if node_lo is None:
                nb6 = np.minimum.reduceat(rb, nrs, axis=0)
                node_lo, node_hi = nb6[:, :3], -nb6[:, 3:]
            # segmented prefix / suffix box scans over runs, via per-node offsets
            w = rb.T.astype(np.float64)            # (6, R)
            w += shift[:, None]
            off = rnode.astype(np.float64) * (2.0 * span)
            pre = np.minimum.accumulate(w - off, axis=1)
            pre += off
            w += off
            suf = np.minimum.accumulate(w[:, ::-1], axis=1)[:, ::-1]
            suf -= off
            del w, off
            a_l = _area_from_ext(gext[:, None] - pre[3:, :-1] - pre[:3, :-1])
            a_r = _area_from_ext(gext[:, None] - suf[3:, 1:] - suf[:3, 1:])
            del pre, suf
            n_l = rs[1:] - seg_start[rnode[:-1]]
            n_r = cnt[rnode[:-1]] - n_l
            cost = np.empty(R)
            np.add(a_l * n_l, a_r * n_r, out=cost[:-1])
            cost[-1] = np.inf
            cost[:-1][nflag[1:]] = np.inf          # split after a node's last run
            best = np.minimum.reduceat(cost, nrs)
            hit = np.flatnonzero((cost == best[rnode]) & np.isfinite(cost))
            if hit.size:
                hn = rnode[hit]
                first = np.empty(hit.size, bool)
                first[0] = True
                np.not_equal(hn[1:], hn[:-1], out=first[1:])
                hit = hit[first]
                hn = hn[first]
                best_cost[a, hn] = cost[hit]
                best_nl[a, hn] = n_l[hit]

        # ---- decisions --------------------------------------------------
        ax = np.argmin(best_cost, axis=0)
        ar = np.arange(K)
        bc = best_cost[ax, ar]
        nl = best_nl[ax, ar]
        a_par = _box_area(node_lo.astype(np.float64), node_hi.astype(np.float64))
        with np.errstate(invalid="ignore", divide="ignore"):
            split_cost = 1.0 + bc / np.maximum(a_par, 1e-300)
        split_cost[~np.isfinite(bc)] = np.inf
        is_leaf = (cnt <= max_leaf) | ((cnt <= max_sah_leaf) & (split_cost >= cnt))
        log2c = np.ceil(np.log2(np.maximum(cnt, 1).astype(np.float64))).astype(np.int64)
        median = ~is_leaf & (~np.isfinite(bc) | (level + log2c + 1 >= MAX_DEPTH - 1))
        if median.any():
            ax[median] = np.argmax(ext[:, median], axis=0)
            nl[median] = cnt[median] // 2
        internal = ~is_leaf

        out_lo[nid] = node_lo
        out_hi[nid] = node_hi
        out_start[nid] = gstart
        out_size[nid] = cnt
        leaf_ids = nid[is_leaf]
        out_cnt[leaf_ids] = cnt[is_leaf]
        out_lf[leaf_ids] = gstart[is_leaf]
        n_int = int(internal.sum())
        int_ids = nid[internal]
        child_base = next_id + 2 * np.arange(n_int, dtype=np.int64)
        out_lf[int_ids] = child_base
        next_id += 2 * n_int
        if leaf_ids.size:
            depth = max(depth, level + 1)

        # leaf primitives go to their final slots
        o0 = ords[0]
        if leaf_ids.size:
            m = is_leaf[node_of]
            prim_index[gstart[node_of[m]] + rank[m]] = o0[m]
        if n_int == 0:
            break

        # ---- partition ---------------------------------------------------
        keep = internal[node_of]
        axn = np.where(internal, ax, 3).astype(np.int8)[node_of]
        sidepos = rank >= nl[node_of]
        for a in range(3):
            m = axn == a
            side_of_prim[ords[a][m]] = sidepos[m]
        del axn, sidepos
        cnt_i = cnt[internal]
        nl_i = nl[internal]
        new_cnt = np.empty(2 * n_int, np.int64)
        new_cnt[0::2] = nl_i
        new_cnt[1::2] = cnt_i - nl_i
        new_seg = np.zeros(2 * n_int, np.int64)
        np.cumsum(new_cnt[:-1], out=new_seg[1:])
        # per-node start of the left / right child segments, indexed by old node
        lstart = np.zeros(K, np.int64)
        rstart = np.zeros(K, np.int64)
        lstart[internal] = new_seg[0::2]
        rstart[internal] = new_seg[1::2]
        M2 = int(cnt_i.sum())
        ko = node_of[keep]
        krank = rank[keep].astype(np.int64)
        kls = lstart[ko]
        krs = rstart[ko]
        kfirst = np.arange(M2, dtype=np.int64) - krank   # segment start in the kept array
        kidx = np.flatnonzero(keep).astype(idx_t) if M2 != M else np.arange(M, dtype=idx_t)
        del node_of, rank, ko
        for a in range(3):
            o = ords[a]
            s = side_of_prim[o[kidx]] if M2 != M else side_of_prim[o]
            left = ~s
            cl = np.cumsum(left, dtype=np.int64)
            cl -= left                      # left prims before this one (global)
            lb = cl - cl[kfirst]            # ... inside its own node segment
            pos = np.where(s, krs + (krank - lb), kls + lb)
            inv = np.empty(M2, idx_t)       # new position -> old position
            inv[pos] = kidx
            ords[a] = np.take(o, inv)
            cdat[a] = np.take(cdat[a], inv)
            pdat[a] = np.take(pdat[a], inv, axis=0)
        del keep, krank, kls, krs, kfirst, kidx

        gs_i = gstart[internal]
        gstart = np.empty(2 * n_int, np.int64)
        gstart[0::2] = gs_i
        gstart[1::2] = gs_i + nl_i
        nid = np.empty(2 * n_int, np.int64)
        nid[0::2] = child_base
        nid[1::2] = child_base + 1
        cnt = new_cnt
        level += 1

    m_nodes = next_id
    bvh = Bvh(bmin=out_lo[:m_nodes].copy(), bmax=out_hi[:m_nodes].copy(),
              left_first=out_lf[:m_nodes].copy(), count=out_cnt[:m_nodes].copy(),
              prim_index=prim_index, depth=int(depth),
              sub_start=out_start[:m_nodes].copy(), sub_count=out_size[:m_nodes].copy())
    return bvh
