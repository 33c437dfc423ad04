"""Mitsuba XML reader / dict form: values of every supported element and error locations."""
import math
import os

import numpy as np
import pytest

from mltcl.errors import SceneError
from mltcl.scene import load_dict, load_scene
from mltcl.scene import shapes as S
from mltcl.scene.mitsuba_xml import CONDUCTOR_TABLE, look_at

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "scenes")
DATA = os.path.join(ROOT, "tests", "data", "scenes")


def write(tmp_path, body, name="s.xml", version="3.0.0"):
    text = f'<?xml version="1.0"?>\n<scene version="{version}">\n{body}\n</scene>\n'
    p = tmp_path / name
    p.write_text(text)
    return str(p), text


def line_of(text, marker):
    for i, line in enumerate(text.splitlines(), 1):
        if marker in line:
            return i
    raise AssertionError(marker)


def load(tmp_path, body, **params):
    path, _ = write(tmp_path, body)
    return load_scene(path, **params)


def expect_error(tmp_path, body, marker, *needles, version="3.0.0", **params):
    path, text = write(tmp_path, body, version=version)
    with pytest.raises(SceneError) as ei:
        scene = load_scene(path, **params)
        if scene.integrator_error is not None:     # what render(scene) raises first
            raise scene.integrator_error
    msg = str(ei.value)
    assert f"{path}:{line_of(text, marker)}:" in msg, msg
    for n in needles:
        assert n in msg, msg
    return msg


# ----------------------------------------------------------------------------- shipped scenes
@pytest.mark.parametrize("name", ["cbox", "cbox-spheres", "ajar", "slit"])
def test_shipped_scenes_load(name):
    s = load_scene(os.path.join(SCENES, name + ".xml"))
    assert s.camera.width == 256 and s.camera.height == 256
    assert s.camera.rfilter == "box" and s.camera.fov_axis == "smaller"
    assert s.defaults.spp == 64 and s.defaults.integrator == "path"
    assert len([e for e in s.emitters if e.kind == "area"]) == 1
    for m in s.meshes:
        assert 0 <= m.bsdf < len(s.bsdfs)


def test_cbox_values():
    s = load_scene(os.path.join(SCENES, "cbox.xml"))
    cam = s.camera
    assert cam.fov_deg == pytest.approx(39.3077)
    np.testing.assert_allclose(cam.to_world, [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 3.9], [0, 0, 0, 1]],
                               atol=1e-12)
    assert s.defaults.max_depth == 8
    light = [m for m in s.meshes if m.name == "light"][0]
    assert light.emitter is not None
    np.testing.assert_allclose(s.emitters[light.emitter].radiance, [18.387, 13.9873, 6.75357])
    np.testing.assert_allclose(light.vertices.min(0), [-0.23, 0.99, -0.18], atol=1e-12)
    np.testing.assert_allclose(light.vertices.max(0), [0.23, 0.99, 0.20], atol=1e-12)
    # emits downwards: geometric normal of the triangles is -y
    v, f = light.vertices, light.faces
    gn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(gn[:, 1] < 0)
    np.testing.assert_allclose(light.normals, np.tile([0, -1, 0], (4, 1)), atol=1e-12)
    white = s.bsdfs[light.bsdf]
    assert white.kind == "diffuse" and white.id == "white"
    np.testing.assert_allclose(white.reflectance, [0.885809, 0.698859, 0.666422])
    big = [m for m in s.meshes if m.name == "large-box"][0]
    assert big.faces.shape == (12, 3)
    lo, hi = big.vertices.min(0), big.vertices.max(0)
    assert lo[1] == pytest.approx(-0.4 - 0.61) and hi[1] == pytest.approx(-0.4 + 0.61)
    lo, hi = s.bounds()
    np.testing.assert_allclose(hi, [1, 1, 1])


