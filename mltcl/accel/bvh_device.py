"""Binned-SAH BVH build on an OpenCL device (kernels/accel/bvh_build.cl).

The same algorithm, parameters and node layout as the numpy builder (mltcl/accel/bvh.py,
whose module docstring is the specification): breadth-first, one launch per tree level,
every open node of the level one work-item that bins and partitions its own range of
primitives (compiled code instead of numpy passes over every primitive per level, about
10x faster on a 2-core CPU with PoCL). The host keeps only per-node bookkeeping:
from each level's split records it numbers the next level's nodes (breadth first, the left
child first, the two children adjacent), so the tree is the same on every run.

The two builders take the same decisions up to float rounding (the device computes areas
in float32 relative to the node box and the box centres as 0.5 lo + 0.5 hi in float32, the
numpy builder in float64), so near-ties may go the other way; their SAH costs agree to
0.1% or better (tests/unit/test_bvh_build_device.py, bench/bench_build.py).

Device memory: about 250 bytes per primitive while building (primitive boxes twice, node
boxes, per-level records), freed before it returns.
"""
from __future__ import annotations

import os

import numpy as np
import pyopencl as cl

from mltcl.accel.bvh import MAX_DEPTH, Bvh, empty_bvh, build_bvh, column_max, column_min, prepare_bounds
from mltcl.device import program as P
from mltcl.device.kernel_args import BVH_BUILD_LEVEL
from mltcl.errors import MltclError, ParameterError

__all__ = ["build_bvh_device", "build_bvh_auto", "build_program", "device_builds", "DEVICE_BUILD_MIN_PRIMS", "DEVICE_BUILD_MIN_PRIMS_UNCACHED",
           "BUILDERS"]

#: below this many primitives the numpy builder is as fast (and needs no build kernel)
DEVICE_BUILD_MIN_PRIMS = 20_000
#: the same while the build kernel is not in mltcl's kernel cache: compiling it takes ~3 s
#: on a 2-core CPU with PoCL, about what numpy takes for this many primitives
DEVICE_BUILD_MIN_PRIMS_UNCACHED = 300_000
#: $MLTCL_BVH_BUILDER values
BUILDERS = ("auto", "host", "device")

_SPLIT_LEAF = 0
ENTRY = "accel/bvh_build.cl"


def _float4(xyz: np.ndarray, w_bits: np.ndarray | None = None) -> np.ndarray:
    out = np.zeros((xyz.shape[0], 4), np.float32)
    out[:, :3] = xyz
    if w_bits is not None:
        out.view(np.uint32)[:, 3] = w_bits
    return out


#: CPU: work-items per level at most (each takes every n-th open node)
CPU_ITEMS = 1024


def launch_shape(n_open: int, device):
    """(work-items, local size) for a level. CPU: one work-item per work-group, so that the
    few wide nodes near the root run on cores of their own, and one work-group function for
    PoCL to compile (a second local size costs ~1 s more on a cold kernel cache); at most
    CPU_ITEMS work-items, each looping over nodes, since PoCL's per-group overhead is as
    much as a small node's work. GPU: a work-item per node, groups of 64 once a level has
    enough nodes."""
    if not getattr(device, "is_gpu", False):
        return min(n_open, CPU_ITEMS), 1
    return n_open, (1 if n_open < 1024 else 64)


