"""The device BVH builder (mltcl/accel/bvh_device.py, kernels/accel/bvh_build.cl): the same
structure checks and ray-set queries as the numpy builder's tests, the same trees (SAH
cost equal to the numpy builder's), and the builder choice (MLTCL_BVH_BUILDER)."""
from __future__ import annotations

import numpy as np
import pytest

from mltcl.accel import MAX_DEPTH, build_bvh, triangle_bounds
from mltcl.accel.bvh_device import DEVICE_BUILD_MIN_PRIMS, build_bvh_auto, build_bvh_device
from mltcl.accel.wide import subtree_ranges
from mltcl.errors import DeviceMemoryError, ParameterError

from test_bvh_build import check_ray_sets, check_structure, icosphere_tris, random_triangles


def leaf_sets(bvh):
    """Each leaf's primitives (as a sorted tuple), leaves in node order."""
    return [tuple(sorted(bvh.prim_index[lf:lf + c].tolist()))
            for lf, c in zip(bvh.left_first.astype(int), bvh.count.astype(int)) if c > 0]


def same_quality(dev_bvh, host_bvh, rel=1e-3):
    """Same algorithm, same decisions up to float rounding of areas and centroids."""
    assert dev_bvh.sah_cost == pytest.approx(host_bvh.sah_cost, rel=rel)


@pytest.mark.parametrize("n", [2, 5, 17, 300, 5000, 60000])
def test_structure_and_sah_random(device, n):
    rng = np.random.default_rng(n)
    lo, hi = triangle_bounds(*random_triangles(rng, n))
    bvh = build_bvh_device(device, lo, hi)
    check_structure(bvh, lo, hi)
    host = build_bvh(lo, hi)
    same_quality(bvh, host)
    # the same decisions but for near-ties of float32 (device) and float64 (numpy) costs:
    # almost every leaf holds the same primitives
    dev_leaves, host_leaves = set(leaf_sets(bvh)), set(leaf_sets(host))
    assert len(dev_leaves & host_leaves) >= 0.97 * len(host_leaves)
    if n <= 300:
        assert dev_leaves == host_leaves and bvh.depth == host.depth


def test_mesh_with_ties(device):
    """A closed mesh: many centroids on bin boundaries and equal costs."""
    lo, hi = triangle_bounds(*icosphere_tris(5))
    bvh = build_bvh_device(device, lo, hi)
    check_structure(bvh, lo, hi)
    same_quality(bvh, build_bvh(lo, hi))
    check_ray_sets(bvh, lo, hi, np.random.default_rng(3))


def test_planar_mesh(device):
    lo, hi = triangle_bounds(*icosphere_tris(3, flat=True))
    bvh = build_bvh_device(device, lo, hi)
    check_structure(bvh, lo, hi)
    same_quality(bvh, build_bvh(lo, hi))


def test_ray_sets_random_triangles(device):
    rng = np.random.default_rng(4)
    lo, hi = triangle_bounds(*random_triangles(rng, 3000))
    check_ray_sets(build_bvh_device(device, lo, hi), lo, hi, rng)


@pytest.mark.parametrize("max_leaf,n_bins,max_sah_leaf", [(1, 2, 1), (2, 8, 16), (4, 16, 16), (8, 32, 8)])
def test_parameters(device, max_leaf, n_bins, max_sah_leaf):
    rng = np.random.default_rng(1)
    lo, hi = triangle_bounds(*random_triangles(rng, 2000))
    bvh = build_bvh_device(device, lo, hi, max_leaf=max_leaf, n_bins=n_bins, max_sah_leaf=max_sah_leaf)
    check_structure(bvh, lo, hi)
    assert bvh.count.max() <= max(max_sah_leaf, max_leaf)
    same_quality(bvh, build_bvh(lo, hi, max_leaf=max_leaf, n_bins=n_bins, max_sah_leaf=max_sah_leaf))


def test_bad_input(device):
    lo = np.zeros((10, 3))
    with pytest.raises(ValueError):
        build_bvh_device(device, lo, lo, max_leaf=0)
    with pytest.raises(ValueError):
        build_bvh_device(device, lo[:, :2], lo[:, :2])
    bad = lo.copy()
    bad[3, 1] = np.inf
    with pytest.raises(ValueError):
        build_bvh_device(device, bad, lo)


def test_empty_and_single(device):
    bvh = build_bvh_device(device, np.zeros((0, 3)), np.zeros((0, 3)))
    assert bvh.n_nodes == 1 and bvh.count[0] == 0 and np.all(bvh.bmin[0] > bvh.bmax[0])
    lo, hi = np.array([[0.0, 1.0, 2.0]]), np.array([[1.0, 2.0, 3.0]])
    bvh = build_bvh_device(device, lo, hi)
    assert bvh.n_nodes == 1 and bvh.count[0] == 1 and bvh.depth == 1
    check_structure(bvh, lo, hi)


