"""Structure of the wide BVH (mltcl/accel/wide.py) and its leaf blocks (host only)."""
from __future__ import annotations

import numpy as np
import pytest

from mltcl.accel import build_bvh, triangle_bounds
from mltcl.accel.wide import (BLOCK_MASK, LEAF_BIT, LEAF_COUNT_SHIFT, TRI_BLOCK, collapse_bvh, leaf_blocks,
                              wide_sah_cost)

NULL = 0xFFFFFFFF


def _soup(n, seed=0):
    rng = np.random.default_rng(seed)
    c = rng.uniform(-1, 1, (n, 1, 3))
    v = c + rng.normal(scale=0.03, size=(n, 3, 3))
    return triangle_bounds(v[:, 0], v[:, 1], v[:, 2])


def check_wide(bvh, wide, lo, hi):
    slot_block, slot_lane, n_blocks = leaf_blocks(bvh, wide, TRI_BLOCK)
    n = bvh.n_prims
    assert slot_block.shape == (n,) and (slot_lane < TRI_BLOCK).all()
    # every (block, lane) is used at most once
    assert len(np.unique(slot_block * TRI_BLOCK + slot_lane)) == n
    prim_of_slot = bvh.prim_index.astype(np.int64)
    covered = np.zeros(n, int)
    seen = np.zeros(wide.n_nodes, int)
    W = wide.width
    stack = [(0, 1)]   # (node, pushes so far + 1)
    worst = 0
    while stack:
        i, need = stack.pop()
        seen[i] += 1
        ch = wide.child[i]
        valid = ch != NULL
        k = int(valid.sum())
        assert k <= W
        b = wide.bounds[i]
        # empty slots have inverted boxes
        assert (b[0::2, ~valid] > b[1::2, ~valid]).all()
        for j in np.nonzero(valid)[0]:
            c = int(ch[j])
            blo, bhi = b[0::2, j].astype(np.float64), b[1::2, j].astype(np.float64)
            if c & LEAF_BIT:
                first, nb = c & BLOCK_MASK, ((c >> LEAF_COUNT_SHIFT) & 15) + 1
                slots = np.nonzero((slot_block >= first) & (slot_block < first + nb))[0]
                covered[slots] += 1
                p = prim_of_slot[slots]
                assert (blo <= lo[p]).all() and (bhi >= hi[p]).all()
                worst = max(worst, need + k - 1)
            else:
                cb = wide.bounds[c]
                cv = wide.child[c] != NULL
                assert (blo[:, None] <= cb[0::2, cv]).all() and (bhi[:, None] >= cb[1::2, cv]).all()
                stack.append((c, need + k - 1))
    assert (covered == 1).all()
    assert (seen == 1).all()
    assert worst <= wide.stack_need
    return n_blocks


@pytest.mark.parametrize("width", [4, 8])
@pytest.mark.parametrize("n", [1, 3, 5, 17, 2000])
def test_wide_collapse_covers_every_primitive_once(width, n):
    lo, hi = _soup(n, seed=n)
    bvh = build_bvh(lo, hi)
    wide = collapse_bvh(bvh, width)
    n_blocks = check_wide(bvh, wide, lo, hi)
    assert n_blocks >= (n + TRI_BLOCK - 1) // TRI_BLOCK
    assert wide_sah_cost(wide) > 0


@pytest.mark.parametrize("width", [4, 8])
def test_wide_tree_is_shallower_and_smaller(width):
    lo, hi = _soup(20000, seed=3)
    bvh = build_bvh(lo, hi)
    wide = collapse_bvh(bvh, width)
    check_wide(bvh, wide, lo, hi)
    inner = int((bvh.count == 0).sum())
    assert wide.n_nodes < 0.55 * inner
    assert wide.depth <= bvh.depth / 2


def test_wide_empty_tree():
    bvh = build_bvh(np.zeros((0, 3)), np.zeros((0, 3)))
    wide = collapse_bvh(bvh, 8)
    assert wide.n_nodes == 1 and (wide.child == NULL).all()
    _, _, n_blocks = leaf_blocks(bvh, wide, TRI_BLOCK)
    assert n_blocks == 0


def test_default_bvh_width_by_device_and_env(monkeypatch):
    from types import SimpleNamespace

    from mltcl.errors import ParameterError
    from mltcl.render_context import default_bvh_width
    monkeypatch.delenv("MLTCL_BVH_WIDTH", raising=False)
    assert default_bvh_width(SimpleNamespace(is_cpu=True)) == 8
    assert default_bvh_width(SimpleNamespace(is_cpu=False)) == 4
    monkeypatch.setenv("MLTCL_BVH_WIDTH", "2")
    assert default_bvh_width(SimpleNamespace(is_cpu=True)) == 2
    monkeypatch.setenv("MLTCL_BVH_WIDTH", "16")
    with pytest.raises(ParameterError, match="MLTCL_BVH_WIDTH must be 2, 4 or 8"):
        default_bvh_width(SimpleNamespace(is_cpu=True))


def test_packed_scene_defines_match_its_width():
    from mltcl.compile import compile_scene
    from mltcl.scene.types import Bsdf, Camera, Mesh, Scene
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float64)
    sc = Scene(camera=Camera(width=4, height=4), meshes=[Mesh("t", vertices=v, faces=np.array([[0, 1, 2]]))],
               bsdfs=[Bsdf("diffuse")])
    for w in (2, 4, 8):
        ps = compile_scene(sc, bvh_width=w)
        assert ps.kernel_defines() == {"MLT_HAS_MOTION": 0, "MLT_BVH_WIDTH": w}
    with pytest.raises(ValueError):
        compile_scene(sc, bvh_width=3)
