"""The camera as a sensor (kernels/scene/camera.h, for BDPT's light tracing): importance We
integrates to 1 over the film, the direction density integrates to 1 and is camera_ray's,
film position and camera_ray invert each other, and lens sampling from a point finds the
film position whose camera ray passes through that point."""
import os

import numpy as np
import pyopencl as cl
import pytest

from mltcl.compile import pack_camera
from mltcl.device.kernel_args import CAMERA_TEST_ROUNDTRIP, CAMERA_TEST_SAMPLE_WI, CAMERA_TEST_WE
from mltcl.scene import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = {
    "pinhole": os.path.join(ROOT, "scenes", "cbox.xml"),
    "thinlens": os.path.join(ROOT, "tests", "data", "scenes", "features", "point_thinlens.xml"),
    "wide_x": os.path.join(ROOT, "tests", "data", "scenes", "features", "film_tent.xml"),
    "tall_diag": os.path.join(ROOT, "tests", "data", "scenes", "features", "film_gauss.xml"),
}
N = 200_000


def _camera(name):
    cam = load_scene(SCENES[name]).camera
    c = pack_camera(cam)
    return cam, c


KERNELS = {k.name: k for k in (CAMERA_TEST_WE, CAMERA_TEST_ROUNDTRIP, CAMERA_TEST_SAMPLE_WI)}


def _run(device, kernel, cam_arr, data, n_out):
    prg = device.build(["tests/camera_test.cl"])
    knl = cl.Kernel(prg, kernel)
    n = len(data)
    out = device.empty(4 * n * n_out)
    device.launch(knl, n, *KERNELS[kernel].bind(cam=device.buffer(cam_arr),
                                                data=device.buffer(np.ascontiguousarray(data, np.float32)),
                                                n=n, out=out))
    host = np.empty(n * n_out, np.float32)
    cl.enqueue_copy(device.queue, host, out).wait()
    return host.reshape(n, n_out).astype(np.float64)


def _frame(c):
    return [np.asarray(c[k][0], np.float64) for k in ("pos", "axis_x", "axis_y", "axis_z")]


def _lens_points(c, rng, n):
    pos, ax, ay, _ = _frame(c)
    r = float(c["aperture_radius"][0])
    rad = r * np.sqrt(rng.random(n))
    phi = 2 * np.pi * rng.random(n)
    lens_area = np.pi * r * r if r > 0 else 1.0     # a pinhole counts as area 1
    return pos + (rad * np.cos(phi))[:, None] * ax + (rad * np.sin(phi))[:, None] * ay, lens_area


@pytest.mark.parametrize("name", sorted(SCENES))
def test_importance_and_direction_density_integrate_to_one(device, name):
    cam, c = _camera(name)
    rng = np.random.default_rng(7)
    _, ax, ay, az = _frame(c)
    # directions cosine-distributed about the view axis (density cos / pi), lens points uniform
    u1, u2 = rng.random(N), rng.random(N)
    rr, phi = np.sqrt(u1), 2 * np.pi * u2
    local = np.stack([rr * np.cos(phi), rr * np.sin(phi), np.sqrt(np.maximum(0, 1 - u1))], 1)
    d = local[:, :1] * ax + local[:, 1:2] * ay + local[:, 2:] * az
    o, lens_area = _lens_points(c, rng, N)
    out = _run(device, "camera_test_we", c, np.concatenate([o, d], 1), 4)
    we, pdf = out[:, 0], out[:, 1]
    cos = local[:, 2]
    inside = np.isfinite(out[:, 2])
    assert inside.mean() > 0.05
    assert np.all(we[~inside] == 0) and np.all(pdf[~inside] == 0)
    # int We cos dw dA_lens = 1 and int pdf_dir dw = 1; Monte Carlo, relative SE < 0.5% here
    est_we = lens_area * np.pi * np.mean(we)          # We cos / (cos / pi), per lens area
    est_pdf = np.pi * np.mean(np.where(cos > 0, pdf / cos, 0))
    assert est_we == pytest.approx(1.0, rel=0.02), est_we
    assert est_pdf == pytest.approx(1.0, rel=0.02), est_pdf
    # We = pdf_dir / (lens_area cos): the same film, as BDPT's camera vertex needs
    np.testing.assert_allclose(we[inside], pdf[inside] / (lens_area * cos[inside]), rtol=1e-4)


def _random_camera_rays(device, cam, c, rng, n):
    """Film positions uniform over the film and lens samples -> (film, camera_test_roundtrip
    output: ray origin, direction, film position recovered from the ray)."""
    film = rng.random((n, 2)) * [cam.width, cam.height]
    data = np.concatenate([film, rng.random((n, 2))], 1)
    return film, _run(device, "camera_test_roundtrip", c, data, 8)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_film_position_inverts_camera_ray(device, name):
    cam, c = _camera(name)
    film, out = _random_camera_rays(device, cam, c, np.random.default_rng(8), 20_000)
    assert np.all(np.isfinite(out[:, 6]))
    np.testing.assert_allclose(out[:, 6:8], film, atol=2e-3 * max(cam.width, cam.height) / 64)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_lens_sampling_finds_the_ray_through_the_point(device, name):
    cam, c = _camera(name)
    rng = np.random.default_rng(9)
    # points on camera rays through random film positions, at random depths
    _, rays = _random_camera_rays(device, cam, c, rng, 5000)
    depth = 1.0 + 4.0 * rng.random(5000)
    p = rays[:, :3] + rays[:, 3:6] * depth[:, None]
    out = _run(device, "camera_test_sample_wi", c, np.concatenate([p, rng.random((5000, 2))], 1), 12)
    ok = out[:, 11] > 0
    assert ok.mean() > 0.9
    p_lens, wi, dist, pdf_w, we, fxy = out[:, :3], out[:, 3:6], out[:, 6], out[:, 7], out[:, 8], out[:, 9:11]
    np.testing.assert_allclose(p_lens[ok] - p[ok], wi[ok] * dist[ok, None], atol=1e-4 * (1 + dist.max()))
    _, _, _, az = _frame(c)
    _, lens_area = _lens_points(c, rng, 1)
    cos_l = -(wi @ az)
    np.testing.assert_allclose(pdf_w[ok], dist[ok] ** 2 / (cos_l[ok] * lens_area), rtol=1e-4)
    # the camera ray from the film position it reports, through that lens point, meets p
    pos, ax, ay, _ = _frame(c)
    r = float(c["aperture_radius"][0])
    back = _run(device, "camera_test_roundtrip", c, np.concatenate([fxy, np.full((5000, 2), 0.5)], 1), 8)  # lens centre
    if r == 0:
        np.testing.assert_allclose(back[ok, 3:6], -wi[ok], atol=2e-4)
    else:
        # thin lens: the reported film position's pinhole ray reaches the same point of the
        # plane of focus as the ray from the lens point through p
        f = float(c["focus_distance"][0])
        d = -wi[ok]
        t = f / (d @ az)
        on_focus = p_lens[ok] + d * t[:, None]
        pin = back[ok, 3:6]
        t2 = f / (pin @ az)
        np.testing.assert_allclose(pos + pin * t2[:, None], on_focus, atol=2e-3 * f)
    assert np.all(we[ok] > 0)
