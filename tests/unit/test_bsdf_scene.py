"""BSDF scene elements: the plug-ins' declarations and builders (mltcl/scene/bsdfs/) and
the BSDF parts of the Mitsuba 0.6 upgrade."""
import numpy as np
import pytest

import mltcl
from mltcl.compile import BSDF_TYPES, compile_scene
from mltcl.scene import load_dict, load_scene
from mltcl.scene.bsdf_plugin import BSDF_PLUGINS, dispatch_header

import test_parser  # the XML-writing and error helpers


def test_every_declared_bsdf_has_a_builder_and_a_case():
    from mltcl.scene.registry import types_of
    text = dispatch_header()
    codes = sorted(p.code for p in BSDF_PLUGINS.values())
    assert codes == sorted(set(codes)) and BSDF_TYPES == {n: p.code for n, p in BSDF_PLUGINS.items()}
    for name, p in BSDF_PLUGINS.items():
        assert name in types_of("bsdf")
        assert f"case MLT_BSDF_{name.upper()}: return {name}_sample(" in text
        assert (f"return {name}_eval(" in text) != p.all_delta


def _bsdf(body, version="3.0.0", tmp_path=None):
    return load_scene(test_parser.write(tmp_path, body, version=version)[0]).bsdfs


def test_negative_eta_k_are_magnitudes(tmp_path):
    b = _bsdf("""<bsdf type="conductor"><rgb name="eta" value="-0.2, 0.5, 1.1"/>
                 <rgb name="k" value="3, -2.5, 2"/></bsdf>""", tmp_path=tmp_path)[0]
    np.testing.assert_allclose(b.eta, [0.2, 0.5, 1.1])
    np.testing.assert_allclose(b.k, [3, 2.5, 2])


def test_06_ext_eta_divides_eta_and_k(tmp_path):
    b = _bsdf("""<bsdf type="roughconductor"><rgb name="eta" value="0.2, 0.5, 1.1"/>
                 <rgb name="k" value="3, 2.5, 2"/><float name="extEta" value="1.333"/>
                 <float name="alpha" value="0.2"/></bsdf>""", version="0.6.0", tmp_path=tmp_path)[0]
    np.testing.assert_allclose(b.eta, np.array([0.2, 0.5, 1.1]) / 1.333)
    np.testing.assert_allclose(b.k, np.array([3, 2.5, 2]) / 1.333)


def test_06_alpha_on_smooth_bsdfs_is_dropped(tmp_path):
    bs = _bsdf("""<bsdf type="conductor"><float name="alpha" value="0.2"/></bsdf>
                  <bsdf type="dielectric"><string name="distribution" value="ggx"/>
                  <float name="alphaU" value="0.1"/></bsdf>""", version="0.6.0", tmp_path=tmp_path)
    assert [b.kind for b in bs] == ["conductor", "dielectric"]
    # in a Mitsuba 3 file it stays an error naming the property
    test_parser.expect_error(tmp_path, """
    <bsdf type="conductor"><float name="alpha" value="0.2"/></bsdf>""", "alpha", 'unknown property "alpha"')


@pytest.mark.parametrize("kind, hint", [("roughcoating", "roughplastic")])
def test_06_bsdfs_without_a_mitsuba3_form(tmp_path, kind, hint):
    test_parser.expect_error(tmp_path, f"""
    <bsdf type="{kind}"/>""", kind, f'unsupported bsdf type "{kind}"', hint, version="0.6.0")


def test_06_mixturebsdf_of_two_is_their_blendbsdf(tmp_path):
    parts = """<bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.6"/></bsdf>
               <bsdf type="roughconductor"><float name="alpha" value="0.3"/></bsdf>"""
    mix = _bsdf(f"""<bsdf type="mixturebsdf"><string name="weights" value="0.3, 0.7"/>{parts}</bsdf>""",
                version="0.6.0", tmp_path=tmp_path)[-1]
    blend = _bsdf(f"""<bsdf type="blendbsdf"><float name="weight" value="0.7"/>{parts}</bsdf>""",
                  tmp_path=tmp_path)[-1]
    assert mix.kind == blend.kind == "blendbsdf"
    assert mix.params["weight"] == pytest.approx(0.7) and blend.params["weight"] == pytest.approx(0.7)
    assert [b.kind for b in mix.params["subs"]] == ["diffuse", "roughconductor"]
    assert np.array_equal(mix.params["subs"][0].reflectance, blend.params["subs"][0].reflectance)
    for weights, needle in (("0.2, 0.3, 0.5", "only a mixture of two BSDFs"), ("0.5, 0.3", "sum to 1")):
        test_parser.expect_error(tmp_path, f"""
    <bsdf type="mixturebsdf"><string name="weights" value="{weights}"/>{parts}</bsdf>""", "mixturebsdf",
                                 needle, version="0.6.0")


