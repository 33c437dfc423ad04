"""Scene values that are finite but leave float32's range after transforms (or are too
large for the float32 kernels) are SceneErrors naming the element and its file:line, not
an internal error later (mltcl/scene/values.py MAGNITUDE_LIMIT, check_magnitude)."""
import pytest

import mltcl
from mltcl.errors import SceneError

HEAD = """<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
  <shape type="sphere"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
"""

CASES = {
    "scale": ('<shape type="cube"><transform name="to_world"><scale z="1e308"/></transform></shape>',
              "shape (cube): its geometry after to_world reaches 1e+308"),
    "translate": ('<shape type="rectangle"><transform name="to_world"><translate x="1e39"/></transform></shape>',
                  "shape (rectangle): its geometry"),
    "matrix": ('<shape type="disk"><transform name="to_world"><matrix value="1e30 0 0 0 0 1e30 0 0 0 0 1e30 0 '
               '0 0 0 1"/></transform></shape>', "shape (disk): its geometry"),
    "radius": ('<shape type="sphere"><float name="radius" value="1e39"/></shape>',
               'shape (sphere): property "radius" reaches 1e+39'),
    "scaled radius": ('<shape type="sphere"><float name="radius" value="1e10"/><transform name="to_world">'
                      '<scale value="1e10"/></transform></shape>', "shape (sphere): its geometry after to_world"),
    "alpha": ('<shape type="cube"><bsdf type="roughconductor"><float name="alpha" value="1e39"/></bsdf></shape>',
              'property "alpha" reaches 1e+39'),
    "center": ('<shape type="sphere"><point name="center" x="0" y="1e20" z="0"/></shape>', "shape (sphere)"),
    "point light": ('<emitter type="point"><point name="position" x="1e39" y="0" z="0"/></emitter>',
                    "emitter (point): its position"),
    "radiance": ('<shape type="cube"><emitter type="area"><rgb name="radiance" value="1e39"/></emitter></shape>',
                 'property "radiance" reaches 1e+39'),
    "to_uv": ('<shape type="cube"><bsdf type="diffuse"><texture type="checkerboard" name="reflectance">'
              '<transform name="to_uv"><scale x="1e39"/></transform></texture></bsdf></shape>', "to_uv reaches"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_out_of_range_is_a_scene_error(tmp_path, name):
    body, message = CASES[name]
    path = tmp_path / "s.xml"
    path.write_text(HEAD + "  " + body + "\n</scene>\n")
    with pytest.raises(SceneError) as e:
        mltcl.load_scene(str(path))
    assert f"{path}:6:" in str(e.value) and message in str(e.value), str(e.value)


def test_sensor_position_out_of_range(tmp_path):
    path = tmp_path / "s.xml"
    path.write_text(HEAD.replace('origin="0, 0, 4" target="0, 0, 0"', 'origin="0, 0, 1e39" target="0, 0, 0"')
                    + "</scene>\n")
    with pytest.raises(SceneError, match=r"s\.xml:3: sensor \(perspective\): its position \(to_world\) reaches 1e\+39"):
        mltcl.load_scene(str(path))


def test_large_but_usable_values_load(tmp_path):
    path = tmp_path / "s.xml"
    path.write_text(HEAD + '  <shape type="cube"><transform name="to_world"><scale value="1e17"/></transform>'
                    '<emitter type="area"><rgb name="radiance" value="1e17"/></emitter></shape>\n</scene>\n')
    assert len(mltcl.load_scene(str(path)).meshes) == 1
