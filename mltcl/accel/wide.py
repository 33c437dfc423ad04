"""Collapse a binary BVH (mltcl.accel.bvh) into a W-wide BVH and pack its leaves into
SoA primitive blocks (host side, vectorised numpy; no OpenCL here).

Wide tree (kernels/geometry/bvh_wide.h relies on it exactly)
-------------------------------------------------------------
* wide node 0 is the root; it is always an inner node (a binary root leaf becomes a root
  with one leaf child; an empty tree a root with no children);
* every wide node has up to ``width`` children; child slot ``k`` of node ``i`` has the box
  ``bounds[i, 2a, k]`` (min along axis a) .. ``bounds[i, 2a + 1, k]`` (max);
  empty slots have ``child = NULL_INDEX`` and the inverted box (+1e30, -1e30);
* ``child < 2**31``: an inner wide node; ``child >= 2**31``: a leaf,
  ``child & 0x07FFFFFF`` its first block and ``(child >> 27) & 15`` its block count - 1;
* a leaf is one binary leaf: its ``count`` primitives fill ``ceil(count / block)`` blocks in
  prim_index order (so a leaf has at most 16 blocks: the builder caps leaves at
  ``max_sah_leaf`` primitives).

Collapse (Wald et al. 2008, "Getting rid of packets"; Embree's BVH8 builder): each wide node
starts from its binary node's two children and repeatedly opens the inner child with the
largest surface area until it has ``width`` children or only leaves; all wide nodes of a
level are collapsed at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mltcl.accel.bvh import Bvh

__all__ = ["WideBvh", "collapse_bvh", "leaf_blocks", "wide_sah_cost", "LEAF_BIT", "BLOCK_MASK",
           "LEAF_COUNT_SHIFT", "MAX_LEAF_BLOCKS", "TRI_BLOCK"]

NULL_INDEX = 0xFFFFFFFF
#: wide child encoding (mltcl/device/layout.py writes these into kernels/common/types.h)
LEAF_BIT = 0x80000000
BLOCK_MASK = 0x07FFFFFF
LEAF_COUNT_SHIFT = 27
MAX_LEAF_BLOCKS = 16
#: primitives per leaf block (one float4 test per block)
TRI_BLOCK = 4
_BIG = np.float32(1e30)


@dataclass
class WideBvh:
    width: int
    bounds: np.ndarray      # (M, 6, width) float32: rows min_x, max_x, min_y, max_y, min_z, max_z
    child: np.ndarray       # (M, width) uint32 (leaf children still name *binary* leaf nodes, see leaf_ref)
    leaf_ref: np.ndarray    # (M, width) int64: binary leaf node of a leaf slot, else -1
    stack_need: int         # traversal stack entries that always suffice (pushes along any path + 1)
    depth: int              # wide nodes on the longest root-to-leaf path

    @property
    def n_nodes(self) -> int:
        return int(self.child.shape[0])


def _area(lo, hi):
    d = np.maximum(hi.astype(np.float64) - lo, 0.0)
    return 2.0 * (d[..., 0] * d[..., 1] + d[..., 1] * d[..., 2] + d[..., 2] * d[..., 0])


def collapse_bvh(bvh: Bvh, width: int) -> WideBvh:
    """Collapse ``bvh`` into a ``width``-wide tree (leaf slots refer to binary leaves)."""
    W = int(width)
    if W < 2:
        raise ValueError("width must be >= 2")
    lf = bvh.left_first.astype(np.int64)
    is_leaf = bvh.count > 0
    area = _area(bvh.bmin, bvh.bmax)
    empty = bvh.n_prims == 0

    frontier = np.zeros(1, np.int64)             # binary nodes that become wide nodes (this level)
    levels = []                                  # per level: (binary children (K, W), count (K,))
    while frontier.size:
        K = frontier.size
        C = np.full((K, W), -1, np.int64)
        n = np.zeros(K, np.int64)
        root_leaf = is_leaf[frontier]
        # a binary leaf as frontier can only be the root: one leaf child
        C[root_leaf, 0] = frontier[root_leaf]
        n[root_leaf] = 1
        inner = ~root_leaf
        C[inner, 0] = lf[frontier[inner]]
        C[inner, 1] = lf[frontier[inner]] + 1
        n[inner] = 2
        if empty:
            C[:] = -1
            n[:] = 0
        rows = np.arange(K)
        for _ in range(W - 2):
            valid = C >= 0
            cand = valid & ~is_leaf[np.maximum(C, 0)]
            if not cand.any():
                break
            score = np.where(cand, area[np.maximum(C, 0)], -1.0)
            j = np.argmax(score, axis=1)
            grow = cand[rows, j]
            r = rows[grow]
            jj = j[grow]
            c = C[r, jj]
            C[r, jj] = lf[c]
            C[r, n[r]] = lf[c] + 1
            n[r] += 1
        levels.append((C, n))
        inner_child = (C >= 0) & ~is_leaf[np.maximum(C, 0)]
        frontier = C[inner_child]

    # wide node ids: breadth-first, level by level, row-major inside a level
    counts = [lv[0].shape[0] for lv in levels]
    first_id = np.concatenate([[0], np.cumsum(counts)])
    M = int(first_id[-1])
    bounds = np.empty((M, 6, W), np.float32)
    bounds[:, 0::2, :] = _BIG
    bounds[:, 1::2, :] = -_BIG
    child = np.full((M, W), NULL_INDEX, np.uint32)
    leaf_ref = np.full((M, W), -1, np.int64)
    kids = np.zeros(M, np.int64)
    for li, (C, n) in enumerate(levels):
        K = C.shape[0]
        ids = first_id[li] + np.arange(K)
        valid = C >= 0
        cc = np.maximum(C, 0)
        lo, hi = bvh.bmin[cc], bvh.bmax[cc]            # (K, W, 3)
        for a in range(3):
            bounds[ids, 2 * a, :] = np.where(valid, lo[..., a], _BIG)
            bounds[ids, 2 * a + 1, :] = np.where(valid, hi[..., a], -_BIG)
        leaf = valid & is_leaf[cc]
        inner = valid & ~leaf
        leaf_ref[ids[:, None].repeat(W, 1)[leaf], np.nonzero(leaf)[1]] = C[leaf]
        # inner children become the next level's nodes, in row-major order
        nxt = first_id[li + 1] + np.arange(int(inner.sum()))
        ch = child[ids]
        ch[inner] = nxt.astype(np.uint32)
        child[ids] = ch
        kids[ids] = n
    # leaf slots get LEAF_BIT now; leaf_blocks() fills in block ranges
    child[leaf_ref >= 0] = LEAF_BIT

    # stack bound: pushes along a root-to-leaf path (each node: its children - 1), + 1
    need = np.zeros(M, np.int64)
    for li in range(len(levels) - 1, -1, -1):
        K = levels[li][0].shape[0]
        ids = first_id[li] + np.arange(K)
        ch = child[ids].astype(np.int64)
        inner = (ch != NULL_INDEX) & (ch < LEAF_BIT)
        sub = np.where(inner, need[np.where(inner, ch, 0)], 0).max(axis=1) if K else np.zeros(0, np.int64)
        need[ids] = np.maximum(kids[ids] - 1, 0) + sub
    stack_need = int(need[0]) + 1 if M else 1
    return WideBvh(width=W, bounds=bounds, child=child, leaf_ref=leaf_ref,
                   stack_need=stack_need, depth=len(levels))


def leaf_blocks(bvh: Bvh, wide: WideBvh, block: int):
    """Block layout of the leaves: fills the block ranges into ``wide.child`` and returns
    ``slot_block, slot_lane`` (for every prim_index slot, the block and lane it goes to) and
    the number of blocks."""
    n = bvh.n_prims
    leaves = np.flatnonzero(bvh.count > 0)
    cnt = bvh.count[leaves].astype(np.int64)
    nb = (cnt + block - 1) // block
    if nb.size and nb.max() > MAX_LEAF_BLOCKS:
        raise ValueError(f"a leaf has {int(cnt.max())} primitives, more than {MAX_LEAF_BLOCKS} blocks")
    order = np.argsort(bvh.left_first[leaves], kind="stable")   # leaves in prim_index order
    leaves, cnt, nb = leaves[order], cnt[order], nb[order]
    first = np.zeros(leaves.size, np.int64)
    np.cumsum(nb[:-1], out=first[1:])
    n_blocks = int(nb.sum())
    if n_blocks > BLOCK_MASK:
        raise ValueError("too many leaf blocks for the wide BVH encoding")
    code = np.zeros(bvh.n_nodes, np.int64)
    code[leaves] = LEAF_BIT | ((nb - 1) << LEAF_COUNT_SHIFT) | first
    m = wide.leaf_ref >= 0
    wide.child[m] = code[wide.leaf_ref[m]].astype(np.uint32)
    # slots: leaf ranges tile [0, n) in order
    slot_start = np.repeat(bvh.left_first[leaves].astype(np.int64), cnt)
    rank = np.arange(n, dtype=np.int64) - slot_start if n else np.zeros(0, np.int64)
    slot_block = np.repeat(first, cnt) + rank // block
    slot_lane = rank % block
    return slot_block, slot_lane, n_blocks


def wide_sah_cost(wide: WideBvh, n_blocks_of_slot=None) -> float:
    """SAH cost of the wide tree relative to the root box: each wide node visited costs 1
    (one SIMD box test of all children), each leaf block 1 (one SIMD primitive test)."""
    b = wide.bounds.astype(np.float64)
    valid = wide.child != NULL_INDEX
    if not valid.any():
        return 0.0
    lo = np.stack([b[:, 0], b[:, 2], b[:, 4]], axis=-1)
    hi = np.stack([b[:, 1], b[:, 3], b[:, 5]], axis=-1)
    a = np.where(valid, _area(lo, hi), 0.0)                  # (M, W) child areas
    root = a[0][valid[0]]
    rlo = lo[0][valid[0]].min(axis=0)
    rhi = hi[0][valid[0]].max(axis=0)
    a_root = float(_area(rlo, rhi))
    if not a_root > 0:
        a_root = 1.0
        a = np.where(valid, 1.0, 0.0)
    inner = valid & (wide.child < LEAF_BIT)
    leaf = valid & (wide.child >= LEAF_BIT)
    nblk = ((wide.child.astype(np.int64) >> LEAF_COUNT_SHIFT) & (MAX_LEAF_BLOCKS - 1)) + 1
    del root
    return float(1.0 + (a[inner].sum() + (a * nblk)[leaf].sum()) / a_root)