def test_06_ashikhmin_shirley_on_a_roughconductor(tmp_path):
    # 0.6's "as" distribution, a roughconductor's in 0.6 (statistical/test_bsdf.py: ashikhmin-*)
    b = _bsdf("""<bsdf type="roughconductor"><string name="distribution" value="as"/>
                 <float name="alphaU" value="0.8"/><float name="alphaV" value="0.3"/></bsdf>""",
              version="0.6.0", tmp_path=tmp_path)[0]
    assert (b.distribution, b.alpha, b.alpha_v) == ("as", 0.8, 0.3)
    test_parser.expect_error(tmp_path, """
    <bsdf type="roughconductor"><string name="distribution" value="as"/></bsdf>""", "distribution",
                             '"as" is not supported')
    test_parser.expect_error(tmp_path, """
    <bsdf type="roughplastic"><string name="distribution" value="as"/></bsdf>""", "distribution",
                             '"as" is not supported', version="0.6.0")


def test_microfacet_roughness_forms(tmp_path):
    bs = _bsdf("""<bsdf type="roughdielectric"><float name="alpha_u" value="0.1"/>
                  <float name="alpha_v" value="0.3"/></bsdf>
                  <bsdf type="roughconductor"><texture type="checkerboard" name="alpha">
                  <rgb name="color0" value="0.1"/><rgb name="color1" value="0.4"/></texture></bsdf>
                  <bsdf type="roughplastic"><float name="alpha" value="0"/></bsdf>""", tmp_path=tmp_path)
    assert (bs[0].alpha, bs[0].alpha_v) == (0.1, 0.3)
    assert bs[1].alpha.kind == "checkerboard"
    test_parser.expect_error(tmp_path, """
    <bsdf type="roughplastic"><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.3"/></bsdf>""",
                             "alpha_v", "anisotropic roughness is not supported by roughplastic")


def test_mask_null_bump_normal_wrappers(tmp_path):
    import shutil
    import os
    src = os.path.join(os.path.dirname(__file__), "..", "data", "scenes", "bsdfs")
    for f in ("bumps.png", "normals.png"):
        shutil.copy(os.path.join(src, f), tmp_path / f)
    bs = _bsdf("""<bsdf type="mask"><float name="opacity" value="0.5"/>
                  <bsdf type="mask"><float name="opacity" value="0.4"/><bsdf type="diffuse"/></bsdf></bsdf>
                  <bsdf type="null"/>
                  <bsdf type="bumpmap"><texture type="bitmap"><string name="filename" value="bumps.png"/></texture>
                  <float name="scale" value="0.1"/><bsdf type="roughplastic"/></bsdf>
                  <bsdf type="normalmap"><texture type="bitmap" name="normalmap">
                  <string name="filename" value="normals.png"/><boolean name="raw" value="true"/></texture>
                  <bsdf type="twosided"><bsdf type="diffuse"/></bsdf></bsdf>""", tmp_path=tmp_path)
    assert bs[0].opacity == pytest.approx(0.2) and bs[0].kind == "diffuse"
    assert bs[1].opacity == 0.0
    assert bs[2].kind == "roughplastic" and bs[2].params["bump_scale"] == 0.1 and not bs[2].params["normalmap"]
    assert bs[3].twosided and bs[3].params["normalmap"]
    mats = compile_scene(load_scene(test_parser.write(tmp_path, """
    <bsdf type="bumpmap" id="b"><texture type="bitmap"><string name="filename" value="bumps.png"/></texture>
    <bsdf type="diffuse"/></bsdf>
    <shape type="sphere"><ref id="b"/></shape>""")[0])).materials
    assert mats[0]["tex_normal"] != 0xFFFFFFFF and mats[0]["bump_scale"] == 1.0
    test_parser.expect_error(tmp_path, """
    <bsdf type="mask"><float name="opacity" value="1.5"/><bsdf type="diffuse"/></bsdf>""",
                             "opacity", "opacity 1.5 is not in [0, 1]")


def test_blendbsdf_parts_are_materials_of_their_own(tmp_path):
    mats = compile_scene(load_scene(test_parser.write(tmp_path, """
    <bsdf type="blendbsdf" id="b"><float name="weight" value="0.25"/>
    <bsdf type="diffuse"/><bsdf type="twosided"><bsdf type="roughplastic"/></bsdf></bsdf>
    <shape type="sphere"><ref id="b"/></shape>""")[0])).materials
    assert len(mats) == 3 and mats[0]["type"] == BSDF_TYPES["blendbsdf"] and mats[0]["weight"] == 0.25
    assert (mats[mats[0]["sub0"]]["type"], mats[mats[0]["sub1"]]["type"]) == (BSDF_TYPES["diffuse"],
                                                                            BSDF_TYPES["roughplastic"])
    assert mats[mats[0]["sub1"]]["flags"] & 1     # twosided
    test_parser.expect_error(tmp_path, """
    <bsdf type="blendbsdf"><bsdf type="diffuse"/><bsdf type="conductor"/></bsdf>""",
                             'type="conductor"', "blending conductor is not supported")


