"""Warps and random numbers on the device (kernels/tests/sampling_test.cl).

* Each warp's density equals 1 / |Jacobian| of the map, the Jacobian taken by central
  differences on the host from device outputs at u +- h (area measure for the disk and the
  barycentric triangle; solid angle, |dv/du1 x dv/du2|, for the sphere and hemisphere).
* sample_cdf agrees exactly with a host search and its histogram passes a chi-square test
  against the pmf; zero-width entries are never chosen.
* rng_float: known answers from a numpy pcg4d (common/rng.h), determinism, uniformity.
"""
from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest
from scipy import stats

from mltcl.device import kernel_args as K

ENTRY = "tests/sampling_test.cl"
H = 1e-3
_KERNELS = {}


def _kernel(device, name):
    prg = device.build([ENTRY])
    key = (id(prg), name)
    if key not in _KERNELS:
        _KERNELS[key] = (prg, cl.Kernel(prg, name))
    return _KERNELS[key][1]


def _read(device, buf, dtype, n):
    out = np.empty(n, dtype)
    cl.enqueue_copy(device.queue, out, buf).wait()
    return out


def warp(device, mode, u):
    u = np.ascontiguousarray(u, np.float32)
    n = len(u)
    out = device.empty(16 * n)
    device.launch(_kernel(device, K.SAMPLING_TEST_WARP.name), n,
                  *K.SAMPLING_TEST_WARP.bind(u=device.buffer(u.reshape(-1)), n=n, mode=mode, out=out))
    return _read(device, out, np.float32, 4 * n).reshape(n, 4).astype(np.float64)


# ----------------------------------------------------------------------------- warps
def _jacobian_columns(device, mode, u):
    """Central differences of the warp: (n,3) d/du1 and d/du2, plus the value and pdf at u."""
    n = len(u)
    e1, e2 = np.array([H, 0.0]), np.array([0.0, H])
    pts = np.concatenate([u, u + e1, u - e1, u + e2, u - e2])
    r = warp(device, mode, pts)
    v, vp1, vm1, vp2, vm2 = (r[k * n:(k + 1) * n] for k in range(5))
    # the offsets are applied in float32 on the device: use the actual step
    u32 = pts.astype(np.float32).astype(np.float64)
    h1 = (u32[n:2 * n, 0] - u32[2 * n:3 * n, 0])[:, None]
    h2 = (u32[3 * n:4 * n, 1] - u32[4 * n:5 * n, 1])[:, None]
    return v[:, :3], v[:, 3], (vp1[:, :3] - vm1[:, :3]) / h1, (vp2[:, :3] - vm2[:, :3]) / h2


def _interior_u(rng, n, avoid_diagonals=False):
    u = rng.uniform(0.02, 0.98, (n, 2))
    if avoid_diagonals:   # the concentric map has kinks on |x| == |y| and at the centre
        x, y = 2 * u[:, 0] - 1, 2 * u[:, 1] - 1
        keep = (np.abs(np.abs(x) - np.abs(y)) > 8 * H) & (np.hypot(x, y) > 8 * H)
        u = u[keep]
    return u


def _check_jacobian(jac, pdf, what):
    rel = np.abs(jac * pdf - 1.0)
    assert np.median(rel) < 1e-3 and rel.max() < 1e-2, (
        f"{what}: 1/pdf != |J|: median rel err {np.median(rel):.2e}, max {rel.max():.2e} "
        f"(mean |J|*pdf = {np.mean(jac * pdf):.5f})")


@pytest.mark.parametrize("mode,name", [(0, "cosine_hemisphere"), (1, "uniform_sphere")])
def test_direction_warps_jacobian(device, mode, name):
    rng = np.random.default_rng(10 + mode)
    u = _interior_u(rng, 4000, avoid_diagonals=(mode == 0))
    v, pdf, d1, d2 = _jacobian_columns(device, mode, u)
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-5)
    if mode == 0:
        assert (v[:, 2] >= 0).all()
        assert np.allclose(pdf, v[:, 2] / np.pi, rtol=1e-5)
    jac = np.linalg.norm(np.cross(d1, d2), axis=1)   # solid angle per unit (u1, u2) area
    _check_jacobian(jac, pdf, name)