def test_cbox_spheres_and_conductors():
    s = load_scene(os.path.join(SCENES, "cbox-spheres.xml"))
    g = [x for x in s.spheres if x.name == "glass-sphere"][0]
    np.testing.assert_allclose(g.center, [0.42, -0.65, 0.25])
    assert g.radius == pytest.approx(0.35)
    b = s.bsdfs[g.bsdf]
    assert b.kind == "dielectric" and b.int_ior == 1.5 and b.ext_ior == 1.0
    m = s.bsdfs[[x for x in s.spheres if x.name == "mirror-sphere"][0].bsdf]
    assert m.kind == "conductor"
    np.testing.assert_allclose(m.specular_reflectance, [1, 1, 1])


def test_ajar_torus_keeps_file_normals():
    s = load_scene(os.path.join(SCENES, "ajar.xml"))
    t = [m for m in s.meshes if m.name == "torus"][0]
    assert t.vertices.shape == (1152, 3) and t.faces.shape == (2304, 3)
    assert t.normals is not None
    # the file pairs v i with vn i ("f a//a b//b c//c"): compare with the raw file values
    raw_v, raw_n = [], []
    for line in open(os.path.join(SCENES, "meshes", "torus.obj")):
        if line.startswith("v "):
            raw_v.append([float(x) for x in line.split()[1:]])
        elif line.startswith("vn "):
            raw_n.append([float(x) for x in line.split()[1:]])
    raw_v, raw_n = np.array(raw_v), np.array(raw_n)
    raw_n /= np.linalg.norm(raw_n, axis=1, keepdims=True)
    # to_world: rotate x 90 then translate (-0.9, 0.8, 1.2)
    R = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)
    world_v = raw_v @ R.T + [-0.9, 0.8, 1.2]
    for i in (0, 1, 500, 1151):
        j = np.argmin(np.linalg.norm(t.vertices - world_v[i], axis=1))
        np.testing.assert_allclose(t.normals[j], R @ raw_n[i], atol=1e-6)


# ----------------------------------------------------------------------------- transforms
def test_transform_order_and_ops(tmp_path):
    s = load(tmp_path, """
    <shape type="rectangle" id="r">
        <transform name="to_world">
            <scale value="2"/>
            <rotate z="1" angle="90"/>
            <translate value="1, 2, 3"/>
        </transform>
    </shape>
    <shape type="rectangle" id="m">
        <transform name="to_world">
            <matrix value="1 0 0 5  0 1 0 6  0 0 1 7  0 0 0 1"/>
            <scale x="3"/>
        </transform>
    </shape>""")
    r = s.meshes[0]
    # (1,-1,0) -> scale (2,-2,0) -> rot90z (2,2,0) -> +t (3,4,3)
    np.testing.assert_allclose(r.vertices[1], [3, 4, 3], atol=1e-12)
    m = s.meshes[1]
    # matrix first, then scale x by 3: (1,-1,0)->(6,5,7)->(18,5,7)
    np.testing.assert_allclose(m.vertices[1], [18, 5, 7], atol=1e-12)
    assert s.bsdfs[r.bsdf].kind == "diffuse"
    assert r.bsdf == m.bsdf  # default diffuse 0.5 reused
    np.testing.assert_allclose(s.bsdfs[r.bsdf].reflectance, 0.5)


def test_lookat_frame():
    M = look_at([1, 2, 3], [1, 2, 10], [0, 1, 0])
    np.testing.assert_allclose(M[:3, 2], [0, 0, 1])
    np.testing.assert_allclose(M[:3, 0], [1, 0, 0])  # cross(up, z) = x
    np.testing.assert_allclose(M[:3, 1], [0, 1, 0])
    np.testing.assert_allclose(M[:3, 3], [1, 2, 3])


def test_normals_inverse_transpose(tmp_path):
    s = load(tmp_path, """
    <shape type="cube">
        <transform name="to_world"><scale x="1" y="1" z="2"/><rotate x="1" angle="45"/></transform>
    </shape>""")
    m = s.meshes[0]
    v, f = m.vertices, m.faces
    gn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    gn /= np.linalg.norm(gn, axis=1, keepdims=True)
    # vertex normals (flat, duplicated per face) equal the outward geometric normals
    np.testing.assert_allclose(m.normals[f[:, 0]], gn, atol=1e-9)


