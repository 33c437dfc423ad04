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
* a leaf is one binary subtree (a binary leaf, or a small merged subtree): its primitives,
  one contiguous run of prim_index, fill ``ceil(count / block)`` blocks in order (at most 16
  blocks: builder leaves have at most ``max_sah_leaf`` = 16 primitives, merged subtrees too).

Collapse (Wald et al. 2008, "Getting rid of packets"; Embree's BVH8 builder): each wide node
starts from its binary node's two children and repeatedly opens the inner child with the
largest surface area until it has ``width`` children or only leaves; all wide nodes of a
level are collapsed at once. Before that, a bottom-up SAH pass (merge_small_subtrees) turns
binary subtrees of up to 16 primitives into single leaves where testing their blocks is
cheaper than keeping the split.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mltcl.accel.bvh import Bvh
from mltcl.device.constants import NULL
from mltcl.device.layout import BLOCK_MASK, LEAF_BIT, LEAF_COUNT_SHIFT, MAX_LEAF_BLOCKS, TRI_BLOCK

__all__ = ["WideBvh", "collapse_bvh", "leaf_blocks", "wide_sah_cost", "LEAF_BIT", "BLOCK_MASK",
           "LEAF_COUNT_SHIFT", "MAX_LEAF_BLOCKS", "TRI_BLOCK"]

NULL_INDEX = NULL["NULL_INDEX"]
_BIG = np.float32(1e30)


@dataclass
class WideBvh:
    width: int
    bounds: np.ndarray      # (M, 6, width) float32: rows min_x, max_x, min_y, max_y, min_z, max_z
    child: np.ndarray       # (M, width) uint32 (leaf children still name *binary* leaf nodes, see leaf_ref)
    leaf_ref: np.ndarray    # (M, width) int64: binary leaf node of a leaf slot, else -1
    stack_need: int         # traversal stack entries that always suffice (pushes along any path + 1)
    depth: int              # wide nodes on the longest root-to-leaf path
    leaf_start: np.ndarray  # per binary node: first prim_index slot of its subtree
    leaf_count: np.ndarray  # per binary node: primitives in its subtree

    @property
    def n_nodes(self) -> int:
        return int(self.child.shape[0])


def _area(lo, hi):
    d = np.maximum(hi.astype(np.float64) - lo, 0.0)
    return 2.0 * (d[..., 0] * d[..., 1] + d[..., 1] * d[..., 2] + d[..., 2] * d[..., 0])


def subtree_ranges(bvh: Bvh):
    """(first prim_index slot, primitive count) of every binary node's subtree: a subtree's
    primitives are contiguous in prim_index (the builder lays children out left, right)."""
    if bvh.sub_start is not None and bvh.sub_count is not None:
        return bvh.sub_start, bvh.sub_count
    lf = bvh.left_first.astype(np.int64)
    if bvh.n_prims == 0:
        return np.zeros(bvh.n_nodes, np.int64), np.zeros(bvh.n_nodes, np.int64)
    inner = bvh.count == 0
    lo = np.arange(bvh.n_nodes)
    hi = lo.copy()
    for _ in range(bvh.depth + 1):        # pointer jumping to the leftmost / rightmost leaf
        m = inner[lo]
        if not m.any():
            break
        lo[m] = lf[lo[m]]
    for _ in range(bvh.depth + 1):
        m = inner[hi]
        if not m.any():
            break
        hi[m] = lf[hi[m]] + 1
    start = lf[lo]
    end = lf[hi] + bvh.count[hi].astype(np.int64)
    return start, end - start


def _node_levels(bvh: Bvh) -> list:
    """Binary node ids per level, root first."""
    lf = bvh.left_first.astype(np.int64)
    out = []
    cur = np.zeros(1, np.int64)
    while cur.size:
        out.append(cur)
        inner = cur[bvh.count[cur] == 0] if bvh.n_prims else np.zeros(0, np.int64)
        cur = np.concatenate([lf[inner], lf[inner] + 1]) if inner.size else np.zeros(0, np.int64)
    return out


def merge_small_subtrees(bvh: Bvh, block: int, node_cost: float, max_prims: int,
                         area: np.ndarray | None = None) -> np.ndarray:
    """Which binary nodes end a wide-tree path as one leaf: bottom-up SAH choice between
    testing a subtree of at most ``max_prims`` primitives as one run of ceil(n / block)
    blocks and keeping its split (``node_cost`` per binary inner node, relative to a block
    test). Binary leaves are always leaves; the root never merges. ``area``: the nodes'
    box areas, where the caller has them."""
    lf = bvh.left_first.astype(np.int64)
    _, sub_count = subtree_ranges(bvh)
    area = _area(bvh.bmin, bvh.bmax) if area is None else area
    blocks = (sub_count + block - 1) // block
    best = np.zeros(bvh.n_nodes)
    merge = bvh.count > 0
    for ids in reversed(_node_levels(bvh)):
        leaf = bvh.count[ids] > 0
        li = ids[leaf]
        best[li] = area[li] * blocks[li]
        ii = ids[~leaf]
        if ii.size:
            keep = area[ii] * node_cost + best[lf[ii]] + best[lf[ii] + 1]
            as_leaf = np.where(sub_count[ii] <= max_prims, area[ii] * blocks[ii], np.inf)
            m = as_leaf <= keep
            best[ii] = np.where(m, as_leaf, keep)
            merge[ii[m]] = True
    if bvh.n_nodes:
        merge[0] = bvh.count[0] > 0
    return merge


#: SAH merge of small subtrees into one leaf: cost of a binary split relative to one block
#: test. Measured on PoCL (bench_traverse rays on ajar and an 82k-triangle icosphere): 0 to
#: 0.6 trace within noise of each other, 1.0 is 20-40% slower on ajar; 0.5 merges the soups
#: of tiny triangles (many two-leaf nodes) and leaves meshes almost as they are.
MERGE_NODE_COST = 0.5


def collapse_bvh(bvh: Bvh, width: int, node_cost: float | None = None) -> WideBvh:
    """Collapse ``bvh`` into a ``width``-wide tree; small subtrees become one leaf where the
    SAH says so (merge_small_subtrees); leaf slots name the binary node."""
    W = int(width)
    if W < 2:
        raise ValueError("width must be >= 2")
    if node_cost is None:
        node_cost = MERGE_NODE_COST
    lf = bvh.left_first.astype(np.int64)
    sub_start, sub_count = subtree_ranges(bvh)
    area = _area(bvh.bmin, bvh.bmax)
    is_leaf = merge_small_subtrees(bvh, TRI_BLOCK, node_cost, 4 * TRI_BLOCK, area) if bvh.n_prims else bvh.count > 0
    empty = bvh.n_prims == 0

    # a child slot's claim to be opened next: its box area if it is an inner node, else -1
    # (one entry more, -1, for the empty slots' index -1)
    grow_score = np.append(np.where(is_leaf, -1.0, area), -1.0)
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
            score = grow_score[C]               # -1: an empty slot (C = -1: the last entry) or a leaf
            if not (score >= 0.0).any():
                break
            j = np.argmax(score, axis=1)
            grow = score[rows, j] >= 0.0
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
    # the binary boxes with one inverted box more, for the empty slots' index -1
    box_lo = np.concatenate([bvh.bmin.astype(np.float32), np.full((1, 3), _BIG, np.float32)])
    box_hi = np.concatenate([bvh.bmax.astype(np.float32), np.full((1, 3), -_BIG, np.float32)])
    for li, (C, n) in enumerate(levels):
        ids = slice(first_id[li], first_id[li + 1])    # a level's wide nodes are consecutive
        valid = C >= 0
        cc = np.maximum(C, 0)
        lo, hi = np.take(box_lo, C, axis=0), np.take(box_hi, C, axis=0)            # (K, W, 3)
        bounds[ids, 0::2, :] = lo.transpose(0, 2, 1)
        bounds[ids, 1::2, :] = hi.transpose(0, 2, 1)
        leaf = valid & is_leaf[cc]
        inner = valid & ~leaf
        leaf_ref[ids][leaf] = C[leaf]
        # inner children become the next level's nodes, in row-major order
        nxt = first_id[li + 1] + np.arange(int(inner.sum()))
        child[ids][inner] = nxt.astype(np.uint32)
        kids[ids] = n
    # leaf slots get LEAF_BIT now; leaf_blocks() fills in block ranges
    child[leaf_ref >= 0] = LEAF_BIT

    # stack bound: pushes along a root-to-leaf path (each node: its children - 1), + 1
    need = np.zeros(M, np.int64)
    for li in range(len(levels) - 1, -1, -1):
        K = levels[li][0].shape[0]
        ids = slice(first_id[li], first_id[li + 1])
        ch = child[ids].astype(np.int64)
        inner = (ch != NULL_INDEX) & (ch < LEAF_BIT)
        sub = np.where(inner, need[np.where(inner, ch, 0)], 0).max(axis=1) if K else np.zeros(0, np.int64)
        need[ids] = np.maximum(kids[ids] - 1, 0) + sub
    stack_need = int(need[0]) + 1 if M else 1
    return WideBvh(width=W, bounds=bounds, child=child, leaf_ref=leaf_ref,
                   stack_need=stack_need, depth=len(levels), leaf_start=sub_start, leaf_count=sub_count)


def leaf_blocks(bvh: Bvh, wide: WideBvh, block: int):
    """Block layout of the leaves: fills the block ranges into ``wide.child`` and returns
    ``slot_block, slot_lane`` (for every prim_index slot, the block and lane it goes to) and
    the number of blocks. A leaf's primitives are one contiguous run of prim_index."""
    n = bvh.n_prims
    m = wide.leaf_ref >= 0
    leaves = wide.leaf_ref[m]
    start = wide.leaf_start[leaves]
    cnt = wide.leaf_count[leaves]
    order = np.argsort(start, kind="stable")       # leaves in prim_index order
    leaves, start, cnt = leaves[order], start[order], cnt[order]
    if leaves.size and (np.sum(cnt) != n or np.any(start != np.concatenate([[0], np.cumsum(cnt)[:-1]]))):
        raise AssertionError("wide leaves do not tile prim_index")
    nb = (cnt + block - 1) // block
    if nb.size and nb.max() > MAX_LEAF_BLOCKS:
        raise ValueError(f"a leaf has {int(cnt.max())} primitives, more than {MAX_LEAF_BLOCKS} blocks")
    first = np.zeros(leaves.size, np.int64)
    np.cumsum(nb[:-1], out=first[1:])
    n_blocks = int(nb.sum())
    if n_blocks > BLOCK_MASK:
        raise ValueError("too many leaf blocks for the wide BVH encoding")
    code = np.zeros(bvh.n_nodes, np.int64)
    code[leaves] = LEAF_BIT | ((nb - 1) << LEAF_COUNT_SHIFT) | first
    wide.child[m] = code[wide.leaf_ref[m]].astype(np.uint32)
    rank = np.arange(n, dtype=np.int64) - np.repeat(start, cnt) if n else np.zeros(0, np.int64)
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
