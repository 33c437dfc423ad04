"""First-hit AOVs (mltcl/aov.py, kernels/integrators/aov.cl) with Mitsuba's channel names,
and denoising through Open Image Denoise (the [denoise] extra; skipped without pyoidn)."""
import os
import sys

import numpy as np
import OpenImageIO as oiio
import pytest

import mltcl
from mltcl.aov import channel_names, parse_aovs
from mltcl.cli import main
from mltcl.errors import MissingDependencyError, ParameterError

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")

# a camera at the origin looking down +z at a plane z = 2 (diffuse or mirror), the
# left half of the view beyond the plane's edge x > 0 seeing nothing
PLANE = """<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="60"/>
    <transform name="to_world"><lookat origin="0, 0, 0" target="0, 0, 1" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="8"/></film></sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale x="1" y="4"/><rotate y="1" angle="180"/><translate x="-1" z="2"/></transform>
    <bsdf type="{bsdf}"><rgb name="{prop}" value="0.2, 0.4, 0.6"/></bsdf>
  </shape>
</scene>"""


def plane(tmp_path, bsdf="diffuse", prop="reflectance"):
    p = tmp_path / f"{bsdf}.xml"
    p.write_text(PLANE.format(bsdf=bsdf, prop=prop))
    return mltcl.load_scene(str(p))


def test_names_as_mitsuba_aov_integrator():
    assert parse_aovs("albedo,normal,depth") == [("albedo", "albedo"), ("nn", "sh_normal"), ("dd", "depth")]
    assert channel_names(parse_aovs("albedo, nn:sh_normal ,dd.y:depth")) == [
        "albedo.R", "albedo.G", "albedo.B", "nn.X", "nn.Y", "nn.Z", "dd.y.T"]
    for bad, msg in (("foo", "unknown AOV"), ("x:uv", "bad AOV"), ("albedo,albedo", "twice"), ("albedo,,depth", "empty")):
        with pytest.raises(ParameterError, match=msg):
            parse_aovs(bad)


def test_values_on_a_plane(tmp_path):
    a = mltcl.render_aovs(plane(tmp_path), "albedo,normal,depth", spp=4)
    h, w = a["dd.T"].shape
    assert (h, w) == (8, 16)
    # Mitsuba's image left is +x: the plane covers x in [-2, 0], the right half of the image
    left, right = slice(0, w // 2 - 1), slice(w // 2 + 1, w)
    for k in a:
        assert np.all(a[k][:, left] == 0), k                       # no surface: zeros
    np.testing.assert_allclose(a["albedo.R"][:, right], 0.2, rtol=1e-6)   # diffuse: its reflectance
    np.testing.assert_allclose(a["albedo.B"][:, right], 0.6, rtol=1e-6)
    np.testing.assert_allclose(a["nn.Z"][:, right], -1.0, atol=1e-6)      # facing the camera
    # depth = distance along the ray = 2 / cos(angle to the axis), at least 2
    d = a["dd.T"][:, right]
    assert d.min() >= 2.0 - 1e-5 and d.max() < 2.0 / np.cos(np.radians(45))
    mirror = mltcl.render_aovs(plane(tmp_path, "conductor", "specular_reflectance"), "albedo", spp=2)
    assert all(np.all(v == 0) for v in mirror.values())                   # a delta BSDF: albedo 0


def test_aovs_do_not_depend_on_the_integrator(tmp_path):
    s = mltcl.load_scene(TINY, res=16)
    a = mltcl.render(s, spp=1, seed=3, aovs="albedo,normal,depth", return_result=True).aovs
    b = mltcl.render(s, integrator="pssmlt", spp=1, chains=64, bootstrap=256, seed=3,
                     aovs="albedo,normal,depth", return_result=True).aovs
    c = mltcl.render_aovs(s, seed=3)
    assert list(a) == list(c) == channel_names(parse_aovs("albedo,normal,depth"))
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
        np.testing.assert_array_equal(a[k], c[k])


def test_cli_writes_named_exr_channels(tmp_path, capsys):
    out = tmp_path / "a.exr"
    assert main(["render", TINY, "--spp", "1", "-D", "res=16", "-q", "--seed", "3", "--aov", "albedo,normal,depth",
                 "--aov-spp", "8", "-o", str(out)]) == 0
    inp = oiio.ImageInput.open(str(out))
    names = list(inp.spec().channelnames)
    px = inp.read_image(0, 0, 0, len(names), oiio.FLOAT)
    inp.close()
    assert names[:3] == ["R", "G", "B"] and sorted(names[3:]) == sorted(channel_names(parse_aovs("albedo,normal,depth")))
    ref = mltcl.render_aovs(mltcl.load_scene(TINY, res=16), spp=8, seed=3)
    for k, v in ref.items():
        np.testing.assert_array_equal(px[:, :, names.index(k)], v)
    np.testing.assert_array_equal(mltcl.read_image(out)[:, :, :3],
                                  mltcl.render(mltcl.load_scene(TINY, res=16), spp=1, seed=3))
    assert main(["render", TINY, "--spp", "1", "-D", "res=8", "-q", "--aov", "albedo", "-o",
                 str(tmp_path / "a.png")]) == 1
    assert "EXR" in capsys.readouterr().err


def test_denoise_without_pyoidn_names_the_extra(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pyoidn", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'mltcl\[denoise\]'"):
        mltcl.denoise(np.zeros((4, 4, 3), np.float32))
    assert main(["render", TINY, "--spp", "1", "-D", "res=8", "-q", "--denoise", "-o", str(tmp_path / "d.exr")]) == 1
    assert "mltcl[denoise]" in capsys.readouterr().err and not (tmp_path / "d.exr").exists()


def test_denoising_brings_a_noisy_render_closer_to_the_reference(tmp_path):
    pytest.importorskip("pyoidn")
    s = mltcl.load_scene(TINY, res=48)
    ref = mltcl.render(s, spp=1024, seed=11)
    res = mltcl.render(s, spp=2, seed=1, denoise=True, return_result=True)
    # below the light (OIDN spreads the few pixels of the bright emitter into a halo, which
    # dominates the relMSE of a 48-pixel image); fixed seeds, measured 0.061 -> 0.0059
    # (factor 10); a factor of 3 is a safe bound (no denoising, or a broken one, gives ~1)
    below = (0, 12, 48, 48)
    noisy = mltcl.compare(res.noisy, ref, crop=below)["relmse"]
    clean = mltcl.compare(res.image, ref, crop=below)["relmse"]
    assert clean < noisy / 3, (noisy, clean)
    # the guides matter: without them the result differs
    assert not np.array_equal(mltcl.denoise(res.noisy), res.image)
    with pytest.raises(ParameterError, match="albedo guide"):
        mltcl.denoise(res.noisy, normal=np.zeros_like(res.noisy))


def test_cli_denoise_writes_the_noisy_image_too(tmp_path):
    pytest.importorskip("pyoidn")
    out = tmp_path / "d.exr"
    assert main(["render", TINY, "--spp", "2", "-D", "res=16", "-q", "--seed", "1", "--denoise",
                 "-o", str(out)]) == 0
    noisy = mltcl.read_image(tmp_path / "d.noisy.exr")
    np.testing.assert_array_equal(noisy, mltcl.render(mltcl.load_scene(TINY, res=16), spp=2, seed=1))
    inp = oiio.ImageInput.open(str(out))
    assert inp.spec().getattribute("denoiser").startswith("Intel Open Image Denoise")
    inp.close()
    assert not np.array_equal(mltcl.read_image(out), noisy)
