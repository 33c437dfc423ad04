"""Structural and query tests for the binned-SAH BVH builder (host only)."""
from __future__ import annotations

import numpy as np
import pytest

from mltcl.accel import MAX_DEPTH, build_bvh, sah_cost, triangle_bounds


# ----------------------------------------------------------------- helpers
def check_structure(bvh, bmin, bmax):
    n = bmin.shape[0]
    m = bvh.n_nodes
    assert bvh.bmin.dtype == np.float32 and bvh.bmax.dtype == np.float32
    assert bvh.left_first.dtype == np.uint32 and bvh.count.dtype == np.uint32
    assert bvh.prim_index.dtype == np.uint32
    assert bvh.bmin.shape == (m, 3) and bvh.bmax.shape == (m, 3)
    assert bvh.prim_index.shape == (n,)
    assert np.array_equal(np.sort(bvh.prim_index), np.arange(n))
    assert 1 <= bvh.depth <= MAX_DEPTH
    # walk the tree: every node reached exactly once, depth matches
    seen = np.zeros(m, int)
    covered = np.zeros(n, int)
    stack = [(0, 1)]
    max_d = 0
    lo64 = np.asarray(bmin, np.float64)
    hi64 = np.asarray(bmax, np.float64)
    while stack:
        i, d = stack.pop()
        seen[i] += 1
        max_d = max(max_d, d)
        c, lf = int(bvh.count[i]), int(bvh.left_first[i])
        if c > 0:
            p = bvh.prim_index[lf:lf + c]
            assert lf + c <= n
            covered[lf:lf + c] += 1
            assert np.all(bvh.bmin[i].astype(np.float64) <= lo64[p])
            assert np.all(bvh.bmax[i].astype(np.float64) >= hi64[p])
        else:
            assert lf + 1 < m
            for ch in (lf, lf + 1):
                assert np.all(bvh.bmin[i] <= bvh.bmin[ch])
                assert np.all(bvh.bmax[i] >= bvh.bmax[ch])
                stack.append((ch, d + 1))
    assert np.all(seen == 1)
    assert np.all(covered == 1)
    assert max_d == bvh.depth
    assert np.isclose(bvh.sah_cost, sah_cost(bvh))


def ray_box_hits(o, invd, lo, hi):
    """Vectorised slab test of one ray against boxes lo/hi (K, 3) -> bool (K,)."""
    with np.errstate(invalid="ignore"):
        t0 = (lo - o) * invd
        t1 = (hi - o) * invd
    t0 = np.nan_to_num(t0, nan=-np.inf)
    t1 = np.nan_to_num(t1, nan=np.inf)
    tn = np.minimum(t0, t1).max(axis=-1)
    tf = np.maximum(t0, t1).min(axis=-1)
    return (tn <= tf) & (tf >= 0)


def bvh_candidates(bvh, o, invd, leaf_cb=None):
    """Host traversal; returns the set of primitives in leaves whose box the ray hits."""
    out = set()
    if not ray_box_hits(o, invd, bvh.bmin[:1].astype(np.float64), bvh.bmax[:1].astype(np.float64))[0]:
        return out
    stack = [0]
    while stack:
        i = stack.pop()
        c, lf = int(bvh.count[i]), int(bvh.left_first[i])
        if c > 0:
            out.update(int(p) for p in bvh.prim_index[lf:lf + c])
            continue
        ch = np.array([lf, lf + 1])
        h = ray_box_hits(o, invd, bvh.bmin[ch].astype(np.float64), bvh.bmax[ch].astype(np.float64))
        stack.extend(int(x) for x in ch[h])
    return out


def random_rays(rng, k, center, radius):
    o = center + rng.normal(size=(k, 3)) * radius * 1.5
    tgt = center + rng.normal(size=(k, 3)) * radius * 0.3
    d = tgt - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return o, d


def check_ray_sets(bvh, bmin, bmax, rng, k=200):
    lo = np.asarray(bmin, np.float64)
    hi = np.asarray(bmax, np.float64)
    center = 0.5 * (lo.min(0) + hi.max(0))
    radius = float(np.linalg.norm(hi.max(0) - lo.min(0))) / 2 + 1e-3
    o, d = random_rays(rng, k, center, radius)
    # axis-parallel rays too (exercise inf / nan handling in the slab test)
    d[:10] = np.eye(3)[np.arange(10) % 3]
    n_hit = 0
    with np.errstate(divide="ignore"):
        invd = 1.0 / d
    for r in range(k):
        ref = set(np.flatnonzero(ray_box_hits(o[r], invd[r], lo, hi)).tolist())
        got = bvh_candidates(bvh, o[r], invd[r])
        assert ref <= got, f"ray {r}: BVH misses primitives {sorted(ref - got)[:5]}"
        # primitives the BVH reports beyond the reference must at least be in hit leaves;
        # the exact set of AABB hits after filtering equals the reference
        filt = {p for p in got if ray_box_hits(o[r], invd[r], lo[p:p + 1], hi[p:p + 1])[0]}
        assert filt == ref
        n_hit += bool(ref)
    assert n_hit > k // 10