def build_bvh_device(device, bmin, bmax, max_leaf: int = 4, n_bins: int = 16,
                     max_sah_leaf: int = 16) -> Bvh:
    """:func:`mltcl.accel.bvh.build_bvh` on ``device`` (an mltcl Device): same arguments
    (the split points are the box centres), same :class:`Bvh`. ``n_bins`` is a
    compile-time constant of the build kernel."""
    prepared = prepare_bounds(bmin, bmax, max_leaf, n_bins)
    if prepared is None:
        return empty_bvh()
    lo32, hi32 = prepared
    n = lo32.shape[0]
    max_leaf = int(max_leaf)
    max_sah_leaf = max(int(max_sah_leaf), max_leaf)
    kernel = cl.Kernel(device.build(*build_program(n_bins)), BVH_BUILD_LEVEL.name)
    q = device.queue

    src = [device.buffer(_float4(lo32, np.arange(n, dtype=np.uint32)), writable=True),
           device.buffer(_float4(hi32), writable=True)]
    dst = [device.empty(16 * n) for _ in range(2)]
    max_nodes = 2 * n - 1
    node_lo = device.empty(16 * max_nodes)
    node_hi = device.empty(16 * max_nodes)
    prim_index_buf = device.empty(4 * n)
    # a level has at most max_open nodes (children of nodes above max_leaf primitives)
    max_open = max(1, 2 * (n // (max_leaf + 1)))
    open_bufs = [device.empty(4 * max_open, writable=False) for _ in range(4)]
    split_out = device.empty(8 * max_open)
    root_rec = np.zeros((4, 4), np.float32)
    cent = np.float32(0.5) * lo32 + np.float32(0.5) * hi32     # the kernel's centre()
    root_rec[:, :3] = [column_min(lo32), column_max(hi32), column_min(cent), column_max(cent)]
    del cent
    recs = [device.empty(128 * max_open), device.empty(128 * max_open)]
    device.write(recs[0], root_rec)

    out_lf = np.zeros(max_nodes, np.uint32)
    out_cnt = np.zeros(max_nodes, np.uint32)
    sub_start = np.zeros(max_nodes, np.int64)
    sub_count = np.zeros(max_nodes, np.int64)
    start = np.zeros(1, np.uint32)
    count = np.array([n], np.uint32)
    nid = np.zeros(1, np.uint32)
    rec_of = np.zeros(1, np.uint32)
    next_id, level, depth = 1, 0, 1
    while count.size:
        K = count.size
        for buf, arr in zip(open_bufs, (start, count, nid, rec_of)):
            cl.enqueue_copy(q, buf, arr)
        items, ls = launch_shape(K, device)
        device.launch(kernel, items, *BVH_BUILD_LEVEL.bind(
            lo=src[0], hi=src[1], open_start=open_bufs[0], open_count=open_bufs[1],
            open_id=open_bufs[2], open_rec=open_bufs[3], n_open=K, rec=recs[0], level=level,
            max_leaf=max_leaf, max_sah_leaf=max_sah_leaf, max_depth=MAX_DEPTH, node_lo=node_lo,
            node_hi=node_hi, prim_index=prim_index_buf, split_out=split_out, dst_lo=dst[0],
            dst_hi=dst[1], child_rec=recs[1]), local_size=ls)
        split = np.empty((K, 2), np.uint32)
        cl.enqueue_copy(q, split, split_out)          # blocking: this level's decisions
        internal = split[:, 0] != _SPLIT_LEAF
        sub_start[nid] = start
        sub_count[nid] = count
        leaf_ids = nid[~internal]
        out_cnt[leaf_ids] = count[~internal]
        out_lf[leaf_ids] = start[~internal]
        if leaf_ids.size:
            depth = max(depth, level + 1)
        n_int = int(internal.sum())
        if n_int == 0:
            break
        child_base = next_id + 2 * np.arange(n_int, dtype=np.uint32)
        out_lf[nid[internal]] = child_base
        next_id += 2 * n_int
        s_i, c_i, n_l = start[internal], count[internal], split[internal, 1]
        g_i = 2 * np.flatnonzero(internal).astype(np.uint32)
        start, count, nid, rec_of = (np.empty(2 * n_int, np.uint32) for _ in range(4))
        start[0::2], start[1::2] = s_i, s_i + n_l
        count[0::2], count[1::2] = n_l, c_i - n_l
        nid[0::2], nid[1::2] = child_base, child_base + 1
        rec_of[0::2], rec_of[1::2] = g_i, g_i + 1
        # the split nodes' ranges are in dst now; leaves' ranges are final (prim_index)
        src, dst = dst, src
        recs.reverse()
        level += 1

    m = next_id
    lo4 = np.empty((m, 4), np.float32)
    hi4 = np.empty((m, 4), np.float32)
    prim_index = np.empty(n, np.uint32)
    cl.enqueue_copy(q, lo4, node_lo)
    cl.enqueue_copy(q, hi4, node_hi)
    cl.enqueue_copy(q, prim_index, prim_index_buf)
    for b in src + dst + recs + open_bufs + [node_lo, node_hi, prim_index_buf, split_out]:
        b.release()
    bvh = Bvh(bmin=np.ascontiguousarray(lo4[:, :3]), bmax=np.ascontiguousarray(hi4[:, :3]),
              left_first=out_lf[:m].copy(), count=out_cnt[:m].copy(), prim_index=prim_index,
              depth=int(depth), sub_start=sub_start[:m], sub_count=sub_count[:m])
    return bvh


def build_program(n_bins: int = 16) -> tuple:
    """(entry files, defines) of the build kernel's program for ``n_bins`` SAH bins."""
    return [ENTRY], {"MLT_BUILD_BINS": int(n_bins)}


def builder_choice() -> str:
    """``$MLTCL_BVH_BUILDER``: auto (the default), host or device."""
    v = os.environ.get("MLTCL_BVH_BUILDER", "").strip().lower() or "auto"
    if v not in BUILDERS:
        raise ParameterError(f"MLTCL_BVH_BUILDER must be one of {', '.join(BUILDERS)}, got {v!r}")
    return v


def kernel_cached(device) -> bool:
    """Whether the build kernel for ``device`` is in mltcl's kernel cache."""
    entry_files, defines = build_program()
    return P.is_cached(device, P.assemble(entry_files), P.make_options(defines))


def device_builds(n: int, device) -> bool:
    """Whether build_bvh_auto builds the BVH of ``n`` primitives on ``device`` (None: no
    device)."""
    choice = builder_choice()
    auto = choice == "auto" and n >= DEVICE_BUILD_MIN_PRIMS and (
        n >= DEVICE_BUILD_MIN_PRIMS_UNCACHED or kernel_cached(device))
    return device is not None and (choice == "device" or auto)


def build_bvh_auto(bmin, bmax, device=None) -> Bvh:
    """The scene compiler's build: on ``device`` when there is one and the scene has at
    least DEVICE_BUILD_MIN_PRIMS primitives (DEVICE_BUILD_MIN_PRIMS_UNCACHED while the
    build kernel still has to be compiled), else the numpy builder. ``$MLTCL_BVH_BUILDER``
    = host / device forces one."""
    if device_builds(int(np.shape(bmin)[0]), device):
        try:
            return build_bvh_device(device, bmin, bmax)
        except MltclError as e:   # a device or kernel build error: say how to avoid the device
            raise type(e)(f"{e} (while building the BVH on the device; MLTCL_BVH_BUILDER=host builds it "
                          f"with numpy)") from e
    return build_bvh(bmin, bmax)