# ----------------------------------------------------------------------------- shapes
def test_unit_shapes():
    v, f, n, uv = S.cube()
    assert f.shape == (12, 3)
    np.testing.assert_allclose(v.min(0), -1)
    np.testing.assert_allclose(v.max(0), 1)
    gn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    centroid = v[f].mean(1)
    assert np.all(np.sum(gn * centroid, 1) > 0)  # outward
    v, f, n, uv = S.rectangle()
    gn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(gn[:, 2] > 0)
    np.testing.assert_allclose(uv, (v[:, :2] + 1) / 2)
    v, f, n, uv = S.disk()
    assert len(f) >= 64
    gn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(gn[:, 2] > 0)
    area = 0.5 * np.linalg.norm(gn, axis=1).sum()
    assert area == pytest.approx(math.pi, rel=1e-3)


def test_disk_flip_and_face_normals(tmp_path):
    obj = tmp_path / "tri.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n")
    s = load(tmp_path, """
    <shape type="disk"><boolean name="flip_normals" value="true"/></shape>
    <shape type="obj"><string name="filename" value="tri.obj"/></shape>
    <shape type="obj"><string name="filename" value="tri.obj"/><boolean name="face_normals" value="true"/></shape>
    <shape type="obj"><string name="filename" value="tri.obj"/><boolean name="flip_normals" value="true"/></shape>
    """)
    d, a, b, c = s.meshes
    v, f = d.vertices, d.faces
    gn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(gn[:, 2] < 0)
    np.testing.assert_allclose(a.normals, np.tile([0, 0, 1], (3, 1)))
    np.testing.assert_allclose(a.uvs, [[0, 1], [1, 1], [0, 0]])  # Mitsuba flips obj v
    assert b.normals is None
    np.testing.assert_allclose(c.normals, np.tile([0, 0, -1], (3, 1)))
    assert c.faces.tolist() == [[0, 2, 1]]


def test_ply_and_stl_through_trimesh(tmp_path):
    import trimesh
    box = trimesh.creation.box()
    box.export(str(tmp_path / "b.ply"))
    box.export(str(tmp_path / "b.stl"))
    s = load(tmp_path, """
    <shape type="ply"><string name="filename" value="b.ply"/>
        <transform name="to_world"><translate x="10"/></transform></shape>
    <shape type="stl"><string name="filename" value="b.stl"/></shape>""")
    assert len(s.meshes[0].faces) == 12
    np.testing.assert_allclose(s.meshes[0].vertices.min(0), [9.5, -0.5, -0.5])
    assert len(s.meshes[1].faces) == 12


def test_sphere_to_world(tmp_path):
    s = load(tmp_path, """
    <shape type="sphere" id="a">
        <transform name="to_world"><scale value="2"/><rotate y="1" angle="30"/><translate x="1" y="2" z="3"/></transform>
        <boolean name="flip_normals" value="true"/>
    </shape>
    <shape type="sphere" id="b">
        <point name="center" x="1" y="0" z="0"/><float name="radius" value="0.5"/>
        <transform name="to_world"><scale value="3"/></transform>
    </shape>""")
    a, b = s.spheres
    np.testing.assert_allclose(a.center, [1, 2, 3])
    assert a.radius == pytest.approx(2) and a.flip_normals
    np.testing.assert_allclose(b.center, [3, 0, 0])
    assert b.radius == pytest.approx(1.5)