def random_triangles(rng, n, scale=0.05):
    c = rng.random((n, 3))
    v0 = c + rng.normal(size=(n, 3)) * scale
    v1 = c + rng.normal(size=(n, 3)) * scale
    v2 = c + rng.normal(size=(n, 3)) * scale
    return v0, v1, v2


def moller_trumbore(o, d, v0, v1, v2):
    """Closest hit of one ray with triangles (K, 3) -> (t, index) or (inf, -1)."""
    e1 = v1 - v0
    e2 = v2 - v0
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - v0
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ d) * inv
    t = np.einsum("ij,ij->i", e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
    t = np.where(hit, t, np.inf)
    if not hit.any():
        return np.inf, -1
    i = int(np.argmin(t))
    return float(t[i]), i


def bvh_closest(bvh, o, d, v0, v1, v2):
    with np.errstate(divide="ignore"):
        invd = 1.0 / d
    best_t, best_i = np.inf, -1
    stack = [0]
    if not ray_box_hits(o, invd, bvh.bmin[:1].astype(np.float64), bvh.bmax[:1].astype(np.float64))[0]:
        return best_t, best_i
    while stack:
        i = stack.pop()
        c, lf = int(bvh.count[i]), int(bvh.left_first[i])
        if c > 0:
            p = bvh.prim_index[lf:lf + c].astype(np.int64)
            t, j = moller_trumbore(o, d, v0[p], v1[p], v2[p])
            if t < best_t:
                best_t, best_i = t, int(p[j])
            continue
        ch = np.array([lf, lf + 1])
        lo = bvh.bmin[ch].astype(np.float64)
        hi = bvh.bmax[ch].astype(np.float64)
        with np.errstate(invalid="ignore"):
            t0 = np.nan_to_num((lo - o) * invd, nan=-np.inf)
            t1 = np.nan_to_num((hi - o) * invd, nan=np.inf)
        tn = np.maximum(np.minimum(t0, t1).max(-1), 0)
        tf = np.maximum(t0, t1).min(-1)
        h = (tn <= tf) & (tn <= best_t)
        stack.extend(int(x) for x in ch[h])
    return best_t, best_i


def icosphere_tris(subdiv=3, flat=False):
    trimesh = pytest.importorskip("trimesh")
    m = trimesh.creation.icosphere(subdivisions=subdiv)
    v = np.array(m.vertices, dtype=np.float64)
    if flat:
        v[:, 2] = 0.25
    f = np.array(m.faces)
    return v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]


# ------------------------------------------------------------------- tests
def test_triangle_bounds():
    v0 = np.array([[0, 0, 0], [1, 2, 3.0]])
    v1 = np.array([[1, -1, 0], [0, 2, 3.0]])
    v2 = np.array([[0, 0, 5], [1, 1, 4.0]])
    lo, hi = triangle_bounds(v0, v1, v2)
    assert np.array_equal(lo, [[0, -1, 0], [0, 1, 3]])
    assert np.array_equal(hi, [[1, 0, 5], [1, 2, 4]])


@pytest.mark.parametrize("n", [2, 5, 17, 300, 5000])
def test_structure_random(n):
    rng = np.random.default_rng(n)
    lo, hi = triangle_bounds(*random_triangles(rng, n))
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    if n >= 300:
        assert bvh.sah_cost < n  # much better than a single leaf


def test_leaf_sizes_and_params():
    rng = np.random.default_rng(1)
    lo, hi = triangle_bounds(*random_triangles(rng, 2000))
    for ml, nb in [(1, 2), (2, 8), (4, 16), (8, 32)]:
        bvh = build_bvh(lo, hi, max_leaf=ml, n_bins=nb)
        check_structure(bvh, lo, hi)
        assert bvh.count.max() <= max(16, ml)
    with pytest.raises(ValueError):
        build_bvh(lo, hi, max_leaf=0)
    with pytest.raises(ValueError):
        build_bvh(lo[:, :2], hi[:, :2])
    bad = lo.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError):
        build_bvh(bad, hi)


def test_float32_conservative():
    # float64 bounds that are not representable in float32
    rng = np.random.default_rng(2)
    c = 1.0 + rng.random((500, 3)) * 1e-3
    lo, hi = c - 1e-9, c + 1e-9
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)


