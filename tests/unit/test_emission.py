"""Emission sampling (kernels/scene/emission.h, the start of BDPT's light subpaths): the
densities each sample reports are the ones the query functions give, and they integrate
correctly (Monte Carlo: E[1/pdf] is the measure of the sampled domain), for triangle,
sphere, point, constant and envmap emitters."""
import os

import numpy as np
import pyopencl as cl
import pytest

from mltcl.compile import compile_scene
from mltcl.device.constants import LIGHT
from mltcl.device.kernel_args import EMISSION_TEST_SAMPLE
from mltcl.integrators.passes import world_sphere
from mltcl.scene import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FEATURES = os.path.join(ROOT, "tests", "data", "scenes", "features")
SCENES = {"triangles": os.path.join(ROOT, "scenes", "cbox.xml"),
          "sphere": os.path.join(FEATURES, "nearclip_spherelight.xml"),
          "points+constant": os.path.join(FEATURES, "film_tent.xml"),
          "envmap": os.path.join(FEATURES, "envmap.xml")}
N = 400_000


def _sample(device, path, seed=3):
    scene = load_scene(path)
    ps = compile_scene(scene)
    world = world_sphere(scene)
    u = np.random.default_rng(seed).random((N, 5)).astype(np.float32)
    prg = device.build(["tests/emission_test.cl"], {"MLT_HAS_MOTION": 1})
    knl = cl.Kernel(prg, EMISSION_TEST_SAMPLE.name)
    out = device.empty(4 * 16 * N)
    device.launch(knl, N, *EMISSION_TEST_SAMPLE.bind(scene=ps.upload(device), world=world,
                                                     u=device.buffer(u), n=N, out=out))
    host = np.empty(16 * N, np.float32)
    cl.enqueue_copy(device.queue, host, out).wait()
    return ps, world, host.reshape(N, 16).astype(np.float64)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_emission_densities(device, name):
    ps, world, o = _sample(device, SCENES[name])
    p, n_e, d = o[:, 0:3], o[:, 3:6], o[:, 6:9]
    lum, pdf_pos, pdf_dir = o[:, 9], o[:, 10], o[:, 11]
    li = o[:, 12].astype(np.int64)
    flags = o[:, 13].astype(np.int64)
    q_origin, q_dir = o[:, 14], o[:, 15]
    types = ps.lights["type"][li]
    pmf = np.diff(ps.light_cdf.astype(np.float64))
    area_l = np.isin(types, (LIGHT["triangle"], LIGHT["sphere"]))
    point = types == LIGHT["point"]
    inf = np.isin(types, (LIGHT["constant"], LIGHT["envmap"]))
    assert np.all(area_l | point | inf)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-5)
    # the query functions give back the sample's densities (an infinite emitter's "origin"
    # density is its direction's; its pdf_dir query is the disk's positional density)
    np.testing.assert_allclose(q_origin[~inf], pdf_pos[~inf], rtol=2e-5)
    np.testing.assert_allclose(q_dir[area_l | point], pdf_dir[area_l | point], rtol=2e-5, atol=1e-7)
    np.testing.assert_allclose(q_origin[inf], pdf_dir[inf], rtol=2e-5)
    np.testing.assert_allclose(q_dir[inf], pdf_pos[inf], rtol=2e-5)
    # E[1 / pdf] over the samples of each kind = the measure of what it samples (pmf included):
    # area lights: their total area, and P(area) x 2 pi over the cosine hemisphere;
    # point lights: P(point) x 4 pi; infinite: 4 pi of directions (nonzero radiance
    # everywhere here) and P(inf) x pi R^2 of disk. Relative SE < 0.5% at N = 400k.
    area_total = float(np.sum(ps.lights["area"][np.isin(ps.lights["type"], (LIGHT["triangle"], LIGHT["sphere"]))]
                              * (pmf[np.isin(ps.lights["type"], (LIGHT["triangle"], LIGHT["sphere"]))] > 0)))
    P = {k: float(np.sum(pmf[np.isin(ps.lights["type"], t)])) for k, t in
         (("area", (LIGHT["triangle"], LIGHT["sphere"])), ("point", (LIGHT["point"],)),
          ("inf", (LIGHT["constant"], LIGHT["envmap"])))}
    if P["area"] > 0:
        assert np.mean(np.where(area_l, 1 / pdf_pos, 0)) == pytest.approx(area_total, rel=0.01)
        assert np.mean(np.where(area_l, 1 / pdf_dir, 0)) == pytest.approx(P["area"] * 2 * np.pi, rel=0.01)
        assert np.all(np.sum(n_e[area_l] * d[area_l], 1) > -1e-6)     # out of the emitting side
        assert np.all(lum[area_l] > 0)
    if P["point"] > 0:
        assert np.all(flags[point] & 1)
        assert np.mean(np.where(point, 1 / pdf_dir, 0)) == pytest.approx(P["point"] * 4 * np.pi, rel=0.01)
    if P["inf"] > 0:
        assert np.all(flags[inf] & 2)
        ok = inf & (pdf_dir > 0)
        assert np.mean(np.where(ok, 1 / np.where(ok, pdf_dir, 1), 0)) == pytest.approx(4 * np.pi, rel=0.02)
        assert np.mean(np.where(inf, 1 / pdf_pos, 0)) == pytest.approx(P["inf"] * np.pi * world[3] ** 2, rel=0.01)
        # disk points lie on the plane tangent to the world sphere, facing the scene
        c, r = world[:3].astype(np.float64), float(world[3])
        np.testing.assert_allclose(np.sum((p[inf] - c) * -d[inf], 1), r, rtol=1e-4)
    if name == "sphere":
        s = ps.spheres[0]
        cen = np.asarray(s["center"], np.float64)
        sel = types == LIGHT["sphere"]
        np.testing.assert_allclose(np.linalg.norm(p[sel] - cen, axis=1), float(s["radius"]), rtol=1e-5)