@pytest.mark.parametrize("mode,name", [(2, "disk_concentric"), (3, "triangle_bary")])
def test_area_warps_jacobian(device, mode, name):
    rng = np.random.default_rng(20 + mode)
    u = _interior_u(rng, 4000, avoid_diagonals=(mode == 2))
    v, pdf, d1, d2 = _jacobian_columns(device, mode, u)
    if mode == 2:
        assert (np.hypot(v[:, 0], v[:, 1]) <= 1 + 1e-6).all()
    else:
        assert (v[:, 0] >= 0).all() and (v[:, 1] >= 0).all() and (v[:, 0] + v[:, 1] <= 1 + 1e-6).all()
    jac = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    _check_jacobian(jac, pdf, name)


def test_warps_cover_domain(device):
    """Histogram check of the warped points (a density test independent of the Jacobian)."""
    rng = np.random.default_rng(30)
    n = 200_000
    u = rng.random((n, 2))
    # uniform sphere: z uniform in [-1, 1]; cosine hemisphere: z^2 uniform in [0, 1]
    z_sph = warp(device, 1, u)[:, 2]
    z_cos = warp(device, 0, u)[:, 2]
    d = warp(device, 2, u)
    b = warp(device, 3, u)
    for name, x in (("sphere z", (z_sph + 1) / 2), ("cosine z^2", z_cos ** 2),
                    ("disk r^2", d[:, 0] ** 2 + d[:, 1] ** 2), ("disk angle", (np.arctan2(d[:, 1], d[:, 0]) / (2 * np.pi)) % 1.0),
                    ("triangle b1 marginal cdf", 1 - (1 - b[:, 0]) ** 2)):
        obs = np.histogram(np.clip(x, 0, 1 - 1e-12), bins=64, range=(0, 1))[0]
        p = stats.chisquare(obs).pvalue
        assert p > 1e-4, f"{name}: chi-square p = {p:.2e}"


# ----------------------------------------------------------------------------- sample_cdf
def _cdf_pick(device, cdf, u):
    cdf = np.ascontiguousarray(cdf, np.float32)
    u = np.ascontiguousarray(u, np.float32)
    n = len(u)
    out = device.empty(4 * n)
    device.launch(_kernel(device, K.SAMPLING_TEST_CDF.name), n,
                  *K.SAMPLING_TEST_CDF.bind(cdf=device.buffer(cdf), n_entries=len(cdf) - 1, u=device.buffer(u),
                                            n=n, out=out))
    return _read(device, out, np.uint32, n).astype(np.int64)