def test_empty():
    bvh = build_bvh(np.zeros((0, 3)), np.zeros((0, 3)))
    assert bvh.n_nodes == 1 and bvh.count[0] == 0 and bvh.left_first[0] == 0
    assert bvh.prim_index.shape == (0,)
    assert np.all(bvh.bmin[0] > bvh.bmax[0])  # inverted: no ray hits the root
    # A slab test that picks the near/far plane from the direction's sign (no
    # per-axis min/max swap) rejects the inverted root box for every ray.  A
    # test that swaps t0/t1 per axis would accept it, so such a kernel has to
    # skip traversal when the scene has no primitives (see mltcl.accel.bvh).
    rng = np.random.default_rng(0)
    o, d = random_rays(rng, 100, np.zeros(3), 10.0)
    lo, hi = bvh.bmin[0].astype(float), bvh.bmax[0].astype(float)
    for r in range(100):
        inv = 1.0 / d[r]
        near = np.where(inv >= 0, lo, hi)
        far = np.where(inv >= 0, hi, lo)
        tn = ((near - o[r]) * inv).max()
        tf = ((far - o[r]) * inv).min()
        assert not (tn <= tf and tf >= 0)


def test_single():
    lo = np.array([[0.0, 1.0, 2.0]])
    hi = np.array([[1.0, 2.0, 3.0]])
    bvh = build_bvh(lo, hi)
    assert bvh.n_nodes == 1 and bvh.count[0] == 1 and bvh.left_first[0] == 0
    assert bvh.depth == 1
    check_structure(bvh, lo, hi)


@pytest.mark.parametrize("n", [3, 16, 17, 1000, 20000])
def test_identical_primitives(n):
    lo = np.tile([[0.5, 0.5, 0.5]], (n, 1))
    hi = lo + 0.1
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    assert bvh.count.max() <= 16


def test_identical_points_zero_extent():
    lo = np.zeros((3000, 3))
    bvh = build_bvh(lo, lo.copy())
    check_structure(bvh, lo, lo)


def test_depth_bound_pathological():
    # exponentially spaced primitives: SAH alone would build a very deep chain
    n = 4000
    x = np.geomspace(1e-30, 1e30, n)
    lo = np.stack([x, np.zeros(n), np.zeros(n)], 1)
    hi = lo.copy()
    hi[:, 1:] = 1.0
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    assert bvh.depth <= MAX_DEPTH


def test_explicit_centroids():
    rng = np.random.default_rng(5)
    v0, v1, v2 = random_triangles(rng, 3000)
    lo, hi = triangle_bounds(v0, v1, v2)
    bvh = build_bvh(lo, hi, centroid=(v0 + v1 + v2) / 3)
    check_structure(bvh, lo, hi)


def test_ray_sets_random_triangles():
    rng = np.random.default_rng(10)
    lo, hi = triangle_bounds(*random_triangles(rng, 3000, scale=0.02))
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    check_ray_sets(bvh, lo, hi, rng)


def test_ray_sets_mesh():
    lo, hi = triangle_bounds(*icosphere_tris(3))
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    check_ray_sets(bvh, lo, hi, np.random.default_rng(11))


def test_ray_sets_planar_mesh():
    lo, hi = triangle_bounds(*icosphere_tris(3, flat=True))
    assert np.all(hi[:, 2] == lo[:, 2])  # zero extent along z
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    check_ray_sets(bvh, lo, hi, np.random.default_rng(12))


def test_closest_hit_triangles():
    rng = np.random.default_rng(20)
    v0, v1, v2 = random_triangles(rng, 2000, scale=0.03)
    lo, hi = triangle_bounds(v0, v1, v2)
    bvh = build_bvh(lo, hi)
    o, d = random_rays(rng, 500, np.full(3, 0.5), 0.9)
    n_hit = 0
    for r in range(500):
        t_ref, i_ref = moller_trumbore(o[r], d[r], v0, v1, v2)
        t, i = bvh_closest(bvh, o[r], d[r], v0, v1, v2)
        assert i == i_ref and (t == t_ref or np.isclose(t, t_ref))
        n_hit += i_ref >= 0
    assert n_hit > 100


def test_sah_quality_vs_median():
    # the SAH tree should be no worse than a balanced one on clustered input
    rng = np.random.default_rng(30)
    c = np.concatenate([rng.random((2000, 3)) * 0.1, 5 + rng.random((200, 3))])
    lo, hi = c - 0.005, c + 0.005
    bvh = build_bvh(lo, hi)
    check_structure(bvh, lo, hi)
    assert bvh.sah_cost < 0.25 * len(c)