@pytest.mark.parametrize("n", [3, 17, 1000, 20000])
def test_identical_primitives(device, n):
    """No bin split separates identical centroids: the median split (in-place selection
    on the device) halves the nodes."""
    lo = np.tile([[0.5, 0.5, 0.5]], (n, 1))
    hi = lo + 0.1
    bvh = build_bvh_device(device, lo, hi)
    check_structure(bvh, lo, hi)
    assert bvh.count.max() <= 16
    assert bvh.depth == build_bvh(lo, hi).depth


def test_identical_points_zero_extent(device):
    lo = np.zeros((3000, 3))
    check_structure(build_bvh_device(device, lo, lo.copy()), lo, lo)


def test_depth_bound_pathological(device):
    """Exponentially spaced primitives (1e-30 .. 1e30): the depth budget forces median
    splits by selection along the axis, and the costs stay finite."""
    n = 4000
    x = np.geomspace(1e-30, 1e30, n)
    lo = np.stack([x, np.zeros(n), np.zeros(n)], 1)
    hi = lo.copy()
    hi[:, 1:] = 1.0
    bvh = build_bvh_device(device, lo, hi)
    check_structure(bvh, lo, hi)
    assert bvh.depth <= MAX_DEPTH


def test_subtree_ranges_from_the_builder(device):
    """Both builders record each node's prim_index range; it equals the derived one."""
    rng = np.random.default_rng(6)
    lo, hi = triangle_bounds(*random_triangles(rng, 4000))
    for bvh in (build_bvh(lo, hi), build_bvh_device(device, lo, hi)):
        start, count = subtree_ranges(bvh)
        bvh.sub_start = bvh.sub_count = None
        s2, c2 = subtree_ranges(bvh)
        assert np.array_equal(start, s2) and np.array_equal(count, c2)


def test_builder_choice(device, monkeypatch):
    rng = np.random.default_rng(7)
    lo, hi = triangle_bounds(*random_triangles(rng, 500))
    host = build_bvh(lo, hi)
    monkeypatch.delenv("MLTCL_BVH_BUILDER", raising=False)
    assert 500 < DEVICE_BUILD_MIN_PRIMS
    auto = build_bvh_auto(lo, hi, device)          # small: the numpy builder
    assert np.array_equal(auto.prim_index, host.prim_index) and auto.sah_cost == host.sah_cost
    assert auto.sub_start is not None
    monkeypatch.setenv("MLTCL_BVH_BUILDER", "device")
    check_structure(build_bvh_auto(lo, hi, device), lo, hi)
    monkeypatch.setenv("MLTCL_BVH_BUILDER", "host")
    assert build_bvh_auto(lo, hi, device).sah_cost == host.sah_cost
    monkeypatch.setenv("MLTCL_BVH_BUILDER", "gpu")
    with pytest.raises(ParameterError, match="MLTCL_BVH_BUILDER"):
        build_bvh_auto(lo, hi, device)


def test_auto_choice_follows_the_kernel_cache(device, monkeypatch, fresh_kernel_cache):
    """Mid-size scenes build on the device only once its build kernel is cached (compiling
    it costs about what numpy takes for them)."""
    import mltcl.accel.bvh_device as bd
    monkeypatch.delenv("MLTCL_BVH_BUILDER", raising=False)
    n = 2 * bd.DEVICE_BUILD_MIN_PRIMS
    assert n < bd.DEVICE_BUILD_MIN_PRIMS_UNCACHED
    lo, hi = triangle_bounds(*random_triangles(np.random.default_rng(8), n))
    assert not bd.kernel_cached(device)
    host = build_bvh(lo, hi)
    assert np.array_equal(build_bvh_auto(lo, hi, device).prim_index, host.prim_index)   # numpy's order
    from mltcl.device import program as P                     # compile it into the (empty) cache
    P.build_source(device, P.assemble([bd.ENTRY]), P.make_options({"MLT_BUILD_BINS": 16}))
    assert bd.kernel_cached(device)
    built = build_bvh_auto(lo, hi, device)
    assert not np.array_equal(built.prim_index, host.prim_index)   # the device's order
    same_quality(built, host)


def test_device_errors_name_the_host_builder(device, monkeypatch):
    import mltcl.accel.bvh_device as bd

    def no_memory(*a, **k):
        raise DeviceMemoryError("could not allocate buffer of 99.0 MiB")
    monkeypatch.setattr(bd, "build_bvh_device", no_memory)
    monkeypatch.setenv("MLTCL_BVH_BUILDER", "device")
    lo = np.zeros((10, 3))
    with pytest.raises(DeviceMemoryError, match="99.0 MiB.*MLTCL_BVH_BUILDER=host"):
        bd.build_bvh_auto(lo, lo + 1, device)
