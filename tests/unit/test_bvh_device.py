"""OpenCL BVH traversal (kernels/tests/bvh_test.cl) against numpy brute force.

For every ray the brute force runs twice in float64: with each primitive *shrunk* by a small
margin (triangles: barycentrics >= +eps; spheres: radius * (1 - eps)) and *expanded*
(barycentrics >= -eps; radius * (1 + eps)). The float32 device answer must lie between the
two: a ray the shrunk scene hits must hit, a ray the expanded scene misses must miss, the
closest t lies in [t_expanded, t_shrunk], and the reported primitive really is hit at the
reported t. Rays that graze an edge are thus judged fairly, and the test asserts that such
ambiguous rays are rare so that the bracket stays meaningful.
"""
from __future__ import annotations

import os

import numpy as np
import pyopencl as cl
import pytest

from mltcl.compile import PRIM_MOVING, compile_scene
from mltcl.device.kernel_args import BVH_TEST_INTERSECT
from mltcl.scene import load_scene
from mltcl.scene.types import Bsdf, Camera, Mesh, Scene, Sphere

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
N_RAYS = 10_000
EPS_BARY = 2e-5
EPS_RADIUS = 2e-6
T_RTOL, T_ATOL = 2e-5, 2e-5
MAX_AMBIGUOUS = 0.005     # fraction of rays whose shrunk/expanded answers differ


# ----------------------------------------------------------------------------- brute force
def _tri_arrays(ps, times):
    """Per (ray, tri) vertex positions at each ray's time: (R, T, 3) x3, or (1, T, 3) static."""
    # pos0/pos1: 9 floats per triangle (unindexed, BVH leaf order); pos1 only if something moves
    P0 = ps.pos0.reshape(-1, 3, 3)[:ps.n_tris].astype(np.float64)
    moving = (ps.tri_info["flags"] & PRIM_MOVING) != 0
    P1 = ps.pos1.reshape(-1, 3, 3).astype(np.float64) if moving.any() else P0
    out = []
    for k in range(3):
        a, b = P0[:, k], P1[:, k]
        if moving.any():
            tt = times[:, None, None] * moving[None, :, None]
            out.append(a[None] + (b - a)[None] * tt)
        else:
            out.append(a[None])
    return out


def _tri_t(o, d, p0, p1, p2):
    """Moller-Trumbore for rays (R,3) against (R|1, T, 3) -> (t_shrunk, t_expanded), inf = miss."""
    e1, e2 = p1 - p0, p2 - p0
    dd = d[:, None, :]
    pv = np.cross(dd, e2)
    det = np.einsum("rtk,rtk->rt", np.broadcast_to(e1, pv.shape), pv)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        tv = o[:, None, :] - p0
        u = np.einsum("rtk,rtk->rt", tv, pv) * inv
        qv = np.cross(tv, np.broadcast_to(e1, tv.shape))
        w = np.einsum("rtk,rtk->rt", np.broadcast_to(dd, qv.shape), qv) * inv
        t = np.einsum("rtk,rtk->rt", np.broadcast_to(e2, qv.shape), qv) * inv
    margin = np.minimum(np.minimum(u, w), 1.0 - u - w)
    ok = (det != 0) & (t > 0)
    return (np.where(ok & (margin >= EPS_BARY), t, np.inf),
            np.where(ok & (margin >= -EPS_BARY), t, np.inf))


def _sphere_t(o, d, c, r):
    """Nearest positive root for rays (R,3) vs spheres with centres (R|1, S, 3), radii (S,)."""
    oc = o[:, None, :] - c
    a = np.einsum("rk,rk->r", d, d)[:, None]
    b = np.einsum("rsk,rk->rs", oc, d)
    cc = np.einsum("rsk,rsk->rs", oc, oc) - r[None, :] ** 2
    disc = b * b - a * cc
    sq = np.sqrt(np.maximum(disc, 0.0))
    t0, t1 = (-b - sq) / a, (-b + sq) / a
    t = np.where(t0 > 0, t0, np.where(t1 > 0, t1, np.inf))
    return np.where(disc >= 0, t, np.inf)


