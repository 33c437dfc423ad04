"""Packet traversal (kernels/tests/bvh_packet_test.cl, geometry/bvh_packet.h: 16 rays per
work-item) against the single-ray wide traversal (kernels/tests/bvh_test.cl) on the same
rays: bench/bench_traverse.py's camera, bounce and shadow rays on cbox-spheres and ajar, a
moving triangle soup with spheres, in batches that end in a partial packet, with some
rays' tmax cut short.

Closest hit: t bit for bit the same (each ray's per-triangle arithmetic is the single-ray
test's), the primitive too except where two primitives are hit at the same t (a ray
through a shared edge: which one is reported depends on the order leaves are reached).
Any hit: the same rays occluded, at a t no nearer than the closest hit. (On these rays
every answer, primitive included, is in fact the single-ray kernel's.)
"""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pyopencl as cl
import pytest

from mltcl.compile import compile_scene
from mltcl.device.kernel_args import BVH_TEST_INTERSECT, BVH_TEST_PACKET
from mltcl.device.program import assemble
from mltcl.scene import load_scene

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "bench"))
import bench_traverse as bt  # noqa: E402

N_RAYS = 4093                 # not a multiple of 16: the last packet holds 13 rays
NULL = 0xFFFFFFFF
#: variants of bvh_packet.h the bench measures (build options)
VARIANTS = ({}, {"MLT_PACKET_SPARSE": 0}, {"MLT_PACKET_PORTABLE_MASK": 1}, {"MLT_PACKET_ORDER": 0},
            {"MLT_PACKET_CULL": 1, "MLT_PACKET_SPARSE": 8})


def _trace(device, ps, rays, any_hit, kernel, entry, per_item, extra=None):
    prg = device.build([entry], {**ps.kernel_defines(), **(extra or {})})
    knl = cl.Kernel(prg, kernel.name)
    n = len(rays)
    out_t, out_p = device.empty(4 * n), device.empty(4 * n)
    device.launch(knl, (n + per_item - 1) // per_item,
                  *kernel.bind(scene=ps.upload(device), rays=device.buffer(np.ascontiguousarray(rays, np.float32)),
                               n=n, any_hit=int(any_hit), out_t=out_t, out_prim=out_p))
    t = np.empty(n, np.float32)
    p = np.empty(n, np.uint32)
    cl.enqueue_copy(device.queue, t, out_t)
    cl.enqueue_copy(device.queue, p, out_p).wait()
    return t, p


def single(device, ps, rays, any_hit):
    return _trace(device, ps, rays, any_hit, BVH_TEST_INTERSECT, "tests/bvh_test.cl", 1)


def packet(device, ps, rays, any_hit, extra=None):
    return _trace(device, ps, rays, any_hit, BVH_TEST_PACKET, "tests/bvh_packet_test.cl", 16, extra)


def ray_sets(device, ps, rng):
    """camera, bounce (closest hit) and shadow (any hit) rays; every 7th ray's tmax cut to
    0.3-1 of its closest hit's distance (the cut rays miss, or hit something nearer)."""
    cam = bt.camera_rays(ps, rng, N_RAYS)
    t, p = single(device, ps, cam, 0)
    pt, nrm = bt.hit_frames(ps, cam, t, p)
    sets = {"camera": (cam, 0), "bounce": (bt.bounce_rays(pt, nrm, rng), 0)}
    sh = bt.shadow_rays(ps, pt, nrm, rng)
    if sh is not None:
        sets["shadow"] = (sh, 1)
    for rays, _ in sets.values():
        t, p = single(device, ps, rays, 0)
        cut = (np.arange(len(rays)) % 7 == 3) & (p != NULL)
        rays[cut, 6] = t[cut] * rng.uniform(0.3, 1.0, int(cut.sum()))
    return sets


def check_same_hits(device, ps, rays, any_hit, extra=None):
    t1, p1 = single(device, ps, rays, any_hit)
    t16, p16 = packet(device, ps, rays, any_hit, extra)
    hit1, hit16 = p1 != NULL, p16 != NULL
    assert np.array_equal(hit1, hit16), f"{int((hit1 != hit16).sum())} rays hit / miss differently"
    other = p1 != p16
    # another primitive only on a tie (two primitives hit at the same t, or for an any-hit
    # ray two occluders): which one is reported depends on the order leaves are reached.
    # None seen on these rays (the packet reaches leaves in the single ray's order mostly).
    assert other.mean() <= 1e-3, f"{int(other.sum())} rays report another primitive"
    if not any_hit:
        assert np.array_equal(t1, t16), f"{int((t1 != t16).sum())} rays with another t, e.g. " \
                                        f"{t1[t1 != t16][:4]} / {t16[t1 != t16][:4]}"
    else:   # an occluder no nearer than the closest hit, within the ray
        tc, _ = single(device, ps, rays, 0)
        assert np.all(t16[hit16] >= tc[hit16]) and np.all(t16[hit16] < rays[hit16, 6])


def _scene(name):
    return compile_scene(load_scene(os.path.join(REPO, "scenes", name)), bvh_width=8)


@pytest.mark.parametrize("name", ["cbox-spheres.xml", "ajar.xml"])
def test_packet_hits_equal_single_ray(device, name):
    ps = _scene(name)
    rng = np.random.default_rng(11)
    sets = ray_sets(device, ps, rng)
    assert set(sets) == {"camera", "bounce", "shadow"}
    for kind, (rays, any_hit) in sets.items():
        for extra in VARIANTS:
            check_same_hits(device, ps, rays, any_hit, extra)


def test_packet_moving_soup_and_partial_packets(device):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from test_bvh_device import make_rays, soup_scene
    rng = np.random.default_rng(5)
    sc = soup_scene(rng, n_tris=1500, n_spheres=16, moving=True)
    ps = compile_scene(sc, bvh_width=8)
    assert ps.has_motion and ps.n_spheres == 16
    rays = make_rays(ps, rng, n=2000, times=True)
    for n in (1, 15, 17, 2000):
        for any_hit in (0, 1):
            check_same_hits(device, ps, rays[:n].copy(), any_hit)
    check_same_hits(device, ps, rays, 0, {"MLT_PACKET_SPARSE": 0})


@pytest.mark.parametrize("motion", [0, 1])
@pytest.mark.parametrize("extra", VARIANTS, ids=[str(v) for v in VARIANTS])
def test_packet_source_is_strict_opencl_1_2(tmp_path, motion, extra):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from test_kernels_portable import CLANG
    if CLANG is None:
        pytest.skip("no clang on PATH (apt install clang-14)")
    src = tmp_path / "k.cl"
    src.write_text(assemble(["tests/bvh_packet_test.cl"]))
    args = [CLANG, "-x", "cl", "-cl-std=CL1.2", "-fsyntax-only", "-Wall", "-Wextra", "-Wno-unused-parameter",
            "-Xclang", "-finclude-default-header", f"-DMLT_HAS_MOTION={motion}", "-DMLT_BVH_WIDTH=8"]
    args += [f"-D{k}={v}" for k, v in extra.items()] + [str(src)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr[:4000]
