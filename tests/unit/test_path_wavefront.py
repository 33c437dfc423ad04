"""The wavefront path tracer (mltcl/integrators/wavefront.py, kernels/integrators/path_wavefront.cl)
renders the megakernel's image bit for bit: several seeds, a sample count its units do not
divide, a unit cut into several chunks, a render resumed from a checkpoint, spheres, conductors
and dielectrics (at these sizes no ray meets an edge two triangles share, where the
traversals may report either triangle: wavefront.py); the wavefront
setting's rule (which renders qualify, auto / on / off) and its errors."""
import os
import subprocess
import sys

import numpy as np
import pytest

import mltcl
from mltcl.errors import ParameterError
from mltcl.integrators import wavefront as W
from mltcl.render_context import RenderContext

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _scene(name="cbox", w=40, h=24):
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", f"{name}.xml"))
    sc.camera.width, sc.camera.height = w, h
    return sc


def _render(device, mode, **kw):
    kw = {"integrator": "path", "spp": 5, "seed": 7, **kw}
    return mltcl.render(kw.pop("scene", None) or _scene(), device=device, wavefront=mode, return_result=True, **kw)


def _same(a, b):
    bad = int((a.image != b.image).any(-1).sum())
    assert bad == 0, f"{bad} pixels differ, max |diff| {np.abs(a.image - b.image).max()}"


@pytest.mark.parametrize("seed", [1, 7, 123456])
def test_wavefront_equals_megakernel(device, seed):
    # 5 spp: units of 1, 2 and 2 samples (the last one cut)
    a, b = _render(device, "on", seed=seed), _render(device, "off", seed=seed)
    assert a.stats["wavefront"] is True and b.stats["wavefront"] is False
    assert float(a.image.mean()) > 0.01          # not an image of zeros
    _same(a, b)


def _metal_spheres(tmp_path):
    """cbox-spheres with its glass a gold conductor (eta, k per channel) and its mirror sphere's
    normals flipped (seen from outside: the conductor's back, black)"""
    xml = open(os.path.join(ROOT, "scenes", "cbox-spheres.xml")).read()
    glass = xml[xml.index('<bsdf type="dielectric" id="glass">'):]
    glass = glass[:glass.index("</bsdf>") + len("</bsdf>")]
    mirror = '<shape type="sphere" id="mirror-sphere">'
    assert glass and mirror in xml
    xml = xml.replace(glass, '<bsdf type="conductor" id="glass"><string name="material" value="Au"/></bsdf>')
    xml = xml.replace(mirror, mirror + '<boolean name="flip_normals" value="true"/>')
    path = tmp_path / "metal-spheres.xml"
    path.write_text(xml)
    sc = mltcl.load_scene(str(path))
    sc.camera.width, sc.camera.height = 40, 24
    return sc


def _glass_box(tmp_path):
    """cbox with a glass cube (triangles, ior 1.5, a tinted transmittance) and a glass sphere
    of ior 1.33 inside a mirror-free room"""
    xml = open(os.path.join(ROOT, "scenes", "cbox.xml")).read()
    glass = ('<bsdf type="dielectric" id="wf-glass"><float name="int_ior" value="1.5"/>'
             '<rgb name="specular_transmittance" value="0.9, 0.8, 0.7"/></bsdf>'
             '<bsdf type="dielectric" id="wf-water"><float name="int_ior" value="1.33"/></bsdf>'
             '<shape type="cube"><transform name="to_world"><scale value="0.25"/><translate x="0.3" y="-0.6" z="0.2"/>'
             '</transform><ref id="wf-glass"/></shape>'
             '<shape type="sphere"><point name="center" x="-0.35" y="-0.55" z="-0.2"/><float name="radius" value="0.3"/>'
             '<ref id="wf-water"/></shape>')
    path = tmp_path / "glass-box.xml"
    path.write_text(xml.replace("</scene>", glass + "</scene>"))
    sc = mltcl.load_scene(str(path))
    sc.camera.width, sc.camera.height = 40, 24
    return sc