def brute_force(ps, rays, chunk=256):
    """-> (t_shrunk, t_expanded) per ray and prim (R, n_prims) for the expanded scene."""
    R = len(rays)
    n_tris, n_sph = ps.n_tris, ps.n_spheres
    t_shr = np.full((R, n_tris + n_sph), np.inf)
    t_exp = np.full((R, n_tris + n_sph), np.inf)
    sph = ps.spheres
    for s in range(0, R, chunk):
        q = rays[s:s + chunk].astype(np.float64)
        o, d, time = q[:, :3], q[:, 3:6], q[:, 7]
        if n_tris:
            p0, p1, p2 = _tri_arrays(ps, time)
            t_shr[s:s + chunk, :n_tris], t_exp[s:s + chunk, :n_tris] = _tri_t(o, d, p0, p1, p2)
        if n_sph:
            c0 = sph["center"].astype(np.float64)
            c1 = sph["center1"].astype(np.float64)
            mv = ((sph["flags"] & PRIM_MOVING) != 0)[None, :, None]
            c = c0[None] + (c1 - c0)[None] * (time[:, None, None] * mv)
            r = sph["radius"].astype(np.float64)
            t_shr[s:s + chunk, n_tris:] = _sphere_t(o, d, c, r * (1 - EPS_RADIUS))
            t_exp[s:s + chunk, n_tris:] = _sphere_t(o, d, c, r * (1 + EPS_RADIUS))
    return t_shr, t_exp


# ----------------------------------------------------------------------------- device
_KERNELS = {}


def device_intersect(device, ps, rays, any_hit):
    prg = device.build(["tests/bvh_test.cl"], ps.kernel_defines())
    knl = _KERNELS.setdefault(id(prg), (prg, cl.Kernel(prg, BVH_TEST_INTERSECT.name)))[1]
    n = len(rays)
    out_t = device.empty(4 * n)
    out_p = device.empty(4 * n)
    device.launch(knl, n, *BVH_TEST_INTERSECT.bind(scene=ps.upload(device), rays=device.buffer(rays.astype(np.float32)),
                                                   n=n, any_hit=1 if any_hit else 0, out_t=out_t, out_prim=out_p))
    t = np.empty(n, np.float32)
    p = np.empty(n, np.uint32)
    cl.enqueue_copy(device.queue, t, out_t)
    cl.enqueue_copy(device.queue, p, out_p).wait()
    return t.astype(np.float64), p


def make_rays(ps, rng, n=N_RAYS, times=False, tmax=None):
    lo, hi = _scene_bounds(ps)
    ext = hi - lo
    o = lo + ext * (rng.random((n, 3)) * 1.1 - 0.05)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    rays = np.zeros((n, 8), np.float32)
    rays[:, :3], rays[:, 3:6] = o, d
    rays[:, 6] = 1e30 if tmax is None else tmax
    rays[:, 7] = rng.random(n) if times else 0.0
    return rays


def _scene_bounds(ps):
    pts = [ps.pos0.reshape(-1, 3), ps.pos1.reshape(-1, 3)]
    for key in ("center", "center1"):
        if ps.n_spheres:
            r = ps.spheres["radius"][:, None]
            pts += [ps.spheres[key] - r, ps.spheres[key] + r]
    p = np.concatenate([x for x in pts if len(x)]).astype(np.float64)
    return p.min(0), p.max(0)


