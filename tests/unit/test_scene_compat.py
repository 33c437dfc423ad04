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
    with pytest.raises(SceneError, match=f"{path}:{line}:"):
        load_scene(path)


def test_unknown_integrator_property_overridden(tmp_path):
    # a Mitsuba 0.6 path tracer's strictNormals: unknown to mltcl's path; ignored with a choice
    path, line = _tiny_with(tmp_path, '<integrator type="path"><integer name="maxDepth" value="65"/>'
                                      '<boolean name="strictNormals" value="true"/></integrator>', "0.6.0")
    with pytest.raises(SceneError, match=f'{path}:{line}:.*unknown property "strict_normals"'):
        load_scene(path)
    from mltcl.scene.load import load_scene_to_render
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
        load_scene(path)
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