@pytest.mark.parametrize("name", ["ajar", "metal-spheres", "cbox-spheres", "glass-box"])
def test_spheres_and_delta_bsdfs_equal_megakernel(device, name, tmp_path):
    # ajar: a brass mirror sphere (material none, Fresnel term 1); metal-spheres: gold (the
    # per-channel Fresnel term) and a sphere with flipped normals; cbox-spheres: a glass and
    # a mirror sphere; glass-box: a glass cube of triangles and a water sphere
    make = {"metal-spheres": _metal_spheres, "glass-box": _glass_box}.get(name)
    sc = make(tmp_path) if make else _scene(name)
    a, b = _render(device, "on", scene=sc, spp=4), _render(device, "off", scene=sc, spp=4)
    assert a.stats["wavefront"] is True
    assert float(a.image.mean()) > 0.01
    _same(a, b)


def test_chunks_equal_megakernel(device, monkeypatch):
    # queues of 333 paths: each unit of 960 or more paths goes through several chunks
    monkeypatch.setattr(W, "CHUNK", 333)
    _same(_render(device, "on", spp=6, max_depth=5), _render(device, "off", spp=6, max_depth=5))


def test_hide_emitters_and_short_paths_equal_megakernel(device):
    for kw in ({"max_depth": 1}, {"max_depth": 2}, {"hide_emitters": True, "rr_depth": 1}):
        _same(_render(device, "on", spp=3, **kw), _render(device, "off", spp=3, **kw))


def test_resumed_wavefront_equals_uninterrupted_megakernel(device, tmp_path):
    ck = tmp_path / "w.ckpt"
    first = _render(device, "on", spp=7, checkpoint=str(ck))
    assert first.stats["wavefront"] is True
    more = mltcl.render(_scene(), spp=20, device=device, resume=str(ck), return_result=True)
    assert more.stats["wavefront"] is True and more.stats["resumed_from_spp"] == 7
    _same(more, _render(device, "off", spp=20))


def _reason(device, name, **camera):
    sc = _scene(name, 8, 8)
    for k, v in camera.items():
        setattr(sc.camera, k, v)
    ctx = RenderContext(sc, device)
    return W.scene_reason(ctx.packed, ctx.rfilter, False)


def test_which_scenes_qualify(device):
    assert _reason(device, "cbox") is None
    assert _reason(device, "ajar") is None
    assert _reason(device, "cbox-spheres") is None
    assert "not `diffuse`, `conductor` or `dielectric`" in _reason(device, "materials")
    assert "filter" in _reason(device, "cbox", rfilter="tent")
    assert "thin lens" in _reason(device, "cbox", kind="thinlens", aperture_radius=0.05)
    ctx = RenderContext(_scene("cbox", 8, 8), device)
    assert "manifold_nee" in W.scene_reason(ctx.packed, ctx.rfilter, True)


def test_auto_uses_the_wavefront_where_it_qualifies(device):
    if not device.is_cpu or device.is_gpu:
        assert _render(device, "auto", spp=1).stats["wavefront"] is False
        return
    assert _render(device, "auto", spp=1).stats["wavefront"] is True
    assert _render(device, "auto", spp=1, scene=_scene("materials")).stats["wavefront"] is False
    assert _render(device, "auto", spp=1, manifold_nee=True).stats["wavefront"] is False


def test_gpu_devices_do_not_qualify():
    class Gpu:
        name, is_cpu, is_gpu = "Some GPU", False, True

    assert "not a CPU" in W.device_reason(Gpu())
    with pytest.raises(ParameterError, match="not a CPU"):
        W.use_wavefront("on", _packed_cbox(), "box", False, [Gpu()])
    assert W.use_wavefront("auto", _packed_cbox(), "box", False, [Gpu()]) is False
    assert W.use_wavefront("off", _packed_cbox(), "box", False, []) is False


def _packed_cbox():
    from mltcl.compile import compile_scene
    return compile_scene(_scene("cbox", 8, 8), bvh_width=8)


def test_setting_errors(device):
    with pytest.raises(ParameterError, match="wavefront must be auto, on or off"):
        _render(device, "sometimes", spp=1)
    with pytest.raises(ParameterError, match="wavefront on: .*not `diffuse`, `conductor` or `dielectric`"):
        _render(device, "on", spp=1, scene=_scene("materials", 8, 8))


def test_cli_wavefront_on_for_a_scene_that_does_not_qualify(tmp_path):
    p = subprocess.run([sys.executable, "-m", "mltcl", "render", os.path.join(ROOT, "scenes", "materials.xml"),
                        "--spp", "1", "--wavefront", "on", "-q", "-o", str(tmp_path / "x.exr")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode != 0
    assert "wavefront on" in p.stderr and "`dielectric`" in p.stderr and "Traceback" not in p.stderr