def check_closest(device, ps, rays):
    t_dev, p_dev = device_intersect(device, ps, rays, any_hit=False)
    t_shr_all, t_exp_all = brute_force(ps, rays)
    t_shr, t_exp = t_shr_all.min(1), t_exp_all.min(1)
    hit = p_dev != 0xFFFFFFFF
    n = len(rays)
    assert (t_dev[~hit] == -1).all()
    # a ray the shrunk scene hits must hit; one the expanded scene misses must miss
    must_hit = np.isfinite(t_shr)
    must_miss = ~np.isfinite(t_exp)
    assert not (must_hit & ~hit).any(), f"{(must_hit & ~hit).sum()} rays missed a robust hit, e.g. {np.nonzero(must_hit & ~hit)[0][:5]}"
    assert not (must_miss & hit).any(), f"{(must_miss & hit).sum()} rays hit where brute force misses"
    h = np.nonzero(hit)[0]
    tol = T_RTOL * np.maximum(t_exp[h], 1.0) + T_ATOL
    lo_ok = t_dev[h] >= t_exp[h] - tol
    hi_ok = t_dev[h] <= np.where(np.isfinite(t_shr[h]), t_shr[h], np.inf) + tol
    bad = h[~(lo_ok & hi_ok)]
    assert len(bad) == 0, (f"{len(bad)} closest hits outside [t_expanded, t_shrunk], e.g. ray {bad[0]}: "
                           f"device t={t_dev[bad[0]]} prim={p_dev[bad[0]]}, brute [{t_exp[bad[0]]}, {t_shr[bad[0]]}]")
    # the reported primitive is hit (expanded) at the reported t
    t_at = t_exp_all[h, p_dev[h].astype(np.int64)]
    bad = h[~(np.abs(t_at - t_dev[h]) <= T_RTOL * np.maximum(t_dev[h], 1.0) * 10 + T_ATOL * 10)]
    assert len(bad) == 0, f"{len(bad)} hits report a primitive that is not hit at that t (ray {bad[0]})"
    ambiguous = np.isfinite(t_shr) != np.isfinite(t_exp)
    both = np.isfinite(t_shr) & np.isfinite(t_exp)
    ambiguous[both] |= t_shr[both] - t_exp[both] > 1e-4
    print(f"ambiguous rays: {ambiguous.sum()} / {n}, hit fraction {hit.mean():.2f}")
    assert ambiguous.sum() <= MAX_AMBIGUOUS * n, f"{ambiguous.sum()} ambiguous rays: test too weak"
    frac_hit = hit.mean()
    assert 0.2 < frac_hit, f"only {frac_hit:.0%} of rays hit: rays are not exercising the BVH"
    return t_shr, t_exp


def check_any(device, ps, rays, t_shr, t_exp, rng):
    """Any-hit with tmax around the closest hit: hit iff something lies before tmax."""
    rays = rays.copy()
    base = np.where(np.isfinite(t_exp), t_exp, 10.0)
    rays[:, 6] = base * rng.uniform(0.5, 1.5, len(rays))
    tmax = rays[:, 6].astype(np.float64)
    t_dev, p_dev = device_intersect(device, ps, rays, any_hit=True)
    hit = p_dev != 0xFFFFFFFF
    tol = T_RTOL * np.maximum(tmax, 1.0) + T_ATOL
    must_hit = t_shr < tmax - tol
    must_miss = t_exp > tmax + tol
    assert not (must_hit & ~hit).any(), f"any-hit missed {(must_hit & ~hit).sum()} occluded rays"
    assert not (must_miss & hit).any(), f"any-hit reported {(must_miss & hit).sum()} hits beyond tmax / in empty space"
    assert (t_dev[hit] < tmax[hit] * (1 + 1e-6)).all()
    assert 0.1 < hit.mean() < 0.95


def _run(device, ps, seed, times=False):
    rng = np.random.default_rng(seed)
    rays = make_rays(ps, rng, times=times)
    t_shr, t_exp = check_closest(device, ps, rays)
    check_any(device, ps, rays, t_shr, t_exp, rng)


# ----------------------------------------------------------------------------- scenes
WIDTHS = [2, 4, 8]


def _cam():
    return Camera(width=4, height=4)


@pytest.mark.parametrize("width", WIDTHS)
def test_bvh_cbox(device, width):
    ps = compile_scene(load_scene(os.path.join(REPO, "scenes", "cbox.xml")), bvh_width=width)
    assert ps.n_tris > 0
    _run(device, ps, 1)