SPHERE_SCENE = """
<sensor type="perspective"><float name="fov" value="40"/>
 <transform name="toWorld"><lookAt origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
 <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="24"/><rfilter type="box"/></film>
</sensor>
<shape type="sphere"><float name="radius" value="1"/>
 {bsdf}</shape>
<shape type="rectangle"><transform name="toWorld"><scale value="3"/><translate z="-1.5"/></transform>
 <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.5, 0.5"/></bsdf></shape>
<shape type="sphere"><point name="center" x="2" y="2" z="2"/><float name="radius" value="0.4"/>
 <emitter type="area"><rgb name="radiance" value="20, 20, 20"/></emitter></shape>"""


def _means_in_every_integrator(tmp_path, device, bsdf):
    """A 0.6 sphere of BSDF ``bsdf`` (XML) lit by a sphere light off screen: each
    integrator's image mean (seed 3)."""
    path, _ = test_parser.write(tmp_path, SPHERE_SCENE.format(bsdf=bsdf), version="0.6.0")
    means = {}
    for integ, spp in (("path", 256), ("bdpt", 64), ("pssmlt", 256), ("mmlt", 256), ("mlt", 256)):
        img = np.asarray(mltcl.render(load_scene(path), integrator=integ, spp=spp, seed=3, device=device))
        assert np.all(np.isfinite(img))
        means[integ] = img.mean()
    assert means["path"] > 0.03
    return means


def test_06_ashikhmin_shirley_in_every_integrator(tmp_path, device):
    # an anisotropic "as" sphere; the other integrators' image means against the path
    # tracer's (measured at seed 3: bdpt +0.1%, pssmlt +0.4%, mmlt -0.1%, mlt +0.5%)
    means = _means_in_every_integrator(tmp_path, device, """<bsdf type="roughconductor">
  <string name="distribution" value="as"/><float name="alphaU" value="0.15"/><float name="alphaV" value="0.5"/></bsdf>""")
    for integ, m in means.items():
        assert abs(m / means["path"] - 1.0) < 0.03, (integ, m, means["path"])


def test_06_roughdiffuse(tmp_path):
    bs = _bsdf("""<bsdf type="roughdiffuse"><rgb name="diffuseReflectance" value="0.2, 0.4, 0.6"/>
                  <boolean name="useFastApprox" value="true"/></bsdf>
                  <bsdf type="roughdiffuse"><texture type="checkerboard" name="alpha">
                  <rgb name="color0" value="0.1"/><rgb name="color1" value="0.4"/></texture></bsdf>""",
               version="0.6.0", tmp_path=tmp_path)
    assert bs[0].kind == "roughdiffuse" and bs[0].params["fast"] and bs[0].alpha == 0.2
    np.testing.assert_allclose(bs[0].reflectance, [0.2, 0.4, 0.6])
    assert bs[1].alpha.kind == "checkerboard" and not bs[1].params["fast"]
    test_parser.expect_error(tmp_path, """
    <bsdf type="roughdiffuse"><float name="alpha" value="-0.1"/></bsdf>""", "alpha", "alpha", version="0.6.0")


def test_06_roughdiffuse_in_every_integrator(tmp_path, device):
    # Oren-Nayar (0.6's full model, alpha 0.5): image means against the path tracer's
    # (measured at seed 3: see the assertion's bound)
    means = _means_in_every_integrator(tmp_path, device, """<bsdf type="roughdiffuse">
  <rgb name="reflectance" value="0.8, 0.6, 0.4"/><float name="alpha" value="0.5"/></bsdf>""")
    print({k: v / means["path"] - 1.0 for k, v in means.items()})
    for integ, m in means.items():
        assert abs(m / means["path"] - 1.0) < 0.03, (integ, m, means["path"])


