"""Motion blur: a sphere moving over the shutter renders as the time average of static
renders (time is one more sampled dimension, in the path tracer and in PSSMLT)."""
import numpy as np
import pytest

import mltcl
from mltcl.scene.mitsuba_xml import load_string

SCENE = """<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="3"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <float name="shutter_open" value="0"/><float name="shutter_close" value="1"/>
    <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="48"/><integer name="height" value="32"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale value="3"/><translate z="-1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="0.8"/><rotate x="1" angle="90"/><translate y="1.5" z="0.5"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>
  <shape type="sphere">
    <float name="radius" value="0.35"/>
    {motion}
    <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.3, 0.2"/></bsdf>
  </shape>
</scene>"""

X0, X1 = -0.7, 0.7


def _moving():
    return SCENE.format(motion=f"""<animation name="to_world">
      <transform time="0"><translate x="{X0}"/></transform>
      <transform time="1"><translate x="{X1}"/></transform></animation>""")


def _static(x):
    return SCENE.format(motion=f'<transform name="to_world"><translate x="{x}"/></transform>')


def _tiles(img, t=8):
    h, w, _ = img.shape
    return img.reshape(h // t, t, w // t, t, 3).mean((1, 3))


@pytest.fixture(scope="module")
def static_average(device):
    # midpoint rule over 16 shutter times; independent seeds per time
    K = 16
    imgs = [mltcl.render(load_string(_static(X0 + (X1 - X0) * (k + 0.5) / K)), integrator="path",
                         spp=64, seed=100 + k, device=device) for k in range(K)]
    return np.mean(imgs, axis=0)


def test_moving_sphere_is_blurred(device, static_average):
    scene = load_string(_moving())
    assert scene.spheres[0].center_t1 is not None
    img = mltcl.render(scene, integrator="path", spp=1024, seed=1, device=device)
    # the blur: the sphere's colour is spread along x, so the row through its centre is
    # far smoother than any static frame, and matches the time average tile by tile.
    a, b = _tiles(img), _tiles(static_average)
    # each side has 1024 samples per pixel, 64 per tile-pixel: a tile mean (64 px) has a
    # relative SE ~1%; plus the midpoint-rule error of 16 times on edge tiles. 6% catches
    # a missing or doubled motion, and the global mean must agree within 1.5%.
    assert np.allclose(a, b, rtol=0.06, atol=0.004), np.abs(a - b).max()
    assert abs(img.mean() / static_average.mean() - 1) < 0.015


def test_moving_sphere_pssmlt_matches(device, static_average):
    img = mltcl.render(load_string(_moving()), integrator="pssmlt", spp=256, seed=2, device=device,
                       chains=1024, bootstrap=1 << 16)
    a, b = _tiles(img), _tiles(static_average)
    assert abs(img.mean() / static_average.mean() - 1) < 0.03
    # MLT pixels are correlated: compare 8x8 tiles loosely (catches a frozen time coordinate,
    # which would leave the sphere sharp at one position and the tiles off by far more)
    assert np.median(np.abs(a - b) / (b + 0.01)) < 0.08