@pytest.mark.parametrize("width", WIDTHS)
def test_bvh_ajar(device, width):
    ps = compile_scene(load_scene(os.path.join(REPO, "scenes", "ajar.xml")), bvh_width=width)
    assert ps.n_tris > 2000 and ps.n_spheres >= 1
    _run(device, ps, 2)


def soup_scene(rng, n_tris=5000, n_spheres=24, moving=False):
    c = rng.uniform(-1, 1, (n_tris, 1, 3))
    v = (c + rng.normal(scale=0.06, size=(n_tris, 3, 3))).reshape(-1, 3)
    f = np.arange(3 * n_tris).reshape(-1, 3)
    mesh = Mesh("soup", vertices=v, faces=f)
    if moving:
        mesh.vertices_t1 = v + rng.normal(scale=0.05, size=(n_tris, 1, 3)).repeat(3, axis=1).reshape(-1, 3) \
            + np.array([0.2, 0.0, 0.0])
    spheres = []
    for i in range(n_spheres):
        s = Sphere(f"s{i}", center=rng.uniform(-1, 1, 3), radius=float(rng.uniform(0.02, 0.25)))
        if moving and i % 2 == 0:
            s.center_t1 = s.center + rng.normal(scale=0.3, size=3)
        spheres.append(s)
    return Scene(camera=_cam(), meshes=[mesh], spheres=spheres, bsdfs=[Bsdf("diffuse")])


@pytest.mark.parametrize("width", WIDTHS)
def test_bvh_triangle_soup_and_spheres(device, width):
    rng = np.random.default_rng(3)
    ps = compile_scene(soup_scene(rng), bvh_width=width)
    assert ps.n_tris == 5000 and ps.n_spheres == 24
    _run(device, ps, 4)


@pytest.mark.parametrize("width", WIDTHS)
def test_bvh_moving(device, width):
    """Moving mesh + moving and static spheres; rays at random shutter times."""
    rng = np.random.default_rng(5)
    sc = soup_scene(rng, n_tris=1500, n_spheres=16, moving=True)
    sc.meshes.append(Mesh("static", vertices=rng.uniform(-1, 1, (300, 3)), faces=np.arange(300).reshape(-1, 3)))
    ps = compile_scene(sc, bvh_width=width)
    assert (ps.tri_info["flags"] & PRIM_MOVING).any() and (ps.spheres["flags"] & PRIM_MOVING).any()
    _run(device, ps, 6, times=True)
    # the motion matters: the same rays at time 0 give different answers for many of them
    rays = make_rays(ps, np.random.default_rng(7), n=2000, times=True)
    t1, _ = device_intersect(device, ps, rays, any_hit=False)
    rays[:, 7] = 0.0
    t0, _ = device_intersect(device, ps, rays, any_hit=False)
    assert (np.abs(t1 - t0) > 1e-3).mean() > 0.05


@pytest.mark.parametrize("width", WIDTHS)
def test_bvh_built_on_the_device(device, width, monkeypatch):
    """The device builder's trees (mltcl/accel/bvh_device.py), static and moving, give the
    brute-force hits too."""
    monkeypatch.setenv("MLTCL_BVH_BUILDER", "device")
    rng = np.random.default_rng(13)
    ps = compile_scene(soup_scene(rng), bvh_width=width, device=device)
    _run(device, ps, 4)
    sc = soup_scene(rng, n_tris=1500, n_spheres=16, moving=True)
    ps = compile_scene(sc, bvh_width=width, device=device)
    _run(device, ps, 4, times=True)


def _icosphere_scene(subdivisions=3, radius=0.8):
    import trimesh
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    mesh = Mesh("ico", vertices=np.asarray(m.vertices, np.float64), faces=np.asarray(m.faces, np.int64))
    box = Mesh("floor", vertices=np.array([[-2, -1, -2], [2, -1, -2], [2, -1, 2], [-2, -1, 2]], np.float64),
               faces=np.array([[0, 1, 2], [0, 2, 3]]))
    return Scene(camera=_cam(), meshes=[mesh, box], bsdfs=[Bsdf("diffuse")])