def test_spot_emission(device):
    """A spot's rays fill its cutoff cone uniformly (E[1/pdf_dir] = P(spot) x its solid
    angle), the densities agree with the queries, and the intensity follows Mitsuba 3's
    falloff: 1 within the beam width, linear in the angle down to 0 at the cutoff."""
    ps, world, o = _sample(device, os.path.join(FEATURES, "spot_shapes.xml"))
    d, lum, pdf_pos, pdf_dir = o[:, 6:9], o[:, 9], o[:, 10], o[:, 11]
    li = o[:, 12].astype(np.int64)
    spot = ps.lights["type"][li] == LIGHT["spot"]
    k = int(np.nonzero(ps.lights["type"] == LIGHT["spot"])[0][0])
    L = ps.lights[k]
    pmf = float(np.diff(ps.light_cdf.astype(np.float64))[k])
    cutoff, beam = np.radians(35.0), np.radians(20.0)
    assert float(L["cutoff"]) == pytest.approx(cutoff) and 1 / float(L["scale"]) == pytest.approx(cutoff - beam)
    np.testing.assert_allclose(pdf_pos[spot], pmf, rtol=1e-6)
    np.testing.assert_allclose(o[spot, 15], pdf_dir[spot], rtol=2e-5)
    assert np.mean(np.where(spot, 1 / pdf_dir, 0)) == pytest.approx(pmf * 2 * np.pi * (1 - np.cos(cutoff)), rel=0.01)
    axis = np.asarray(L["to_local"], np.float64).reshape(3, 3)[2]
    theta = np.arccos(np.clip(d[spot] @ axis, -1, 1))
    assert theta.max() < cutoff * (1 + 1e-4)
    i_lum = float(np.asarray(L["radiance"], np.float64) @ [0.212671, 0.715160, 0.072169])
    falloff = np.clip((cutoff - theta) / (cutoff - beam), 0, 1)
    np.testing.assert_allclose(lum[spot], i_lum * falloff, rtol=1e-3, atol=1e-4 * i_lum)


def test_directional_emission(device):
    """A directional light's rays all travel along its direction from the disk facing the
    scene (density 1 / (pi R^2), the disk's), with the pmf as the direction's "density"
    (a delta), and the queries agree; its radiance along them is the irradiance."""
    ps, world, o = _sample(device, os.path.join(FEATURES, "directional.xml"))
    p, d, lum, pdf_pos, pdf_dir = o[:, 0:3], o[:, 6:9], o[:, 9], o[:, 10], o[:, 11]
    li = o[:, 12].astype(np.int64)
    pmf = np.diff(ps.light_cdf.astype(np.float64))
    for k in np.nonzero(ps.lights["type"] == LIGHT["directional"])[0]:
        sel = li == k
        assert sel.mean() == pytest.approx(pmf[k], abs=0.005)            # sampling_weight 3 : 1 : 1
        travel = np.asarray(ps.lights[k]["to_local"], np.float64).reshape(3, 3)[2]
        np.testing.assert_allclose(d[sel], np.broadcast_to(travel, d[sel].shape), atol=1e-6)
        np.testing.assert_allclose(pdf_dir[sel], pmf[k], rtol=1e-6)
        np.testing.assert_allclose(pdf_pos[sel], 1 / (np.pi * world[3] ** 2), rtol=1e-5)
        np.testing.assert_allclose(o[sel, 14], pdf_dir[sel], rtol=1e-6)    # light_pdf_origin
        np.testing.assert_allclose(o[sel, 15], pdf_pos[sel], rtol=1e-5)    # light_pdf_dir: the disk's
        irr = np.asarray(ps.lights[k]["radiance"], np.float64) @ [0.212671, 0.715160, 0.072169]
        np.testing.assert_allclose(lum[sel], irr, rtol=1e-5)
        c, r = world[:3].astype(np.float64), float(world[3])
        np.testing.assert_allclose(np.sum((p[sel] - c) * -d[sel], 1), r, rtol=1e-4)
    np.testing.assert_allclose(pmf[ps.lights["type"] == LIGHT["directional"]], [3 / 5, 1 / 5], rtol=1e-6)