# ----------------------------------------------------------------------------- bsdfs
def test_bsdfs(tmp_path):
    s = load(tmp_path, """
    <bsdf type="dielectric" id="d"><string name="int_ior" value="water"/></bsdf>
    <bsdf type="dielectric" id="d2"/>
    <bsdf type="conductor" id="au"><string name="material" value="Au"/></bsdf>
    <bsdf type="conductor" id="ek"><rgb name="eta" value="0.2, 0.3, 0.4"/><rgb name="k" value="3"/></bsdf>
    <bsdf type="roughconductor" id="rc"><string name="distribution" value="ggx"/>
        <float name="alpha" value="0.3"/><string name="material" value="Cu"/></bsdf>
    <bsdf type="roughconductor" id="rc2"/>
    <bsdf type="plastic" id="pl"><rgb name="diffuse_reflectance" value="0.1, 0.2, 0.3"/>
        <boolean name="nonlinear" value="true"/></bsdf>
    <bsdf type="twosided" id="ts"><bsdf type="diffuse"><spectrum name="reflectance" value="0.7"/></bsdf></bsdf>
    """)
    b = {x.id: x for x in s.bsdfs}
    assert b["d"].int_ior == pytest.approx(1.333) and b["d"].ext_ior == pytest.approx(1.000277)
    assert b["d2"].int_ior == pytest.approx(1.5046)
    np.testing.assert_allclose(b["au"].eta, CONDUCTOR_TABLE["Au"][0])
    np.testing.assert_allclose(b["ek"].k, [3, 3, 3])
    assert b["rc"].distribution == "ggx" and b["rc"].alpha == 0.3
    assert b["rc2"].distribution == "beckmann" and b["rc2"].alpha == 0.1
    assert b["pl"].int_ior == pytest.approx(1.49) and b["pl"].nonlinear
    np.testing.assert_allclose(b["pl"].specular_reflectance, 1)
    assert b["ts"].twosided and b["ts"].kind == "diffuse"
    np.testing.assert_allclose(b["ts"].reflectance, 0.7)


def test_textures(tmp_path):
    import OpenImageIO as oiio
    px = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [128, 128, 128]]], dtype=np.uint8)
    out = oiio.ImageOutput.create(str(tmp_path / "t.png"))
    out.open(str(tmp_path / "t.png"), oiio.ImageSpec(2, 2, 3, oiio.UINT8))
    out.write_image(px)
    out.close()
    s = load(tmp_path, """
    <texture type="checkerboard" id="chk">
        <rgb name="color0" value="0.1"/><rgb name="color1" value="0.9, 0.8, 0.7"/>
        <transform name="to_uv"><scale x="4" y="8"/></transform>
    </texture>
    <bsdf type="diffuse" id="a"><ref name="reflectance" id="chk"/></bsdf>
    <bsdf type="diffuse" id="b">
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="t.png"/><string name="filter_type" value="nearest"/>
        </texture>
    </bsdf>
    <bsdf type="diffuse" id="c">
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="t.png"/><boolean name="raw" value="true"/>
            <string name="wrap_mode" value="clamp"/>
        </texture>
    </bsdf>""")
    b = {x.id: x for x in s.bsdfs}
    t = b["a"].reflectance
    assert t.kind == "checkerboard"
    np.testing.assert_allclose(t.color0, 0.1)
    np.testing.assert_allclose(t.color1, [0.9, 0.8, 0.7])
    np.testing.assert_allclose(t.to_uv, np.diag([4, 8, 1]))
    bm = b["b"].reflectance
    assert bm.kind == "bitmap" and bm.filter_type == "nearest" and bm.data.shape == (2, 2, 3)
    assert bm.data.dtype == np.float32
    np.testing.assert_allclose(bm.data[0, 0], [1, 0, 0], atol=1e-6)
    lin = ((128 / 255 + 0.055) / 1.055) ** 2.4
    np.testing.assert_allclose(bm.data[1, 1], lin, atol=1e-4)
    raw = b["c"].reflectance
    assert raw.wrap_mode == "clamp"
    np.testing.assert_allclose(raw.data[1, 1], 128 / 255, atol=1e-4)