@pytest.mark.parametrize("width", [4, 8])
def test_bvh_rays_through_edges_and_vertices_do_not_leak(device, width):
    """Rays from outside aimed exactly at vertices and edge points of a closed convex mesh,
    not grazing it, must hit something no farther than the aimed-at point: the wide BVH's
    watertight triangle test never lets a ray slip between triangles sharing an edge or a
    vertex. (The binary tree's Moller-Trumbore test lets about 2% of these rays through.)"""
    sc = _icosphere_scene()
    ps = compile_scene(sc, bvh_width=width)
    rng = np.random.default_rng(11)
    on_ico = ps.tri_vidx.reshape(-1, 3)[:, 0] < len(sc.meshes[0].vertices)   # triangles are in leaf order
    tris = ps.pos0.reshape(-1, 3, 3)[:ps.n_tris][on_ico].astype(np.float64)
    n = 4000
    pick = rng.integers(0, len(tris), n)
    k = rng.integers(0, 3, n)
    a = tris[pick, k]
    b = tris[pick, (k + 1) % 3]
    w = np.where(np.arange(n) % 2 == 0, 0.0, rng.random(n))[:, None]   # vertices, then edge points
    target = a + (b - a) * w
    o = rng.normal(size=(n, 3))
    o *= (2.0 + rng.random((n, 1))) / np.linalg.norm(o, axis=1, keepdims=True)
    d = target - o
    dist = np.linalg.norm(d, axis=1)
    # not grazing: the sphere's normal at the target faces the ray (a grazing ray may pass
    # just outside the silhouette once its direction is rounded to float32)
    facing = -np.einsum("ij,ij->i", d / dist[:, None], target / np.linalg.norm(target, axis=1, keepdims=True))
    keep = facing > 0.1
    o, d, dist, n = o[keep], d[keep], dist[keep], int(keep.sum())
    rays = np.zeros((n, 8), np.float32)
    rays[:, :3], rays[:, 3:6], rays[:, 6] = o, d / dist[:, None], 1e30
    t, p = device_intersect(device, ps, rays, any_hit=False)
    # something (the mesh, or the floor in front of it) is hit no farther than the target
    leak = (p == 0xFFFFFFFF) | (t > dist * (1 + 1e-4) + 1e-4)
    assert ((p < ps.n_tris) & on_ico[np.minimum(p, ps.n_tris - 1)]).mean() > 0.5
    assert not leak.any(), f"{leak.sum()} of {n} rays through edges/vertices leaked, e.g. {np.nonzero(leak)[0][:5]}"
    _, p_any = device_intersect(device, ps, rays, any_hit=True)
    assert (p_any != 0xFFFFFFFF).all()


@pytest.mark.parametrize("width", WIDTHS)
def test_bvh_rays_starting_on_surfaces(device, width):
    """Rays leaving points on the surfaces (origin moved off by ray_offset's rule, as the
    path tracer does) never report their own surface and otherwise match brute force."""
    ps = compile_scene(_icosphere_scene(), bvh_width=width)
    rng = np.random.default_rng(12)
    tris = ps.pos0.reshape(-1, 3, 3).astype(np.float64)
    n = N_RAYS
    pick = rng.integers(0, len(tris), n)
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    P = tris[pick]
    pt = P[:, 0] + (P[:, 1] - P[:, 0]) * u[:, None] + (P[:, 2] - P[:, 0]) * v[:, None]
    ng = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    ng /= np.linalg.norm(ng, axis=1, keepdims=True)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    side = np.sign(np.einsum("ij,ij->i", d, ng))
    eps = 1e-5 * np.maximum(1.0, np.abs(pt).max(axis=1))
    o = pt + ng * (side * eps)[:, None]
    rays = np.zeros((n, 8), np.float32)
    rays[:, :3], rays[:, 3:6], rays[:, 6] = o, d, 1e30
    t_dev, p_dev = device_intersect(device, ps, rays, any_hit=False)
    self_hit = (p_dev == pick) & (t_dev < 1e-3)
    assert not self_hit.any(), f"{self_hit.sum()} rays hit their own surface"
    check_closest(device, ps, rays)
