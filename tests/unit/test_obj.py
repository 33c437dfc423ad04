"""OBJ files through trimesh's OBJ loader, read as Mitsuba 3 reads them, with file:line
errors for malformed statements."""
import numpy as np
import pytest

from mltcl.errors import SceneError
from mltcl.scene import load_scene
from mltcl.scene import shapes as S

SEAM = """# two triangles sharing an edge, with a uv seam on vertex 2
o first
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
vt 0 0
vt 1 0
vt 0 1
vt 0.5 0.5
vn 0 0 1
g half
usemtl a
f 1/1/1 2/2/1 3/3/1
usemtl b
s 1
f 2/4/1 4/2/1 3/3/1
"""


def test_trimesh_reads_the_file(tmp_path, monkeypatch):
    import trimesh
    calls = []
    real = trimesh.exchange.obj.load_obj
    monkeypatch.setattr(trimesh.exchange.obj, "load_obj", lambda *a, **k: calls.append(1) or real(*a, **k))
    (tmp_path / "m.obj").write_text(SEAM)
    S.load_obj(str(tmp_path / "m.obj"))
    assert calls == [1]


def test_one_vertex_per_triple_in_first_use_order(tmp_path):
    (tmp_path / "m.obj").write_text(SEAM)
    v, f, n, uv = S.load_obj(str(tmp_path / "m.obj"), flip_tex_coords=False)
    # triples in order of first use: 1/1/1 2/2/1 3/3/1 2/4/1 4/2/1 (objects, groups and
    # materials do not split the mesh)
    np.testing.assert_array_equal(v, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0]])
    assert f.tolist() == [[0, 1, 2], [3, 4, 2]]
    np.testing.assert_array_equal(n, np.tile([0, 0, 1], (5, 1)))
    np.testing.assert_array_equal(uv, [[0, 0], [1, 0], [0, 1], [0.5, 0.5], [1, 0]])
    flipped = S.load_obj(str(tmp_path / "m.obj"))[3]
    np.testing.assert_array_equal(flipped[:, 1], 1 - uv[:, 1])


def test_polygons_fans_and_relative_indices(tmp_path):
    (tmp_path / "p.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                                    "f 1 2 3 4\nf -1 -5 -2\nv 3 3 3\nv 4 4 3\nf 1 2 3 4 5\nf 6 -1 1\n")
    v, f, n, uv = S.load_obj(str(tmp_path / "p.obj"))
    assert n is None and uv is None
    # -1 is the latest vertex at that statement (5, later 7), not the file's last
    expect = [[1, 2, 3], [1, 3, 4], [5, 1, 4], [1, 2, 3], [1, 3, 4], [1, 4, 5], [6, 7, 1]]
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-1, 0.5, 0], [3, 3, 3], [4, 4, 3]])
    np.testing.assert_array_equal(v[f], positions[np.array(expect) - 1])


@pytest.mark.parametrize("text, line, needle", [
    ("v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "face with fewer than 3 vertices"),
    ("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n", 2, "cannot parse 'v 1 0 x'"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "face index 4 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n", 5, "face index 2 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", 4, "cannot parse"),
])
def test_malformed_obj_errors_name_the_line(tmp_path, text, line, needle):
    (tmp_path / "bad.obj").write_text(text)
    xml = tmp_path / "s.xml"
    xml.write_text('<scene version="3.0.0">\n<shape type="obj">\n'
                   '  <string name="filename" value="bad.obj"/>\n</shape>\n</scene>\n')
    with pytest.raises(SceneError) as ei:
        load_scene(str(xml))
    msg = str(ei.value)
    assert f"bad.obj:{line}: {needle}" in msg and f"{xml}:3" in msg, msg


def test_obj_without_faces(tmp_path):
    (tmp_path / "e.obj").write_text("v 0 0 0\n")
    with pytest.raises(S.MeshFileError, match="no faces"):
        S.load_obj(str(tmp_path / "e.obj"))
