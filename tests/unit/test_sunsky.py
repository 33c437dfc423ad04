"""The sunsky emitter (mltcl/scene/sunsky.py, built as an envmap by build_emitter.py):
the Hosek-Wilkie sky and the sun against Mitsuba 3.9.1's sunsky radiance at fixed
directions (tests/data/sunsky/mitsuba_ref.npz, made by make_ref.py there), the baked image
keeping the sun disk's power, the sun's position from a place and time, and a sunsky scene
rendering in all five integrators (the image tests against Mitsuba's render are
tests/image/test_features_vs_mitsuba.py's "sunsky")."""
import math
import os

import numpy as np
import pytest

import mltcl
from mltcl.errors import SceneError
from mltcl.scene import load_scene
from mltcl.scene import sunsky as S

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data")
REF = np.load(os.path.join(DATA, "sunsky", "mitsuba_ref.npz"))
SCENE = os.path.join(DATA, "scenes", "features", "sunsky.xml")
# the reference render's mean (tests/refs/features/README.md: Mitsuba 3, 8192 spp)
MITSUBA_MEAN = 0.06324


def _sun(elev_deg):
    el = math.radians(elev_deg)
    return np.array([math.cos(el) * 0.6, math.cos(el) * 0.8, math.sin(el)]), el


@pytest.mark.parametrize("k", range(len(REF["configs"])))
def test_sky_and_sun_match_mitsuba(k):
    turb, alb, elev = REF["configs"][k]
    sun, el = _sun(elev)
    P, R = S.sky_coefficients(turb, alb, el)
    sky = S.sky_radiance(REF["dirs"][k], sun, P, R)
    np.testing.assert_allclose(sky, REF["sky"][k], rtol=2e-5)
    np.testing.assert_allclose(S.sun_radiance(turb, el), REF["sun"][k], rtol=1e-5)