def test_06_phong_and_ward(tmp_path):
    bs = _bsdf("""<bsdf type="phong"><rgb name="diffuseReflectance" value="0.8, 0.6, 0.4"/>
                  <rgb name="specularReflectance" value="0.4"/><float name="exponent" value="50"/></bsdf>
                  <bsdf type="ward"><string name="variant" value="Ward-Duer"/>
                  <float name="alphaU" value="0.1"/><float name="alphaV" value="0.3"/></bsdf>
                  <bsdf type="ward"/>""", version="0.6.0", tmp_path=tmp_path)
    # phong: 0.8 + 0.4 > 1: both scaled by 1 / 1.2 (0.6's ensureEnergyConservation)
    np.testing.assert_allclose(bs[0].diffuse_reflectance, np.array([0.8, 0.6, 0.4]) / 1.2)
    np.testing.assert_allclose(bs[0].specular_reflectance, np.full(3, 0.4 / 1.2))
    assert bs[0].params["exponent"] == 50.0
    lum = np.array([0.212671, 0.715160, 0.072169])
    assert bs[0].params["spec_weight"] == pytest.approx(0.4 / (0.4 + lum @ [0.8, 0.6, 0.4]))
    assert (bs[1].params["variant"], bs[1].alpha, bs[1].alpha_v) == ("ward-duer", 0.1, 0.3)
    assert (bs[2].params["variant"], bs[2].alpha, bs[2].alpha_v) == ("balanced", 0.1, 0.1)
    np.testing.assert_allclose(bs[2].specular_reflectance, 0.2)
    mats = compile_scene(load_scene(test_parser.write(tmp_path, """
    <bsdf type="ward" id="w"><string name="variant" value="ward-duer"/></bsdf>
    <shape type="sphere"><ref id="w"/></shape>""", version="0.6.0")[0])).materials
    assert mats[0]["type"] == BSDF_TYPES["ward"] and mats[0]["distribution"] == 1
    test_parser.expect_error(tmp_path, """
    <bsdf type="ward"><string name="variant" value="duer"/></bsdf>""", "variant", 'variant "duer" is not supported',
                             version="0.6.0")


@pytest.mark.parametrize("bsdf", [
    """<bsdf type="phong"><rgb name="diffuseReflectance" value="0.5, 0.4, 0.3"/>
  <rgb name="specularReflectance" value="0.4"/><float name="exponent" value="40"/></bsdf>""",
    """<bsdf type="ward"><rgb name="diffuseReflectance" value="0.3, 0.3, 0.5"/>
  <rgb name="specularReflectance" value="0.5"/><float name="alphaU" value="0.1"/><float name="alphaV" value="0.3"/></bsdf>"""],
    ids=["phong", "ward"])
def test_06_phong_ward_in_every_integrator(tmp_path, device, bsdf):
    # image means against the path tracer's (measured at seed 3: docs/bsdfs.md)
    means = _means_in_every_integrator(tmp_path, device, bsdf)
    print({k: v / means["path"] - 1.0 for k, v in means.items()})
    for integ, m in means.items():
        assert abs(m / means["path"] - 1.0) < 0.03, (integ, m, means["path"])


def test_06_coating(tmp_path):
    bs = _bsdf("""<bsdf type="coating" id="c"><float name="intIOR" value="1.7"/><float name="thickness" value="5"/>
                  <rgb name="sigmaA" value="0.1, 0.2, 0.5"/>
                  <bsdf type="twosided"><bsdf type="roughconductor"><float name="alpha" value="0.1"/></bsdf></bsdf>
                  </bsdf>""", version="0.6.0", tmp_path=tmp_path)
    c = bs[-1]
    assert c.kind == "coating" and c.int_ior == 1.7 and c.params["nested"].kind == "roughconductor"
    np.testing.assert_allclose(c.params["tau"], [0.5, 1.0, 2.5])
    mats = compile_scene(load_scene(test_parser.write(tmp_path, """
    <bsdf type="coating" id="c"><rgb name="sigmaA" value="0.5"/><bsdf type="diffuse"/></bsdf>
    <shape type="sphere"><ref id="c"/></shape>""", version="0.6.0")[0])).materials
    assert len(mats) == 2 and mats[0]["type"] == BSDF_TYPES["coating"]
    assert mats[mats[0]["sub0"]]["type"] == BSDF_TYPES["diffuse"]
    assert mats[0]["ior"] == pytest.approx(1.5046 / 1.000277, rel=1e-3)     # 0.6's default bk7 / air
    assert mats[0]["spec_weight"] == pytest.approx(1 / (1 + np.exp(-1.0)))
    test_parser.expect_error(tmp_path, """
    <bsdf type="coating"><bsdf type="dielectric"/></bsdf>""", 'type="dielectric"', "coating dielectric is not supported",
                             version="0.6.0")


def test_06_coating_in_every_integrator(tmp_path, device):
    # a coated rough copper sphere with absorption (the published iyui-coating-testball's
    # material): image means against the path tracer's (measured at seed 3: docs/bsdfs.md)
    means = _means_in_every_integrator(tmp_path, device, """<bsdf type="coating">
  <float name="intIOR" value="1.7"/><float name="thickness" value="2"/><rgb name="sigmaA" value="0.1, 0.2, 0.5"/>
  <bsdf type="roughconductor"><string name="material" value="Cu"/><float name="alpha" value="0.2"/></bsdf></bsdf>""")
    print({k: v / means["path"] - 1.0 for k, v in means.items()})
    for integ, m in means.items():
        assert abs(m / means["path"] - 1.0) < 0.03, (integ, m, means["path"])
