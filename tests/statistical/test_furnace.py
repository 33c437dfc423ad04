"""White-furnace tests of the path tracer: the camera sits inside a closed sphere (analytic,
then a triangle mesh) whose inner surface is diffuse with albedo a and an area emitter of
radiance Le (emitting along the inward-facing normal). Every camera ray then sees

    L(d) = Le * (1 - a^d) / (1 - a)      max_depth = d segments (Mitsuba: d = 1 -> Le only)
    L    = Le / (1 - a)                  max_depth = -1 (unbounded, Russian roulette)

R independent seeds give replicate image means; the test requires |mean - L| < 4 SE and
|mean / L - 1| < 1% (so a 5% energy error cannot pass).
"""
from __future__ import annotations

import numpy as np
import pytest

import mltcl
from mltcl.scene.types import Bsdf, Camera, Emitter, Mesh, RenderDefaults, Scene, Sphere

R_SEEDS = 8
RES = 16
LE = 1.0


def _camera():
    m = np.eye(4)
    m[:3, 3] = [0.1, -0.05, 0.2]          # off-centre, so ray lengths and angles vary
    return Camera(to_world=m, fov_deg=90.0, width=RES, height=RES, rfilter="box")


def sphere_furnace(albedo, analytic=True):
    bsdfs = [Bsdf("diffuse", reflectance=np.full(3, albedo))]
    emitters = [Emitter("area", radiance=np.full(3, LE))]
    sc = Scene(camera=_camera(), bsdfs=bsdfs, emitters=emitters, defaults=RenderDefaults())
    if analytic:
        sc.spheres.append(Sphere("shell", center=np.zeros(3), radius=1.0, bsdf=0, emitter=0, flip_normals=True))
    else:
        import trimesh
        ico = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        faces = np.asarray(ico.faces, np.int64)[:, ::-1].copy()     # inward winding
        sc.meshes.append(Mesh("shell", vertices=np.asarray(ico.vertices, np.float64), faces=faces,
                              bsdf=0, emitter=0))
    return sc


def expected(albedo, max_depth):
    if max_depth == -1:
        return LE / (1.0 - albedo)
    return LE * (1.0 - albedo ** max_depth) / (1.0 - albedo) if albedo != 1 else LE * max_depth


def replicate_means(scene, spp, max_depth, rr_depth=5):
    means, nonfinite = [], 0
    for seed in range(R_SEEDS):
        res = mltcl.render(scene, integrator="path", spp=spp, seed=seed, max_depth=max_depth,
                           rr_depth=rr_depth, return_result=True)
        img = np.asarray(res.image, np.float64)
        assert img.shape == (RES, RES, 3) and np.isfinite(img).all()
        nonfinite += int(res.stats.get("nonfinite_samples", 0))
        means.append(img.mean())
    return np.array(means), nonfinite


# Every furnace sample is exactly L in exact arithmetic (NEE and BSDF pdfs coincide), so the
# replicate SE is ~2e-6 and float32 geometry (ray offsets of 1e-5, sphere reprojection) shows:
# measured ratio 0.99999. This floor is 1000x below the 1% energy bound asserted first.
FLOAT_FLOOR = 2e-5


def check(means, want, label):
    m = means.mean()
    se = means.std(ddof=1) / np.sqrt(len(means))
    msg = f"{label}: mean {m:.5f} (SE {se:.2e}) vs expected {want:.5f} (ratio {m / want:.5f})"
    assert abs(m / want - 1.0) < 0.01, msg
    assert abs(m - want) <= 4.0 * se + FLOAT_FLOOR * want, msg
    # the replicate spread must be small enough that the 4 SE bound is sharper than 1%
    assert 4.0 * se < 0.01 * want, msg + ": too noisy to be meaningful"


@pytest.mark.parametrize("max_depth", [1, 2, 3, 5, 8, -1])
def test_furnace_analytic_sphere(device, max_depth):
    a = 0.5
    means, bad = replicate_means(sphere_furnace(a, analytic=True), spp=16, max_depth=max_depth)
    assert bad == 0
    check(means, expected(a, max_depth), f"analytic sphere, max_depth={max_depth}")


@pytest.mark.parametrize("max_depth", [2, -1])
def test_furnace_mesh_sphere(device, max_depth):
    a = 0.5
    means, bad = replicate_means(sphere_furnace(a, analytic=False), spp=16, max_depth=max_depth)
    assert bad == 0
    check(means, expected(a, max_depth), f"icosphere mesh, max_depth={max_depth}")


@pytest.mark.parametrize("analytic", [True, False], ids=["sphere", "mesh"])
def test_emission_only(device, analytic):
    """max_depth=1 (emitters seen directly) and albedo 0: exactly Le in every pixel."""
    for albedo, depth in ((0.5, 1), (0.0, -1), (0.0, 4)):
        sc = sphere_furnace(albedo, analytic=analytic)
        res = mltcl.render(sc, integrator="path", spp=4, seed=3, max_depth=depth, return_result=True)
        img = np.asarray(res.image, np.float64)
        assert np.allclose(img, LE, rtol=1e-5, atol=0), (
            f"albedo {albedo}, max_depth {depth}: pixels in [{img.min()}, {img.max()}], expected {LE}")