# ----------------------------------------------------------------------------- emitters / sensor
def test_emitters(tmp_path):
    import OpenImageIO as oiio
    env = np.ones((4, 8, 3), dtype=np.float32) * 2.5
    out = oiio.ImageOutput.create(str(tmp_path / "env.exr"))
    out.open(str(tmp_path / "env.exr"), oiio.ImageSpec(8, 4, 3, oiio.FLOAT))
    out.write_image(env)
    out.close()
    s = load(tmp_path, """
    <emitter type="point"><rgb name="intensity" value="10"/>
        <transform name="to_world"><translate x="1" y="2" z="3"/></transform></emitter>
    <emitter type="point"><point name="position" value="4, 5, 6"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
    <emitter type="envmap"><string name="filename" value="env.exr"/><float name="scale" value="2"/>
        <transform name="to_world"><rotate y="1" angle="90"/></transform></emitter>""")
    p1, p2, c, e = s.emitters
    np.testing.assert_allclose(p1.position, [1, 2, 3])
    np.testing.assert_allclose(p1.intensity, 10)
    np.testing.assert_allclose(p2.position, [4, 5, 6])
    np.testing.assert_allclose(c.radiance, 0.5)
    assert e.kind == "envmap" and e.scale == 2 and e.data.shape == (4, 8, 3)
    np.testing.assert_allclose(e.data, 2.5)
    np.testing.assert_allclose(e.to_world[:3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-12)


def test_sensor_film_sampler_integrator(tmp_path):
    s = load(tmp_path, """
    <integrator type="pssmlt"><integer name="max_depth" value="5"/><integer name="rr_depth" value="3"/>
        <boolean name="hide_emitters" value="true"/></integrator>
    <sensor type="thinlens">
        <float name="aperture_radius" value="0.1"/><float name="focus_distance" value="4"/>
        <float name="fov" value="45"/><string name="fov_axis" value="y"/>
        <float name="near_clip" value="0.1"/><float name="far_clip" value="100"/>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="32"/>
            <string name="component_format" value="float32"/>
            <rfilter type="gaussian"><float name="stddev" value="0.25"/></rfilter></film>
        <sampler type="ldsampler"><integer name="sample_count" value="16"/><integer name="seed" value="3"/></sampler>
    </sensor>""")
    c, d = s.camera, s.defaults
    assert c.kind == "thinlens" and c.aperture_radius == 0.1 and c.focus_distance == 4
    assert c.fov_deg == 45 and c.fov_axis == "y" and c.near_clip == 0.1 and c.far_clip == 100
    assert (c.width, c.height, c.rfilter, c.rfilter_stddev) == (64, 32, "gaussian", 0.25)
    assert (d.integrator, d.spp, d.max_depth, d.rr_depth, d.hide_emitters) == ("pssmlt", 16, 5, 3, True)
    s = load(tmp_path, """<sensor type="perspective"><string name="focal_length" value="50mm"/>
        <film type="hdrfilm"><rfilter type="tent"><float name="radius" value="2"/></rfilter></film></sensor>""")
    assert s.camera.fov_axis == "diagonal"
    assert s.camera.fov_deg == pytest.approx(math.degrees(2 * math.atan(math.hypot(36, 24) / 100)))
    assert s.camera.rfilter == "tent" and s.camera.rfilter_radius == 2
    s = load(tmp_path, "")
    assert s.camera.kind == "perspective" and s.defaults.spp == 4


# ----------------------------------------------------------------------------- params / include
def test_defaults_and_overrides(tmp_path):
    body = """
    <default name="r" value="0.3"/>
    <default name="spp" value="8"/>
    <sensor type="perspective"><sampler type="independent"><integer name="sample_count" value="$spp"/></sampler></sensor>
    <shape type="sphere"><float name="radius" value="$r"/></shape>"""
    s = load(tmp_path, body)
    assert s.spheres[0].radius == 0.3 and s.defaults.spp == 8
    s = load(tmp_path, body, r=2, spp="32")
    assert s.spheres[0].radius == 2 and s.defaults.spp == 32


def test_include():
    s = load_scene(os.path.join(DATA, "inc_main.xml"))
    b = s.bsdfs[s.meshes[0].bsdf]
    assert b.id == "incmat"
    np.testing.assert_allclose(b.reflectance, 0.25)
    s = load_scene(os.path.join(DATA, "inc_main.xml"), refl=0.75)
    np.testing.assert_allclose(s.bsdfs[s.meshes[0].bsdf].reflectance, 0.75)


def test_include_error_names_included_file():
    with pytest.raises(SceneError) as ei:
        load_scene(os.path.join(DATA, "inc_bad_main.xml"))
    msg = str(ei.value)
    assert os.path.join(DATA, "inc_bad.xml") + ":4:" in msg, msg
    assert 'unknown property "reflectanse"' in msg and "known properties: reflectance" in msg


# ----------------------------------------------------------------------------- animation
def test_animation(tmp_path):
    s = load(tmp_path, """
    <sensor type="perspective"><float name="shutter_open" value="0"/><float name="shutter_close" value="1"/></sensor>
    <shape type="cube">
        <animation name="to_world">
            <transform time="0"><translate x="0"/></transform>
            <transform time="1"><translate x="2"/></transform>
        </animation>
    </shape>
    <shape type="sphere">
        <animation name="to_world">
            <transform time="0"><scale value="0.5"/></transform>
            <transform time="1"><scale value="0.5"/><translate y="1"/></transform>
        </animation>
    </shape>""")
    m = s.meshes[0]
    np.testing.assert_allclose(m.vertices_t1 - m.vertices, np.tile([2, 0, 0], (len(m.vertices), 1)))
    sp = s.spheres[0]
    np.testing.assert_allclose(sp.center, 0)
    np.testing.assert_allclose(sp.center_t1, [0, 1, 0])
    assert sp.radius == 0.5
    lo, hi = s.bounds()
    assert hi[0] == pytest.approx(3)


# ----------------------------------------------------------------------------- dict form
def test_dict_form():
    M = np.eye(4)
    M[:3, 3] = [0, 1, 0]
    s = load_dict({
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 4},
        "sensor": {"type": "perspective", "fov": 30.0, "to_world": look_at([0, 0, 5], [0, 0, 0], [0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 32, "height": 24, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 8}},
        "white": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}},
        "floor": {"type": "rectangle", "to_world": M.tolist(), "bsdf": {"type": "ref", "id": "white"}},
        "light": {"type": "rectangle", "bsdf": {"type": "diffuse", "reflectance": 0.0},
                  "emitter": {"type": "area", "radiance": [1, 2, 3]}},
        "ball": {"type": "sphere", "center": [0, 0, 1], "radius": 0.5,
                 "bsdf": {"type": "dielectric", "int_ior": "bk7"}},
        "sky": {"type": "constant", "radiance": 1.0},
    })
    assert s.camera.fov_deg == 30 and s.camera.width == 32 and s.defaults.spp == 8
    assert s.defaults.max_depth == 4
    floor = s.meshes[0]
    assert floor.name == "floor" and s.bsdfs[floor.bsdf].id == "white"
    np.testing.assert_allclose(floor.vertices[:, 1], [0, 0, 2, 2])
    light = s.meshes[1]
    np.testing.assert_allclose(s.emitters[light.emitter].radiance, [1, 2, 3])
    np.testing.assert_allclose(s.bsdfs[light.bsdf].reflectance, 0)
    assert s.spheres[0].radius == 0.5 and s.bsdfs[s.spheres[0].bsdf].int_ior == pytest.approx(1.5046)
    assert s.emitters[1].kind == "constant"