def _make_cdf(rng, n):
    w = rng.random(n) ** 2
    w[rng.choice(n, n // 5, replace=False)] = 0.0
    w[0] = w[-1] = 0.0          # zero-width entries at both ends too
    w[n // 2] = 0.0
    cdf = np.concatenate([[0.0], np.cumsum(w)]) / w.sum()
    cdf[-1] = 1.0
    return cdf.astype(np.float32)


def test_sample_cdf_exact_and_chi_square(device):
    rng = np.random.default_rng(40)
    n = 97
    cdf = _make_cdf(rng, n)
    N = 400_000
    u = rng.random(N).astype(np.float32)
    u = np.concatenate([u, cdf[:-1], np.float32(0.0)[None], np.nextafter(np.float32(1), np.float32(0))[None]])
    got = _cdf_pick(device, cdf, u)
    want = np.clip(np.searchsorted(cdf, u, side="right") - 1, 0, n - 1)
    assert np.array_equal(got, want), f"{(got != want).sum()} picks differ from the host search"
    pmf = np.diff(cdf.astype(np.float64))
    counts = np.bincount(got[:N], minlength=n)
    assert counts[pmf == 0].sum() == 0, "zero-width entries were sampled"
    nz = pmf > 0
    p = stats.chisquare(counts[nz], pmf[nz] / pmf[nz].sum() * N).pvalue
    assert p > 1e-4, f"sample_cdf chi-square p = {p:.2e}"


def test_sample_cdf_catches_off_by_one(device):
    """Sanity of the chi-square above: a shifted pmf is rejected."""
    rng = np.random.default_rng(41)
    cdf = _make_cdf(rng, 97)
    N = 400_000
    got = _cdf_pick(device, cdf, rng.random(N))
    pmf = np.diff(cdf.astype(np.float64))
    shifted = np.roll(pmf, 1)
    nz = shifted > 0
    counts = np.bincount(got, minlength=97)
    assert counts[~nz].sum() > 0 or stats.chisquare(counts[nz], shifted[nz] / shifted[nz].sum() * counts[nz].sum()).pvalue < 1e-6


# ----------------------------------------------------------------------------- rng
M32 = np.uint64(0xFFFFFFFF)


def pcg4d_np(v):
    """numpy copy of rng_pcg4d (common/rng.h); v: (n, 4) uint32."""
    v = v.astype(np.uint64)
    v = (v * 1664525 + 1013904223) & M32
    x, y, z, w = (v[:, k].copy() for k in range(4))

    def rnd(x, y, z, w):
        x = (x + y * w) & M32
        y = (y + z * x) & M32
        z = (z + x * y) & M32
        w = (w + y * z) & M32
        return x, y, z, w

    x, y, z, w = rnd(x, y, z, w)
    x, y, z, w = (a ^ (a >> np.uint64(16)) for a in (x, y, z, w))
    x, y, z, w = rnd(x, y, z, w)
    return np.stack([x, y, z, w], 1).astype(np.uint32)


def rng_float_np(q):
    h = pcg4d_np(q)
    h = pcg4d_np(h ^ np.array([0x9e3779b9, 0x85ebca6b, 0xc2b2ae35, 0x27d4eb2f], np.uint32))
    return (h[:, 0] >> 8).astype(np.float64) * 2.0 ** -24


def rng_device(device, q):
    q = np.ascontiguousarray(q, np.uint32)
    n = len(q)
    f, hsh, key = device.empty(4 * n), device.empty(16 * n), device.empty(4 * n)
    device.launch(_kernel(device, K.SAMPLING_TEST_RNG.name), n,
                  *K.SAMPLING_TEST_RNG.bind(q=device.buffer(q.reshape(-1)), n=n, out_f=f, out_hash=hsh, out_key=key))
    return (_read(device, f, np.float32, n), _read(device, hsh, np.uint32, 4 * n).reshape(n, 4),
            _read(device, key, np.uint32, n))


def _queries(rng, n):
    q = rng.integers(0, 2 ** 32, (n, 4), dtype=np.uint64).astype(np.uint32)
    q[: n // 4, 1:] = 0           # small counters too
    q[: n // 8, 0] = np.arange(n // 8)
    return q


def test_rng_known_answers(device):
    q = _queries(np.random.default_rng(50), 4096)
    f, h, key = rng_device(device, q)
    assert np.array_equal(h, pcg4d_np(q)), "rng_pcg4d differs from the reference pcg4d"
    assert np.array_equal(f.astype(np.float64), rng_float_np(q)), "rng_float differs from the reference"
    want_key = pcg4d_np(np.stack([q[:, 0], q[:, 1], 0 * q[:, 0], 0 * q[:, 0]], 1))[:, 0]
    assert np.array_equal(key, want_key)
    # literal values (from pcg4d_np), so a change made on host and device together is caught too
    f2, h2, _ = rng_device(device, np.array([[0, 0, 0, 0], [1, 2, 3, 4]], np.uint32))
    assert h2.tolist() == [[251852841, 760645481, 850445371, 3542436074],
                           [908250390, 4044648920, 3775961919, 45698095]]
    assert f2.tolist() == [0.48357659578323364, 0.8026005029678345]


def test_rng_deterministic(device):
    q = _queries(np.random.default_rng(51), 8192)
    a = rng_device(device, q)
    b = rng_device(device, q)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)


def test_rng_uniformity(device):
    n = 1 << 18
    idx = np.arange(n, dtype=np.uint32)
    # consecutive indices of one stream, dims 0 and 1: 1-D and 2-D chi-square
    q0 = np.stack([np.full(n, 7), np.full(n, 3), idx, np.zeros(n)], 1).astype(np.uint32)
    q1 = q0.copy()
    q1[:, 3] = 1
    f0 = rng_device(device, q0)[0].astype(np.float64)
    f1 = rng_device(device, q1)[0].astype(np.float64)
    assert f0.min() >= 0.0 and f0.max() < 1.0
    obs = np.histogram(f0, bins=256, range=(0, 1))[0]
    assert stats.chisquare(obs).pvalue > 1e-4
    obs2 = np.histogram2d(f0, f1, bins=32, range=[[0, 1], [0, 1]])[0].reshape(-1)
    assert stats.chisquare(obs2).pvalue > 1e-4
    # neighbouring keys (seeds) are decorrelated too
    q2 = np.stack([idx, np.zeros(n), np.zeros(n), np.zeros(n)], 1).astype(np.uint32)
    f2 = rng_device(device, q2)[0].astype(np.float64)
    assert stats.chisquare(np.histogram(f2, bins=256, range=(0, 1))[0]).pvalue > 1e-4
    assert abs(np.corrcoef(f2[:-1], f2[1:])[0, 1]) < 5 / np.sqrt(n)
