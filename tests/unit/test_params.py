"""Render parameters are checked before any work: clear ParameterErrors."""
import os

import numpy as np
import pytest

import mltcl
from mltcl.errors import ParameterError

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _scene():
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "cbox.xml"))
    sc.camera.width = sc.camera.height = 8
    return sc


@pytest.mark.parametrize("kw", [dict(max_depth=0), dict(max_depth=-2), dict(rr_depth=0), dict(rr_depth=-1),
                                dict(max_depth=2.5), dict(spp=0), dict(spp=-3), dict(spp=None, time=-1.0),
                                dict(spp=None, time=float("nan")), dict(seed=-1), dict(seed=2 ** 32),
                                dict(integrator="nosuch"), dict(chains=4)])
def test_bad_render_parameters(device, kw):
    args = dict(integrator="path", spp=1, device=device)
    args.update(kw)
    with pytest.raises(ParameterError) as e:
        mltcl.render(_scene(), **args)
    assert str(e.value)


def test_unbounded_depth_is_accepted(device):
    img = mltcl.render(_scene(), integrator="path", spp=1, max_depth=-1, device=device)
    assert np.isfinite(img).all() and img.mean() > 0


def test_scene_with_no_shapes_renders_the_environment(device):
    # only a constant emitter: every camera ray misses and sees its radiance
    from mltcl.scene.mitsuba_xml import load_string
    sc = load_string("""<scene version="3.0.0">
      <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/>
        <integer name="height" value="8"/><rfilter type="box"/></film></sensor>
      <emitter type="constant"><rgb name="radiance" value="0.5, 1, 2"/></emitter>
    </scene>""")
    img = mltcl.render(sc, integrator="path", spp=2, device=device)
    assert np.allclose(img, [0.5, 1.0, 2.0])
    img = mltcl.render(sc, integrator="pssmlt", spp=2, device=device, chains=16, bootstrap=256)
    assert np.allclose(img.mean((0, 1)), [0.5, 1.0, 2.0], rtol=1e-4)
