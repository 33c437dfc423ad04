"""Mitsuba 0.5/0.6 scenes upgraded as Mitsuba 3 upgrades them (mltcl/scene/upgrade.py)."""
import os

import numpy as np
import pytest

import mltcl
from mltcl.errors import SceneError
from mltcl.scene import load_scene
from mltcl.scene.upgrade import snake_case

import test_parser  # the XML-writing and error helpers

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "scenes")


def write(tmp_path, body, name="s.xml", version="0.6.0"):
    return test_parser.write(tmp_path, body, name=name, version=version)


def expect_error(tmp_path, body, marker, *needles, version="0.6.0"):
    return test_parser.expect_error(tmp_path, body, marker, *needles, version=version)


@pytest.mark.parametrize("old, new", [
    ("sampleCount", "sample_count"), ("intIOR", "int_ior"), ("extIOR", "ext_ior"), ("toWorld", "to_world"),
    ("maxDepth", "max_depth"), ("fovAxis", "fov_axis"), ("diffuseReflectance", "diffuse_reflectance"),
    ("radius", "radius"), ("alphaU", "alpha_u"), ("specularReflectance", "specular_reflectance"),
    ("aBcD", "a_bc_d"), ("URL", "URL"), ("already_snake", "already_snake")])
def test_snake_case_as_mitsuba3(old, new):
    assert snake_case(old) == new


def test_cbox_06_is_the_cbox_scene():
    a = load_scene(os.path.join(SCENES, "cbox.xml"))
    b = load_scene(os.path.join(SCENES, "cbox-mitsuba06.xml"))
    assert b.defaults.spp == a.defaults.spp == 64
    assert b.defaults.options == a.defaults.options == {"max_depth": 8}
    assert (b.camera.fov_axis, b.camera.width) == (a.camera.fov_axis, a.camera.width)
    np.testing.assert_array_equal(b.camera.to_world, a.camera.to_world)
    assert [x.reflectance.tolist() for x in b.bsdfs] == [x.reflectance.tolist() for x in a.bsdfs]
    assert len(b.meshes) == len(a.meshes)
    for ma, mb in zip(a.meshes, b.meshes):
        np.testing.assert_array_equal(ma.vertices, mb.vertices)


def test_cbox_06_renders_the_same_image_bit_for_bit():
    # same scene, same seed, same launch schedule: the same float32 image, bit for bit
    images = []
    for name in ("cbox.xml", "cbox-mitsuba06.xml"):
        s = load_scene(os.path.join(SCENES, name))
        s.camera.width = s.camera.height = 64
        images.append(mltcl.render(s, spp=4, seed=7))
    assert images[0].mean() > 0
    assert np.array_equal(images[0], images[1])


def test_pssmlt_and_sampler_names(tmp_path):
    path, _ = write(tmp_path, """
    <integrator type="pssmlt">
        <integer name="maxDepth" value="6"/><float name="pLarge" value="0.25"/>
        <integer name="luminanceSamples" value="50000"/><boolean name="bidirectional" value="false"/>
    </integrator>
    <sensor type="perspective"><sampler type="halton"><integer name="sampleCount" value="12"/>
        <integer name="scramble" value="-1"/></sampler></sensor>""")
    s = load_scene(path)
    assert s.defaults.integrator == "pssmlt"
    assert s.defaults.options == {"max_depth": 6, "p_large": 0.25, "bootstrap": 50000}
    assert s.defaults.spp == 12


def test_uv_offsets_become_to_uv(tmp_path):
    path, _ = write(tmp_path, """
    <texture type="checkerboard" id="chk">
        <float name="uoffset" value="0.25"/><float name="vscale" value="3"/><float name="uscale" value="2"/>
    </texture>
    <bsdf type="diffuse" id="a"><ref name="diffuseReflectance" id="chk"/></bsdf>""")
    s = load_scene(path)
    t = s.bsdfs[0].reflectance
    # to_uv = scale(2, 3) * translate(0.25, 0): uv' = (2 (u + 0.25), 3 v)
    np.testing.assert_allclose(t.to_uv, [[2, 0, 0.5], [0, 3, 0], [0, 0, 1]])


