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