def test_dict_errors():
    with pytest.raises(SceneError, match='unknown property "alhpa"'):
        load_dict({"type": "scene", "b": {"type": "roughconductor", "alhpa": 0.2}})
    with pytest.raises(SceneError, match="unknown reference"):
        load_dict({"type": "scene", "s": {"type": "cube", "bsdf": {"type": "ref", "id": "nope"}}})
    with pytest.raises(SceneError, match="radius"):
        load_dict({"type": "scene", "s": {"type": "sphere", "radius": -1.0}})
    with pytest.raises(SceneError, match='unsupported bsdf type "principled"'):
        load_dict({"type": "scene", "b": {"type": "principled"}})


# ----------------------------------------------------------------------------- errors with file:line
def test_malformed_xml(tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text('<scene version="3.0.0">\n  <shape type="cube">\n  <bsdf type="diffuse"/>\n</scene>\n')
    with pytest.raises(SceneError) as ei:
        load_scene(str(path))
    assert f"{path}:4:" in str(ei.value) and "malformed XML" in str(ei.value)


def test_err_unknown_element(tmp_path):
    expect_error(tmp_path, '  <volume type="x"/>', "<volume", "media (volume grids) are not supported")
    expect_error(tmp_path, '  <film type="hdrfilm"/>', "<film", "unknown element <film>", "shape")


def test_err_unknown_property(tmp_path):
    expect_error(tmp_path, """
    <bsdf type="roughconductor" id="floor">
        <float name="alhpa" value="0.2"/>
    </bsdf>""", "alhpa", 'bsdf "floor" (roughconductor): unknown property "alhpa"',
                 "known properties: alpha", "distribution")


def test_err_bad_rgb(tmp_path):
    expect_error(tmp_path, """
    <bsdf type="diffuse">
        <rgb name="reflectance" value="0.5, 0.5"/>
    </bsdf>""", "0.5, 0.5", "reflectance", "1 or 3 values")
    expect_error(tmp_path, """
    <bsdf type="diffuse">
        <rgb name="reflectance" value="red"/>
    </bsdf>""", '"red"', "cannot parse")


def test_err_missing_mesh_file(tmp_path):
    expect_error(tmp_path, """
    <shape type="obj">
        <string name="filename" value="nothere.obj"/>
    </shape>""", "nothere", "mesh file not found", "nothere.obj")


def test_err_unknown_ref(tmp_path):
    expect_error(tmp_path, """
    <bsdf type="diffuse" id="white"/>
    <shape type="cube">
        <ref id="whte"/>
    </shape>""", "whte", 'unknown reference id "whte"', "white")


def test_err_negative_radius(tmp_path):
    expect_error(tmp_path, """
    <shape type="sphere">
        <float name="radius" value="-0.5"/>
    </shape>""", "-0.5", '"radius"', "> 0")


def test_err_nan_radiance(tmp_path):
    expect_error(tmp_path, """
    <shape type="rectangle">
        <emitter type="area">
            <rgb name="radiance" value="nan, 1, 1"/>
        </emitter>
    </shape>""", "nan", "radiance", "not finite")
    expect_error(tmp_path, """
    <emitter type="point">
        <rgb name="intensity" value="-1"/>
    </emitter>""", "intensity", "intensity", ">= 0")


def test_err_missing_param(tmp_path):
    expect_error(tmp_path, """
    <shape type="sphere">
        <float name="radius" value="$rad"/>
    </shape>""", "$rad", '"$rad"')


def test_err_version(tmp_path):
    expect_error(tmp_path, "", "<scene", "0.3.0", "supported: 0.4.x, 0.5.x, 0.6.x, 2.x, 3.x", version="0.3.0")
    path = tmp_path / "nov.xml"
    path.write_text("<scene>\n</scene>\n")
    with pytest.raises(SceneError, match=f"{path}:1:.*version"):
        load_scene(str(path))


def test_err_unsupported_bsdf(tmp_path):
    expect_error(tmp_path, """
    <bsdf type="principled" id="g"/>""", "principled", 'unsupported bsdf type "principled"',
                 "diffuse", "plastic")
    expect_error(tmp_path, """
    <integrator type="volpath"/>""", "volpath", "volpath", "path")


def test_err_bad_transform_op(tmp_path):
    expect_error(tmp_path, """
    <shape type="cube">
        <transform name="to_world">
            <skew value="1"/>
        </transform>
    </shape>""", "<skew", "unknown transform operation <skew>", "translate", "lookat")


def test_err_anisotropic_and_nonuniform_sphere(tmp_path):
    expect_error(tmp_path, """
    <bsdf type="roughconductor">
        <float name="alpha_u" value="0.1"/>
        <float name="alpha" value="0.2"/>
    </bsdf>""", 'name="alpha"', "give alpha or alpha_u/alpha_v, not both")
    b = load_dict({"type": "scene", "b": {"type": "roughconductor", "alpha_u": 0.1, "alpha_v": 0.2}}).bsdfs[0]
    assert (b.alpha, b.alpha_v) == (0.1, 0.2)
    expect_error(tmp_path, """
    <shape type="sphere">
        <transform name="to_world">
            <scale x="1" y="2" z="1"/>
        </transform>
    </shape>""", 'name="to_world"', "non-uniform scale")


def test_err_animation(tmp_path):
    expect_error(tmp_path, """
    <shape type="cube">
        <animation name="to_world">
            <transform time="0"><translate x="0"/></transform>
            <transform time="1"><translate x="2"/></transform>
        </animation>
    </shape>""", "<animation", "shutter_open/shutter_close")
    expect_error(tmp_path, """
    <sensor type="perspective"><float name="shutter_close" value="1"/></sensor>
    <shape type="cube">
        <animation name="to_world">
            <transform time="0"><translate x="0"/></transform>
        </animation>
    </shape>""", "<animation", "exactly two")


def test_err_misc(tmp_path):
    expect_error(tmp_path, """
    <emitter type="area">
        <rgb name="radiance" value="1"/>
    </emitter>""", '"area"', "inside a <shape>")
    expect_error(tmp_path, """
    <bsdf type="dielectric">
        <float name="int_ior" value="-1.5"/>
    </bsdf>""", "-1.5", "int_ior")
    expect_error(tmp_path, """
    <bsdf type="diffuse">
        <spectrum name="reflectance" value="400:0.1, 700"/>
    </bsdf>""", "400:", '"700" is not a wavelength:value pair')
    expect_error(tmp_path, """
    <bsdf type="diffuse" id="a"/>
    <bsdf type="conductor" id="a"/>""", 'type="conductor"', 'duplicate id "a"')
    expect_error(tmp_path, """
    <sensor type="perspective">
        <float name="fov" value="abc"/>
    </sensor>""", "abc", "fov")
    expect_error(tmp_path, """
    <texture type="bitmap" id="t">
        <string name="filename" value="missing.png"/>
    </texture>""", "missing.png", "image file not found")
    expect_error(tmp_path, """
    <emitter type="envmap">
        <string name="filename" value="missing.exr"/>
        <float name="scale" value="1"/>
    </emitter>""", "missing.exr", "image file not found")
    expect_error(tmp_path, """
    <sensor type="perspective">
        <sampler type="independent"><integer name="sample_count" value="4"/></sampler>
        <film type="specfilm"/>
    </sensor>""", "specfilm", 'unsupported film type "specfilm"', "hdrfilm", "ldrfilm")


@pytest.mark.parametrize("attr", ['<translate x=""/>', '<rotate y="1" angle=""/>', '<rotate y="1" angle="1 2"/>',
                                  '<scale x=" , "/>'])
def test_empty_or_several_numbers_where_one_is_expected(tmp_path, attr):
    expect_error(tmp_path, f"""
    <shape type="sphere"><transform name="to_world">{attr}</transform></shape>""", attr[:8],
                 "expected one number")


@pytest.mark.parametrize("w,h,needle", [(70000, 10, "at most 65536"), (40000, 40000, "at most 268435456")])
def test_huge_film_is_a_scene_error(tmp_path, w, h, needle):
    expect_error(tmp_path, f"""
    <sensor type="perspective"><film type="hdrfilm">
        <integer name="width" value="{w}"/><integer name="height" value="{h}"/>
    </film></sensor>""", 'name="width"', needle)