@pytest.mark.parametrize("version", ["0.5.0", "0.6.0"])   # 0.5 and 0.6 share the format
def test_lookat_and_to_world_camel_case(tmp_path, version):
    path, _ = write(tmp_path, version=version, body="""
    <sensor type="perspective"><transform name="toWorld">
        <lookAt origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
        <float name="nearClip" value="0.5"/></sensor>""")
    s = load_scene(path)
    assert s.camera.near_clip == 0.5
    np.testing.assert_allclose(s.camera.to_world[:3, 3], [0, 0, 5])


def test_version_3_files_are_not_upgraded(tmp_path):
    expect_error(tmp_path, """
    <sensor type="perspective"><float name="nearClip" value="0.5"/></sensor>""", "nearClip",
                 'unknown property "nearClip"', version="3.0.0")


def test_included_file_upgraded_by_its_own_version(tmp_path):
    (tmp_path / "old.xml").write_text('<scene version="0.6.0">\n<bsdf type="dielectric" id="g">\n'
                                      '  <float name="intIOR" value="1.7"/>\n</bsdf>\n</scene>\n')
    path, _ = write(tmp_path, '<include filename="old.xml"/>', version="3.0.0")
    assert load_scene(path).bsdfs[0].int_ior == pytest.approx(1.7)
    # a version-less file included from a 0.6 scene is not upgraded (as in Mitsuba 3)
    (tmp_path / "nov.xml").write_text('<scene>\n<bsdf type="dielectric" id="h">\n'
                                      '  <float name="intIOR" value="1.7"/>\n</bsdf>\n</scene>\n')
    path, _ = write(tmp_path, '<include filename="nov.xml"/>', name="m.xml")
    with pytest.raises(SceneError, match=r"nov\.xml:3:.*unknown property \"intIOR\""):
        load_scene(path)


def test_outside_the_subset_errors_name_the_line(tmp_path):
    expect_error(tmp_path, """
    <sensor type="perspective">
        <film type="hdrfilm">
            <integer name="cropOffsetX" value="4"/>
        </film>
    </sensor>""", "cropOffsetX", 'unknown property "crop_offset_x"')
    expect_error(tmp_path, """
    <integrator type="pssmlt">
        <boolean name="twoStage" value="true"/>
    </integrator>""", "twoStage", 'unknown property "two_stage"')
    expect_error(tmp_path, """
    <integrator type="pssmlt">
        <boolean name="bidirectional" value="true"/>
    </integrator>""", "bidirectional", "BDPT", 'set it to "false"')
    expect_error(tmp_path, """
    <integrator type="volpath_simple"/>""", "volpath_simple", 'unsupported integrator type "volpath"')
    expect_error(tmp_path, "", "<scene", 'bad scene version "0.6"', version="0.6")
    expect_error(tmp_path, "", "<scene", "0.3.0", "supported: 0.4.x, 0.5.x, 0.6.x", version="0.3.0")


def test_a_04_file_is_read_as_05_with_its_bump_renamed(tmp_path):
    # Mitsuba 0.6's upgrade_0.5.0.xsl: 0.4 -> 0.5 renames the bsdf "bump" to "bumpmap"
    path, _ = test_parser.write(tmp_path, """
    <texture type="checkerboard" id="h"/>
    <shape type="sphere">
        <bsdf type="bump">
            <ref id="h"/>
            <bsdf type="diffuse"><rgb name="diffuseReflectance" value="0.5"/></bsdf>
        </bsdf>
    </shape>""", version="0.4.0")
    sc = load_scene(path)
    assert any("normal_tex" in b.params for b in sc.bsdfs)