@pytest.mark.parametrize("width", [256, 2048])
def test_bake_keeps_the_sun_power_and_the_sky(width):
    sun, el = _sun(27.3)
    img = S.bake(4.7, 0.8, sun, 0.0, 2.0, S.SUN_APERTURE, width).astype(np.float64)
    h, w = img.shape[:2]
    v = np.arange(h) / (h - 1)
    cell = np.sin(np.pi * v)[:, None, None] * (2 * np.pi / w) * (np.pi / (h - 1))
    omega = 2 * np.pi * (1 - math.cos(math.radians(0.5 * S.SUN_APERTURE)))
    np.testing.assert_allclose((img * cell).sum((0, 1)), 2.0 * S.sun_radiance(4.7, el) * omega, rtol=1e-5)
    # a wider aperture spreads the same power over more texels
    wide = S.bake(4.7, 0.8, sun, 0.0, 2.0, 5.0, width).astype(np.float64)
    np.testing.assert_allclose((wide * cell).sum((0, 1)), (img * cell).sum((0, 1)), rtol=1e-5)
    assert (wide > 0).any(-1).sum() > 4 * (img > 0).any(-1).sum()
    # the sky alone: the model at the texels (the horizon row at half), black below
    sky = S.bake(4.7, 0.8, sun, 1.0, 0.0, S.SUN_APERTURE, width)
    uu, vv = np.meshgrid((np.arange(w) + 0.5) / w, v)
    P, R = S.sky_coefficients(4.7, 0.8, el)
    model = S.sky_radiance(S.texel_dirs(uu.ravel(), vv.ravel()), sun, P, R).reshape(h, w, 3)
    model[h // 2] *= 0.5
    np.testing.assert_allclose(sky, model, rtol=1e-5, atol=1e-9)
    assert np.all(sky[h // 2 + 1:] == 0) and np.all(sky[: h // 2] > 0)


@pytest.mark.parametrize("when,mitsuba", [
    ({}, (0.05138537, 0.69174796, 0.7203085)),
    ({"hour": 17.0}, (-0.19846669, 0.90657943, 0.37245762)),
    ({"latitude": -33.9, "longitude": 18.4, "timezone": 2.0, "year": 2021, "month": 1, "day": 3,
      "hour": 9.5, "minute": 12.0}, (-0.02763422, -0.67666197, 0.7357751)),
])
def test_sun_position_is_mitsubas(when, mitsuba):
    """Mitsuba 3.9.1's sunsky sun direction (sample_direction at the disk's centre) for its
    default place and time, and two others."""
    w = dict(S.DEFAULT_WHEN)
    w.update(when)
    d = S.sun_position(w)
    assert math.degrees(math.acos(min(1.0, float(d @ np.array(mitsuba))))) < 0.05


@pytest.mark.parametrize("integrator", ["path", "bdpt", "pssmlt", "mmlt", "mlt"])
def test_sunsky_scene_renders(integrator, device):
    """At 16 x 16 and 32 spp the image mean is within 3% of Mitsuba's 64 x 64 render's (the
    mean over the image plane does not depend on the resolution)."""
    scene = load_scene(SCENE)
    scene.camera.width, scene.camera.height = 16, 16
    img = np.asarray(mltcl.render(scene, integrator=integrator, spp=32, seed=3, device=device), np.float64)
    assert img.shape[:2] == (16, 16) and np.all(np.isfinite(img)) and np.all(img >= 0)
    assert abs(img[..., :3].mean() / MITSUBA_MEAN - 1) < 0.03


def _xml(tmp_path, emitter, version="3.0.0"):
    p = tmp_path / "s.xml"
    p.write_text(f'<scene version="{version}"><shape type="sphere"><bsdf type="diffuse"/></shape>'
                 f'{emitter}</scene>')
    return str(p)


def test_sunsky_errors_name_the_parameter(tmp_path):
    with pytest.raises(SceneError, match="turbidity must be in"):
        load_scene(_xml(tmp_path, '<emitter type="sunsky"><float name="turbidity" value="11"/></emitter>'))
    with pytest.raises(SceneError, match="give sun_direction or a place and time"):
        load_scene(_xml(tmp_path, '<emitter type="sunsky"><vector name="sun_direction" value="0,0,1"/>'
                                  '<float name="hour" value="12"/></emitter>'))


def test_06_sky_has_y_up(tmp_path):
    """A 0.6 file's sky: the zenith is +y (the image's top row, after its to_world)."""
    e = [x for x in load_scene(_xml(tmp_path, '<emitter type="sky"><vector name="sunDirection" '
                                              'value="0, 1, 0.3"/><integer name="resolution" value="64"/>'
                                              '</emitter>', "0.6.0")).emitters if x.kind == "envmap"][0]
    np.testing.assert_allclose(e.to_world[:3, :3] @ np.array([0.0, 1.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)
    assert e.data.shape == (33, 64, 3) and e.data.max() < 1.0           # sky only: no sun texels


def test_06_sun_from_time_is_06s():
    """Mitsuba 0.6 (src/emitters/sunsky/sunmodel.h): toSphere(zenith, azimuth) = (sin az sin z,
    cos z, -cos az sin z) in its +y-up frame, the azimuth not shifted by pi as Mitsuba 3's."""
    w = dict(S.DEFAULT_WHEN)
    m3 = S.sun_position(w)                       # Mitsuba 3: (sin z cos(az - pi), sin z sin(az - pi), cos z)
    zen, az = math.acos(m3[2]), math.atan2(-m3[1], -m3[0])
    v06 = np.array([math.sin(az) * math.sin(zen), math.cos(zen), -math.cos(az) * math.sin(zen)])
    np.testing.assert_allclose(S.ENV_TO_SKY.T @ S.sun_position(w, legacy=True), v06, atol=1e-12)
    assert abs(m3 @ S.sun_position(w, legacy=True)) < 0.999      # the two conventions differ
