"""Published-scene compatibility: the scene's integrator overridden by the caller, plain
errors for what is unsupported, spectra and colours, 0.5/0.6 leftovers, serialized meshes,
cylinders."""
import os

import numpy as np
import pytest

import mltcl
from mltcl.cli import main
from mltcl.errors import SceneError, SceneWarning
from mltcl.scene import load_scene

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")


def _tiny_with(tmp_path, integrator_xml, version="3.0.0"):
    """tiny.xml with its <integrator> replaced; -> (path, line of the integrator)."""
    text = open(TINY, encoding="utf-8").read()
    start = text.index("    <integrator")
    end = text.index("</integrator>") + len("</integrator>")
    text = text[:start] + "    " + integrator_xml + text[end:]
    text = text.replace('version="3.0.0"', f'version="{version}"')
    path = tmp_path / "scene.xml"
    path.write_text(text)
    return str(path), text[:start].count("\n") + 1


# ----------------------------------------------------------------------------- integrator override
def test_unknown_integrator_overridden_on_the_cli(tmp_path, capsys):
    path, line = _tiny_with(tmp_path, '<integrator type="sppm"><integer name="max_depth" value="4"/></integrator>')
    out = tmp_path / "o.exr"
    code = main(["render", path, "--integrator", "path", "--spp", "1", "-D", "res=8", "-q", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert os.path.exists(out)
    assert f"mltcl: warning: {path}:{line}:" in err and '"sppm"' in err and '"path" as chosen' in err, err
    assert "Traceback" not in err
    # without a choice: the file:line error, naming the way out
    code = main(["render", path, "--spp", "1", "-D", "res=8", "-q", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1
    assert f"{path}:{line}:" in err and 'unsupported integrator type "sppm"' in err and "--integrator" in err, err


def test_unknown_integrator_overridden_in_render(tmp_path):
    path, line = _tiny_with(tmp_path, '<integrator type="vcm"/>')
    with pytest.warns(SceneWarning, match=f'{path}:{line}:.*"vcm"'):
        img = mltcl.render(path, integrator="bdpt", spp=1, seed=1)
    assert img.shape == (32, 32, 3) and img.mean() > 0
    with pytest.raises(SceneError, match=f'{path}:{line}:.*unsupported integrator type "vcm"'):
        mltcl.render(path, spp=1)
    scene = load_scene(path)                 # the choice may come at render time
    with pytest.raises(SceneError, match=f'{path}:{line}:.*unsupported integrator type "vcm"'):
        mltcl.render(scene, spp=1)
    with pytest.warns(SceneWarning, match=f'{path}:{line}:.*"vcm"'):
        again = mltcl.render(load_scene(path), integrator="bdpt", spp=1, seed=1)
    assert np.array_equal(again, img)


def test_unknown_integrator_property_overridden(tmp_path):
    # a Mitsuba 0.6 path tracer's strictNormals: ignored with a warning, as Mitsuba 0.6
    # ignores an unqueried attribute
    path, line = _tiny_with(tmp_path, '<integrator type="path"><integer name="maxDepth" value="65"/>'
                                      '<boolean name="strictNormals" value="true"/></integrator>', "0.6.0")
    with pytest.warns(SceneWarning, match=f'{path}:{line}:.*unknown property "strict_normals" ignored'):
        sc = load_scene(path)
    assert sc.defaults.integrator == "path" and sc.defaults.max_depth == 65
    assert any("strict_normals" in n for n in sc.ignored)
    # in a Mitsuba 3 file it is the error, skipped when the caller chooses the integrator
    path, line = _tiny_with(tmp_path, '<integrator type="path"><boolean name="strict_normals" value="true"/>'
                                      '</integrator>')
    from mltcl.scene.load import load_scene_to_render
    with pytest.raises(SceneError, match=f'{path}:{line}:.*unknown property "strict_normals"'):
        mltcl.render(load_scene(path), spp=1)
    with pytest.warns(SceneWarning, match='(?s)strict_normals.*ignored: rendering with "path"'):
        sc = load_scene_to_render(path, {}, "path")
    assert sc.defaults.integrator == "path" and sc.defaults.options == {}
    assert any("strict_normals" in n for n in sc.ignored)


# ----------------------------------------------------------------------------- plain errors
def _write(tmp_path, body, version="3.0.0", name="s.xml"):
    text = f'<?xml version="1.0"?>\n<scene version="{version}">\n{body}\n</scene>\n'
    p = tmp_path / name
    p.write_text(text)
    return str(p), text


def _error(tmp_path, body, marker, *needles, version="3.0.0"):
    path, text = _write(tmp_path, body, version)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if marker in t)
    with pytest.raises(SceneError) as ei:
        mltcl.render(load_scene(path), spp=1)      # an <integrator>'s error comes at render time
    msg = str(ei.value)
    assert msg.startswith(f"{path}:{line}: "), msg
    for n in needles:
        assert n in msg, msg
    return msg


@pytest.mark.parametrize("body, marker", [
    ('<medium type="homogeneous" id="fog"><rgb name="sigma_t" value="1"/></medium>', "<medium"),
    ('<shape type="sphere">\n<medium name="interior" type="homogeneous"/>\n</shape>', "<medium"),
    ('<sensor type="perspective">\n<medium type="homogeneous" name="exterior">\n'
     '<phase type="hg"/></medium>\n</sensor>', "<medium"),
    ('<integrator type="volpath"/>', "volpath"),
])
def test_media_are_named_plainly(tmp_path, body, marker):
    msg = _error(tmp_path, body, marker, "media are not supported")
    assert "film" not in msg and "sensor" not in msg.split("media")[0]


def test_media_in_the_dict_form():
    with pytest.raises(SceneError, match="media are not supported"):
        mltcl.scene.load_dict({"type": "scene", "s": {"type": "sphere",
                                                     "interior": {"type": "homogeneous"}}})


def test_unknown_element_in_a_shape_lists_what_a_shape_holds(tmp_path):
    msg = _error(tmp_path, '<shape type="sphere">\n<bogus name="x"/>\n</shape>', "<bogus",
                 "unknown element <bogus>", "bsdf", "emitter", "float")
    assert "film" not in msg and "sensor" not in msg and "sampler" not in msg


@pytest.mark.parametrize("t, why", [("hair", "hair is not supported"),
                                    ("instance", "instancing is not supported")])
def test_unsupported_shapes_say_why(tmp_path, t, why):
    _error(tmp_path, f'<shape type="{t}"/>', t, f'unsupported shape type "{t}"', why)


# ----------------------------------------------------------------------------- spectra and colours
# Linear RGB that Mitsuba 3.9.1 (scalar_rgb) gives the same elements (mi.traverse of the
# loaded scene), and, for black bodies, a scalar_spectral render of a constant emitter
# (262144 samples): Mitsuba 3's RGB variants have no black body.
MI_REFL_LIST = (0.731215, 0.646851, 0.271934)      # diffuse reflectance 400:0.1, 500:0.5, 600:0.8, 700:0.2
MI_LIGHT_LIST = (0.858937, 0.620227, 0.236591)     # constant emitter radiance, same spectrum
MI_LIGHT_BRIGHT = (8.62022, 6.16327, 2.85413)      # radiance 400:2, 500:5, 600:8, 700:2 (reflectance: clamped to 1)
MI_AREA_23 = (3.33969, 2.35376, 1.92058)           # area emitter radiance 400:2, 700:3
MI_ETA_23 = (2.79483, 2.47597, 2.12586)            # conductor eta 400:2, 700:3
MI_POINT_UNIFORM_2 = (2.40959, 1.89658, 1.81783)   # point intensity <spectrum value="2"/>
MI_BLACKBODY_5000 = (15275.1, 12096.7, 9605.5)     # scalar_spectral, radiance of a 5000 K black body
MI_BLACKBODY_2700 = (314.486, 130.634, 31.2109)


def _colours(tmp_path, bsdf_prop="", emitter_prop="", point_prop="", conductor_prop="", version="3.0.0"):
    body = f"""
    <bsdf type="diffuse" id="d">{bsdf_prop}</bsdf>
    <bsdf type="conductor" id="c">{conductor_prop}</bsdf>
    <shape type="sphere"><emitter type="area">{emitter_prop}</emitter></shape>
    <emitter type="point">{point_prop}</emitter>"""
    path, _ = _write(tmp_path, body, version)
    sc = load_scene(path)
    return sc.bsdfs[0].reflectance, sc.bsdfs[1].eta, sc.emitters[0].radiance, sc.emitters[1].intensity


def test_wavelength_lists_as_mitsuba_converts_them(tmp_path):
    spec = "400:0.1, 500:0.5, 600:0.8, 700:0.2"
    refl, _, rad, _ = _colours(tmp_path, f'<spectrum name="reflectance" value="{spec}"/>',
                               f'<spectrum name="radiance" value="{spec}"/>')
    np.testing.assert_allclose(refl, MI_REFL_LIST, rtol=2e-5)
    np.testing.assert_allclose(rad, MI_LIGHT_LIST, rtol=2e-5)
    bright = "400:2, 500:5, 600:8, 700:2"
    refl, eta, rad, _ = _colours(tmp_path, f'<spectrum name="reflectance" value="{bright}"/>',
                                 '<spectrum name="radiance" value="400:2 700:3"/>',
                                 conductor_prop='<spectrum name="eta" value="400:2, 700:3"/>')
    np.testing.assert_array_equal(refl, (1.0, 1.0, 1.0))            # a reflectance is clamped to [0, 1]
    np.testing.assert_allclose(rad, MI_AREA_23, rtol=2e-5)
    np.testing.assert_allclose(eta, MI_ETA_23, rtol=2e-5)           # eta: under D65, not clamped
    _, _, rad, _ = _colours(tmp_path, emitter_prop=f'<spectrum name="radiance" value="{bright}"/>')
    np.testing.assert_allclose(rad, MI_LIGHT_BRIGHT, rtol=2e-5)


def test_uniform_and_three_value_spectra(tmp_path):
    refl, _, rad, inten = _colours(tmp_path, '<spectrum name="reflectance" value="0.5"/>',
                                   '<spectrum name="radiance" value="0.1, 0.2, 0.3"/>',
                                   '<spectrum name="intensity" value="2"/>')
    np.testing.assert_array_equal(refl, (0.5, 0.5, 0.5))
    np.testing.assert_array_equal(rad, (0.1, 0.2, 0.3))             # three values: RGB
    np.testing.assert_allclose(inten, MI_POINT_UNIFORM_2, rtol=1e-3)  # light: the equal-energy white


def test_blackbody(tmp_path):
    _, _, rad, inten = _colours(tmp_path, emitter_prop='<blackbody name="radiance" temperature="5000K"/>',
                                point_prop='<blackbody name="intensity" temperature="2700" scale="2"/>')
    np.testing.assert_allclose(rad, MI_BLACKBODY_5000, rtol=3e-3)
    np.testing.assert_allclose(inten, 2 * np.array(MI_BLACKBODY_2700), rtol=3e-3)
    _, _, rad, _ = _colours(tmp_path, emitter_prop='<spectrum type="blackbody" name="radiance">'
                                                   '<float name="temperature" value="5000"/></spectrum>')
    np.testing.assert_allclose(rad, MI_BLACKBODY_5000, rtol=3e-3)


def test_srgb_and_hex(tmp_path):
    refl, _, rad, inten = _colours(tmp_path, '<srgb name="reflectance" value="0.5, 0.2, 0.1"/>',
                                   '<rgb name="radiance" value="#ff8000"/>', '<srgb name="intensity" value="#ff8000"/>',
                                   version="0.6.0")
    # the sRGB transfer function: ((v + 0.055) / 1.055) ** 2.4 above 0.04045
    np.testing.assert_allclose(refl, (0.21404114, 0.03310477, 0.01002283), rtol=1e-6)
    np.testing.assert_allclose(rad, (1.0, 128 / 255, 0.0), rtol=1e-12)   # <rgb>: bytes / 255, linear
    np.testing.assert_allclose(inten, (1.0, 0.21586050, 0.0), rtol=1e-6)


def test_spectrum_file_and_dict_form(tmp_path):
    (tmp_path / "s.spd").write_text("# wavelength value\n400 0.1\n500 0.5\n600 0.8  # peak\n700 0.2\n")
    refl, _, _, _ = _colours(tmp_path, '<spectrum name="reflectance" filename="s.spd"/>')
    np.testing.assert_allclose(refl, MI_REFL_LIST, rtol=2e-5)
    sc = mltcl.scene.load_dict({"type": "scene", "d": {"type": "diffuse", "reflectance": {
        "type": "spectrum", "value": [(400, 0.1), (500, 0.5), (600, 0.8), (700, 0.2)]}},
        "p": {"type": "point", "intensity": {"type": "blackbody", "temperature": 5000}}})
    np.testing.assert_allclose(sc.bsdfs[0].reflectance, MI_REFL_LIST, rtol=2e-5)
    np.testing.assert_allclose(sc.emitters[0].intensity, MI_BLACKBODY_5000, rtol=3e-3)


@pytest.mark.parametrize("prop, needle", [
    ('<spectrum name="reflectance" value="500:0.5"/>', "at least two"),
    ('<spectrum name="reflectance" value="600:0.5, 500:0.2"/>', "must increase"),
    ('<spectrum name="reflectance" value="0.1, 0.2"/>', "needs 3 values or wavelength:value pairs"),
    ('<spectrum name="reflectance" value="500:x, 600:1"/>', '"500:x" is not a wavelength:value pair'),
    ('<spectrum name="reflectance" filename="none.spd"/>', "cannot read spectrum file"),
    ('<blackbody name="reflectance" temperature="-5"/>', "must be > 0 K"),
    ('<rgb name="reflectance" value="#ff80"/>', 'not a colour "#rrggbb"'),
    ('<spectrum type="d65" name="reflectance"/>', 'unsupported spectrum type "d65"'),
])
def test_colour_errors_name_the_line(tmp_path, prop, needle):
    _error(tmp_path, f'<bsdf type="diffuse">\n{prop}\n</bsdf>', prop.split()[0], 'property "reflectance"', needle)


# ----------------------------------------------------------------------------- 0.5/0.6 leftovers
def _png(path, value=128):
    import OpenImageIO as oiio
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(4, 4, 3, "uint8"))
    out.write_image(np.full((4, 4, 3), value, np.uint8))
    out.close()


OLD_SCENE = """
    <sensor type="perspective" id="Camera-camera">
        <float name="focusDistance" value="4.5"/>
        <float name="fov" value="40"/>
        <sampler type="independent"><integer name="sampleCount" value="$spp"/></sampler>
        <film type="{film}">
            <integer name="width" value="8"/>
            <integer name="height" value="6"/>
            <boolean name="banner" value="false"/>
            <boolean name="attachLog" value="false"/>
            <boolean name="highQualityEdges" value="true"/>
            {film_extra}
            <rfilter type="gaussian"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="tex">
        <default name="spp" value="5"/>
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="t.png"/>
            <string name="filterType" value="trilinear"/>
            <float name="maxAnisotropy" value="20"/>
            <string name="wrapModeU" value="clamp"/>
            <string name="wrapModeV" value="clamp"/>
        </texture>
    </bsdf>
    <shape type="sphere"><ref id="tex"/></shape>"""


@pytest.mark.parametrize("film, extra", [
    ("hdrfilm", '<string name="fileFormat" value="openexr"/>'),
    ("ldrfilm", '<float name="gamma" value="2.2"/><float name="exposure" value="1"/>'
                '<string name="tonemapMethod" value="gamma"/>')])
def test_old_film_texture_and_sensor_leftovers(tmp_path, capsys, film, extra):
    _png(tmp_path / "t.png")
    path, text = _write(tmp_path, OLD_SCENE.format(film=film, film_extra=extra), "0.6.0")
    sc = load_scene(path)
    assert (sc.camera.width, sc.camera.height, sc.camera.kind) == (8, 6, "perspective")
    assert sc.defaults.spp == 5                               # <default> inside a bsdf
    tex = sc.bsdfs[0].reflectance
    assert tex.filter_type == "bilinear" and tex.wrap_mode == "clamp"
    lines = text.splitlines()
    line = lambda marker: next(i for i, t in enumerate(lines, 1) if marker in t)  # noqa: E731
    notes = "\n".join(sc.ignored)
    assert f"{path}:{line('focusDistance')}: " in notes and "focus_distance ignored" in notes
    assert f"{path}:{line('banner')}: " in notes
    assert "banner, attach_log, high_quality_edges" + (", gamma, exposure, tonemap_method" if film == "ldrfilm"
                                                        else "") + " ignored" in notes
    assert f"{path}:{line('filterType')}: " in notes and '"trilinear" read as "bilinear"' in notes
    assert "max_anisotropy ignored" in notes
    assert main(["info", path]) == 0
    out = capsys.readouterr().out
    assert "ignored:" in out and "focus_distance ignored" in out and "trilinear" in out


def test_info_with_a_chosen_integrator(tmp_path, capsys):
    path, line = _tiny_with(tmp_path, '<integrator type="sppm"/>')
    assert main(["info", path]) == 1
    assert f"{path}:{line}:" in capsys.readouterr().err
    assert main(["info", path, "--integrator", "path"]) == 0
    out, err = capsys.readouterr()
    assert "integrator path" in out and f"{path}:{line}:" in out and "warning" in err


def test_bitmap_gamma_and_wrap_modes(tmp_path):
    _png(tmp_path / "t.png", 128)
    def refl(props):
        path, _ = _write(tmp_path, f'<bsdf type="diffuse"><texture type="bitmap" name="reflectance">'
                                   f'<string name="filename" value="t.png"/>{props}</texture></bsdf>', "0.6.0")
        return load_scene(path).bsdfs[0].reflectance
    assert refl('<float name="gamma" value="1"/>').data[0, 0, 0] == pytest.approx(128 / 255, rel=1e-6)
    assert refl('<float name="gamma" value="-1"/>').data[0, 0, 0] == pytest.approx(0.2158605, rel=1e-5)
    _error(tmp_path, '<bsdf type="diffuse"><texture type="bitmap" name="reflectance">'
                     '<string name="filename" value="t.png"/>\n<float name="gamma" value="2.2"/></texture></bsdf>',
           "gamma", "gamma 2.2 is not supported", version="0.6.0")
    _error(tmp_path, '<bsdf type="diffuse"><texture type="bitmap" name="reflectance">'
                     '<string name="filename" value="t.png"/><string name="wrapModeU" value="clamp"/>\n'
                     '<string name="wrapModeV" value="repeat"/></texture></bsdf>',
           "wrapModeV", "must be given together and agree", version="0.6.0")


def test_ids_on_the_sensor_name_it_only(tmp_path):
    path, _ = _write(tmp_path, '<sensor type="perspective" id="cam"/>\n<shape type="sphere">\n<ref id="cam"/>\n</shape>')
    with pytest.raises(SceneError, match='reference "cam" is a <sensor>, expected <bsdf> or <emitter>'):
        load_scene(path)


# ----------------------------------------------------------------------------- serialized meshes
def _two_meshes():
    """A quad with normals and uvs, and a double-precision tetrahedron without either."""
    quad = dict(v=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], f=[[0, 1, 2], [2, 3, 0]],
                n=[[0, 0, 1]] * 4, uv=[[0, 0], [1, 0], [1, 1], [0, 1]], name="quad")
    tet = dict(v=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], f=[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
               colors=[[1, 0, 0]] * 4, double=True, name="tet")
    return quad, tet


@pytest.mark.parametrize("version", [3, 4])
def test_serialized_meshes(tmp_path, version):
    from serialized_writer import write_serialized
    quad, tet = _two_meshes()
    write_serialized(tmp_path / "m.serialized", [quad, tet, dict(tet, face_normals=True)], version)
    path, _ = _write(tmp_path, """
    <shape type="serialized"><string name="filename" value="m.serialized"/></shape>
    <shape type="serialized"><string name="filename" value="m.serialized"/><integer name="shape_index" value="1"/>
        <transform name="to_world"><translate x="2"/></transform></shape>
    <shape type="serialized"><string name="filename" value="m.serialized"/><integer name="shape_index" value="2"/></shape>
    <shape type="serialized"><string name="filename" value="m.serialized"/><integer name="shape_index" value="0"/>
        <boolean name="face_normals" value="true"/><boolean name="flip_normals" value="true"/></shape>""")
    a, b, c, d = load_scene(path).meshes
    np.testing.assert_array_equal(a.vertices, quad["v"])
    np.testing.assert_array_equal(a.faces, quad["f"])
    np.testing.assert_array_equal(a.normals, quad["n"])
    np.testing.assert_array_equal(a.uvs, quad["uv"])
    assert a.normals_from == "file"
    np.testing.assert_array_equal(b.vertices, np.array(tet["v"]) + [2, 0, 0])
    assert b.normals_from == "recomputed" and b.uvs is None and b.normals.shape == (4, 3)
    assert c.normals_from == "recomputed"        # the file's face-normals flag is ignored, as Mitsuba 3 does
    assert d.normals is None and d.normals_from == "flat"
    np.testing.assert_array_equal(d.faces, np.array(quad["f"])[:, [0, 2, 1]])


def test_serialized_errors_name_file_and_index(tmp_path):
    from serialized_writer import write_serialized
    quad, tet = _two_meshes()
    write_serialized(tmp_path / "m.serialized", [quad, tet])
    shape = '<shape type="serialized">\n<string name="filename" value="{f}"/>\n{extra}</shape>'
    _error(tmp_path, shape.format(f="m.serialized", extra='<integer name="shape_index" value="2"/>\n'),
           "shape_index", "m.serialized", "shape_index 2 is out of range: the file holds 2 meshes (0..1)")
    (tmp_path / "bad.serialized").write_bytes(b"\x1c\x04\x04\x00not zlib data")
    _error(tmp_path, shape.format(f="bad.serialized", extra=""), "bad.serialized", "mesh 0: corrupt compressed data")
    (tmp_path / "obj.serialized").write_bytes(b"v 0 0 0\n")
    _error(tmp_path, shape.format(f="obj.serialized", extra=""), "obj.serialized", "not a Mitsuba serialized mesh")
    write_serialized(tmp_path / "broken.serialized", [dict(quad, f=[[0, 1, 7]])])
    _error(tmp_path, shape.format(f="broken.serialized", extra=""), "broken.serialized",
           "mesh 0: triangle index 7 out of range (the mesh has 4 vertices)")


def test_serialized_as_mitsuba_reads_it(tmp_path):
    """Mitsuba 3 (when installed; not a test dependency) reads the writer's file as mltcl does."""
    mi = pytest.importorskip("mitsuba")
    mi.set_variant("scalar_rgb")
    from serialized_writer import write_serialized
    quad, tet = _two_meshes()
    write_serialized(tmp_path / "m.serialized", [quad, tet])
    for index in (0, 1):
        xml = (f'<shape type="serialized"><string name="filename" value="{tmp_path / "m.serialized"}"/>'
               f'<integer name="shape_index" value="{index}"/></shape>')
        params = mi.traverse(mi.load_string(f'<scene version="3.0.0">{xml}</scene>'))
        key = next(k for k in params.keys() if k.endswith("vertex_positions")).rsplit(".", 1)[0]
        path, _ = _write(tmp_path, xml)
        m = load_scene(path).meshes[0]
        np.testing.assert_allclose(np.array(params[key + ".vertex_positions"]).reshape(-1, 3), m.vertices)
        np.testing.assert_array_equal(np.array(params[key + ".faces"]).reshape(-1, 3), m.faces)
        np.testing.assert_allclose(np.array(params[key + ".vertex_normals"]).reshape(-1, 3), m.normals, atol=1e-6)
        if m.uvs is not None:
            np.testing.assert_allclose(np.array(params[key + ".vertex_texcoords"]).reshape(-1, 2), m.uvs)


# ----------------------------------------------------------------------------- cylinder
def test_cylinder_as_mitsuba_defines_it(tmp_path):
    # points, uvs and normals Mitsuba 3.9.1 (scalar_rgb) reports at ray hits on
    # <shape type="cylinder"> with p0 (1,2,0), p1 (1,2,2), radius 0.5 / p0 (0,0,0), p1 (1,1,0)
    path, _ = _write(tmp_path, """
    <shape type="cylinder"><point name="p0" x="1" y="2" z="0"/><point name="p1" x="1" y="2" z="2"/>
        <float name="radius" value="0.5"/></shape>
    <shape type="cylinder"><point name="p0" x="0" y="0" z="0"/><point name="p1" x="1" y="1" z="0"/></shape>
    <shape type="cylinder"><boolean name="flip_normals" value="true"/>
        <transform name="to_world"><scale value="2"/></transform></shape>""")
    a, b, c = load_scene(path).meshes
    mi_hits = [(a, (1.5, 2, 0.5), (0, 0.25), (1, 0, 0)), (a, (1, 2.5, 1.5), (0.25, 0.75), (0, 1, 0)),
               (a, (0.5, 2, 0.25), (0.5, 0.125), (-1, 0, 0)), (b, (0.5, 0.5, 1), (0.625, 0.5), (0, 0, 1)),
               (b, (0.5, 0.5, -1), (0.125, 0.5), (0, 0, -1)),
               (b, (1.20711, -0.207107, 0), (0.875, 0.5), (0.707107, -0.707107, 0))]
    for m, p, uv, n in mi_hits:
        # the hit lies on the tessellation's vertical line of the same u: compare there
        k = np.argmin(np.linalg.norm(m.vertices - p, axis=1) + 10 * np.abs(m.uvs[:, 1] - uv[1]))
        along = m.vertices[len(m.vertices) // 2] - m.vertices[0]
        q = m.vertices[k % (len(m.vertices) // 2)] + uv[1] * along
        np.testing.assert_allclose(q, p, atol=2e-3)
        np.testing.assert_allclose(m.uvs[k, 0] % 1.0, uv[0], atol=2e-3)
        np.testing.assert_allclose(m.normals[k], n, atol=2e-2)
    def face_normals(m):
        return np.cross(m.vertices[m.faces[:, 1]] - m.vertices[m.faces[:, 0]],
                        m.vertices[m.faces[:, 2]] - m.vertices[m.faces[:, 0]])
    # area 2 pi r L (Mitsuba: 6.2832 for the first), within the tessellation's 1e-4
    for m, area in ((a, 2 * np.pi * 0.5 * 2), (c, 2 * np.pi * 2 * 2)):
        assert np.sum(np.linalg.norm(face_normals(m), axis=1)) / 2 == pytest.approx(area, rel=2e-4)
        # the winding agrees with the shading normals
        assert np.all(np.sum(face_normals(m) * m.normals[m.faces[:, 0]], 1) > 0)
    assert np.all(np.sum(a.normals * (a.vertices - [1, 2, 0]) * [1, 1, 0], 1) > 0)   # outward
    assert np.all(np.sum(c.normals * c.vertices * [1, 1, 0], 1) < 0)                 # flipped: inward
    _error(tmp_path, '<shape type="cylinder">\n<point name="p1" x="0" y="0" z="0"/>\n</shape>', "p1",
           "p0 and p1 must differ")


# ----------------------------------------------------------------------------- emitters
def test_sampling_weight_sets_the_light_selection(tmp_path):
    from mltcl.compile import compile_scene
    path, _ = _write(tmp_path, """
    <shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1"/>
        <float name="sampling_weight" value="3"/></emitter></shape>
    <shape type="sphere"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
    <emitter type="point"><float name="sampling_weight" value="0"/></emitter>
    <emitter type="constant"><float name="sampling_weight" value="4"/></emitter>""")
    pmf = np.diff(compile_scene(load_scene(path)).light_cdf.astype(np.float64))
    # the rectangle's two triangles share its 3/8 by area; sphere 1/8, point 0, constant 4/8
    np.testing.assert_allclose(pmf, [3 / 16, 3 / 16, 1 / 8, 0.0, 4 / 8], rtol=1e-6)
    _error(tmp_path, '<emitter type="point">\n<float name="sampling_weight" value="-1"/>\n</emitter>',
           "sampling_weight", "must be >= 0")


def test_sampling_weight_leaves_the_image_unbiased(tmp_path):
    """tiny.xml's light picked 20x less often than a dim second light: the same image in
    expectation (path: NEE + MIS; bdpt: light subpaths too), within 2% (about 2 SE of
    the difference)."""
    text = open(TINY, encoding="utf-8").read()
    extra = ('<emitter type="point"><point name="position" x="0" y="0.5" z="0.5"/>'
             '<rgb name="intensity" value="0.05"/><float name="sampling_weight" value="{w}"/></emitter>\n</scene>')
    means = {}
    for w in (1, 20):
        p = tmp_path / f"w{w}.xml"
        p.write_text(text.replace("</scene>", extra.format(w=w)))
        # 16 x 16: the mean's noise is about 0.7% (path at 2048 spp, bdpt at 512)
        for integ, spp in (("path", 2048), ("bdpt", 512)):
            img = mltcl.render(mltcl.load_scene(str(p), res=16), integrator=integ, spp=spp, seed=3)
            means[integ, w] = float(np.mean(img))
    for integ in ("path", "bdpt"):
        assert means[integ, 20] == pytest.approx(means[integ, 1], rel=0.02), means


def test_spot_properties(tmp_path):
    path, _ = _write(tmp_path, """
    <emitter type="spot"><transform name="to_world"><translate x="1" y="2" z="3"/></transform></emitter>
    <emitter type="spot"><float name="cutoff_angle" value="30"/>
        <float name="beam_width" value="40"/></emitter>""")
    sc = load_scene(path)
    a, b = sc.emitters
    assert (a.cutoff_angle, a.beam_width) == (20.0, 15.0)        # Mitsuba 3's defaults: 20, 3/4 of it
    np.testing.assert_array_equal(a.position, (1, 2, 3))
    np.testing.assert_array_equal(a.intensity, (1, 1, 1))
    assert (b.cutoff_angle, b.beam_width) == (30.0, 30.0)        # a beam wider than the cutoff is the cutoff
    assert any("beam_width 40 > cutoff_angle 30" in n for n in sc.ignored)
    _error(tmp_path, '<emitter type="spot">\n<float name="cutoff_angle" value="180"/>\n</emitter>',
           "cutoff_angle", "must be < 180 degrees")


def test_directional_properties(tmp_path):
    path, _ = _write(tmp_path, """
    <emitter type="directional"><vector name="direction" value="0, -2, 0"/><rgb name="irradiance" value="3"/></emitter>
    <emitter type="directional"><transform name="to_world"><rotate x="1" angle="90"/></transform></emitter>
    <emitter type="directional"/>""")
    a, b, c = load_scene(path).emitters
    np.testing.assert_allclose(a.direction, (0, -1, 0))
    np.testing.assert_array_equal(a.irradiance, (3, 3, 3))
    np.testing.assert_allclose(b.direction, (0, -1, 0), atol=1e-12)   # to_world's +z
    np.testing.assert_array_equal(c.direction, (0, 0, 1))
    np.testing.assert_array_equal(c.irradiance, (1, 1, 1))
    _error(tmp_path, '<emitter type="directional">\n<vector name="direction" value="0, 0, 1"/>\n'
                     '<transform name="to_world"><translate x="1"/></transform></emitter>', 'name="direction"',
           "give direction or to_world, not both")
    _error(tmp_path, '<emitter type="directional">\n<vector name="direction" value="0, 0, 0"/>\n</emitter>',
           'name="direction"', "the direction is zero")


# ----------------------------------------------------------------------------- a published-style 0.6 file
OLD_PUBLISHED = """
    <integrator type="path">
        <integer name="maxDepth" value="65"/>
        <boolean name="strictNormals" value="true"/>
    </integrator>
    <sensor type="perspective" id="Camera-camera">
        <float name="farClip" value="100"/>
        <float name="focusDistance" value="4"/>
        <float name="fov" value="50"/>
        <string name="fovAxis" value="x"/>
        <float name="nearClip" value="0.1"/>
        <transform name="toWorld"><lookAt origin="0, 2, 4.5" target="0, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sampleCount" value="16"/></sampler>
        <film type="ldrfilm">
            <integer name="width" value="8"/><integer name="height" value="6"/>
            <float name="gamma" value="2.2"/><boolean name="banner" value="false"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>
    <bsdf type="twosided" id="Floor">
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="t.png"/>
                <string name="filterType" value="trilinear"/>
            </texture>
        </bsdf>
    </bsdf>
    <bsdf type="diffuse" id="Paint"><srgb name="reflectance" value="#c08040"/></bsdf>
    <shape type="serialized">
        <string name="filename" value="m.serialized"/>
        <integer name="shapeIndex" value="1"/>
        <boolean name="faceNormals" value="true"/>
        <transform name="toWorld"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <ref id="Floor"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" x="0.5" y="0" z="0"/><point name="p1" x="0.5" y="1" z="0"/>
        <float name="radius" value="0.3"/>
        <ref id="Paint"/>
    </shape>
    <shape type="rectangle">
        <transform name="toWorld"><scale value="0.3"/><rotate x="1" angle="90"/><translate y="2.5"/></transform>
        <emitter type="area">
            <blackbody name="radiance" temperature="4500K" scale="0.002"/>
            <float name="samplingWeight" value="2"/>
        </emitter>
    </shape>
    <emitter type="spot">
        <transform name="toWorld"><lookAt origin="-1, 2, 1" target="0, 0, 0" up="0, 1, 0"/></transform>
        <spectrum name="intensity" value="400:5, 700:8"/>
        <float name="cutoffAngle" value="30"/>
    </emitter>
    <emitter type="directional">
        <vector name="direction" x="0.3" y="-1" z="-0.2"/>
        <spectrum name="irradiance" value="0.5"/>
    </emitter>"""


def test_a_published_style_06_scene_renders_in_every_integrator(tmp_path, capsys):
    """Mitsuba 0.6 leftovers, colours, serialized, cylinder, spot and directional in one
    file, rendered as a new user would: --integrator NAME."""
    from serialized_writer import write_serialized
    _png(tmp_path / "t.png", 150)
    quad, tet = _two_meshes()
    write_serialized(tmp_path / "m.serialized", [tet, dict(quad, v=np.array(quad["v"]) - [0.5, 0.5, 0])])
    path, _ = _write(tmp_path, OLD_PUBLISHED, "0.6.0")
    means = {}
    for integ in ("path", "bdpt", "pssmlt", "mmlt", "mlt"):
        out = tmp_path / f"{integ}.exr"
        code = main(["render", path, "--integrator", integ, "--spp", "4", "--seed", "1", "-q", "-o", str(out)])
        err = capsys.readouterr().err
        assert code == 0, err
        assert "strict_normals" in err and "Traceback" not in err
        from mltcl.imageio import read_image
        img = np.asarray(read_image(str(out)), np.float64)
        assert img.shape[:2] == (6, 8) and np.all(np.isfinite(img))
        means[integ] = img.mean()
    assert all(m > 0 for m in means.values()), means


# ----------------------------------------------------------------------------- what published files do
def test_a_nested_bsdf_id_can_be_referenced(tmp_path):
    # 0.5 Bitterli staircase: shapes name the twosided inside an id-less bumpmap
    path, _ = _write(tmp_path, '''
    <texture type="checkerboard" id="h"/>
    <bsdf type="bumpmap">
        <texture name="map" type="checkerboard"/>
        <bsdf type="twosided" id="Alu"><bsdf type="roughconductor"/></bsdf>
    </bsdf>
    <shape type="sphere"><ref id="Alu"/></shape>''', "0.5.0")
    sc = load_scene(path)
    bumped = [b for b in sc.bsdfs if "normal_tex" in b.params]
    assert len(bumped) == 1                      # the bumpmap took its texture named "map"
    assert sc.bsdfs[sc.spheres[0].bsdf].id == "Alu" and "normal_tex" not in sc.bsdfs[sc.spheres[0].bsdf].params
    path, text = _write(tmp_path, '''
    <bsdf type="twosided" id="a"><bsdf type="diffuse" id="a"/></bsdf>''', name="dup.xml")
    with pytest.raises(SceneError, match='duplicate id "a"'):
        load_scene(path)


@pytest.mark.parametrize("moving, ok", [(False, True), (True, False)])
def test_a_sensor_animation_that_stands_still_is_its_transform(tmp_path, moving, ok):
    m1 = "1 0 0 0 0 1 0 0 0 0 1 -5 0 0 0 1"
    m2 = "1 0 0 0.5 0 1 0 0 0 0 1 -5 0 0 0 1" if moving else m1
    path, _ = _write(tmp_path, f'''
    <sensor type="perspective">
        <float name="shutter_close" value="1"/>
        <animation name="to_world">
            <transform time="0"><matrix value="{m1}"/></transform>
            <transform time="1"><matrix value="{m2}"/></transform>
        </animation>
    </sensor>
    <shape type="sphere"/>''')
    if ok:
        assert np.allclose(load_scene(path).camera.to_world[:3, 3], [0, 0, -5])
    else:
        with pytest.raises(SceneError, match="a moving <animation> is only supported for a shape's to_world"):
            load_scene(path)


def test_a_06_unknown_property_is_ignored_with_a_warning_a_3x_one_is_an_error(tmp_path):
    body = '<shape type="sphere"><bsdf type="roughplastic"><srgb name="reflectance" value="#eeddbb"/></bsdf></shape>'
    path, _ = _write(tmp_path, body, "0.5.0")
    with pytest.warns(SceneWarning, match='unknown property "reflectance" ignored'):
        sc = load_scene(path)
    assert any('"reflectance" ignored' in n for n in sc.ignored)
    path, _ = _write(tmp_path, body, name="v3.xml")
    with pytest.raises(SceneError, match='unknown property "reflectance"'):
        load_scene(path)
