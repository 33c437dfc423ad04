"""Mesh files keep the normals and uvs they hold; meshes without normals get Mitsuba 3's
recomputed smooth normals; face_normals shades flat; flip_normals flips both kinds."""
import os

import numpy as np
import pytest

from mltcl.errors import SceneError
from mltcl.scene import load_scene
from mltcl.scene import shapes as S

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MESHES = os.path.join(ROOT, "tests", "data", "scenes", "meshes")
REF = np.load(os.path.join(ROOT, "tests", "data", "meshes", "normals_mitsuba.npz"))


def scene(tmp_path, body):
    p = tmp_path / "s.xml"
    p.write_text(f'<?xml version="1.0"?>\n<scene version="3.0.0">\n{body}\n</scene>\n')
    return load_scene(str(p))


def write_ply(path, v, faces, extra=(), face_lists=None):
    """ASCII PLY: vertex positions plus the named extra per-vertex columns."""
    names = [n for n, _ in extra]
    cols = [np.asarray(v, float)] + [np.asarray(c, float).reshape(len(v), -1) for _, c in extra]
    rows = np.concatenate(cols, 1)
    faces = face_lists if face_lists is not None else [list(f) for f in faces]
    head = ["ply", "format ascii 1.0", f"element vertex {len(v)}",
            "property float x", "property float y", "property float z"]
    head += [f"property float {n}" for n in names]
    head += [f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    body = [" ".join(f"{x:.9g}" for x in r) for r in rows]
    body += [f"{len(f)} " + " ".join(map(str, f)) for f in faces]
    path.write_text("\n".join(head + body) + "\n")
    return str(path)


@pytest.mark.parametrize("key", ["small", "lumpy"])
def test_recomputed_normals_equal_mitsuba(key):
    """Angle-weighted normals, zero-area faces skipped, (1, 0, 0) where nothing adds up:
    against the normals Mitsuba 3 computed for the same meshes (make_normals_ref.py)."""
    n = S.vertex_normals(REF[key + "_vertices"], REF[key + "_faces"])
    np.testing.assert_allclose(n, REF[key + "_normals"], atol=2e-6)


def test_recomputed_normals_weight_by_angle():
    # a vertex shared by a wide face (angle 90 deg, normal +z) and a thin one (about
    # 5.7 deg, normal +x): angle weighting leans on the wide face; area weighting would not
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, -1], [0, 0.1, -1]], float)
    f = np.array([[0, 1, 2], [0, 4, 3]])
    n0 = S.vertex_normals(v, f)[0]
    wide = np.cross(v[1] - v[0], v[2] - v[0])
    thin = np.cross(v[4] - v[0], v[3] - v[0])
    angle_wide, angle_thin = np.pi / 2, np.arctan2(0.1, 1.0)
    expect = angle_wide * wide / np.linalg.norm(wide) + angle_thin * thin / np.linalg.norm(thin)
    np.testing.assert_allclose(n0, expect / np.linalg.norm(expect), atol=1e-12)
    assert n0[2] > 0.99


def test_ply_normals_and_uvs_from_the_file(tmp_path):
    v = REF["small_vertices"][:6]
    f = REF["small_faces"][[0, 1, 2, 3, 5]]
    rng = np.random.default_rng(3)
    n = rng.normal(size=(6, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    uv = rng.random((6, 2))
    for a, b in S.PLY_UV_NAMES:
        path = write_ply(tmp_path / f"m_{a}.ply", v, f, extra=[("nx", n[:, 0]), ("ny", n[:, 1]), ("nz", n[:, 2]),
                                                                (a, uv[:, 0]), (b, uv[:, 1])])
        m = scene(tmp_path, f'<shape type="ply"><string name="filename" value="{path}"/></shape>').meshes[0]
        np.testing.assert_allclose(m.vertices, v, atol=1e-6)
        assert m.faces.tolist() == f.tolist()
        np.testing.assert_allclose(m.normals, n, atol=1e-6)
        np.testing.assert_allclose(m.uvs, uv, atol=1e-6)      # PLY uvs are not flipped


def test_ply_normals_follow_to_world_and_flip(tmp_path):
    base = '<shape type="ply"><string name="filename" value="{}"/>{}' \
           '<transform name="to_world"><scale x="2" y="1" z="0.5"/><rotate y="1" angle="40"/></transform></shape>'
    flip = '<boolean name="flip_normals" value="true"/>'
    with_n = os.path.join(MESHES, "lumpy.ply")
    bare = os.path.join(MESHES, "lumpy_bare.ply")
    s = scene(tmp_path, "\n".join([base.format(with_n, ""), base.format(with_n, flip),
                                   base.format(bare, ""), base.format(bare, flip)]))
    a, b, c, d = s.meshes
    raw = S.load_mesh_file(with_n)[2]
    M = np.diag([2.0, 1.0, 0.5])
    t = np.radians(40)
    R = np.array([[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]])
    expect = raw @ np.linalg.inv(R @ M)      # inverse transpose, applied to row vectors
    expect /= np.linalg.norm(expect, axis=1, keepdims=True)
    np.testing.assert_allclose(a.normals, expect, atol=1e-6)
    np.testing.assert_allclose(b.normals, -a.normals, atol=1e-12)
    assert b.faces.tolist() == a.faces[:, [0, 2, 1]].tolist()
    # recomputed on the world-space vertices (angles change under non-uniform scale)
    np.testing.assert_allclose(c.normals, S.vertex_normals(c.vertices, c.faces), atol=1e-12)
    assert not np.allclose(c.normals, S.vertex_normals(REF["lumpy_vertices"], REF["lumpy_faces"]), atol=1e-3)
    np.testing.assert_allclose(d.normals, -c.normals, atol=1e-12)
    # smooth normals point out of the closed surface, flipped ones in
    centroid = c.vertices.mean(0)
    assert np.mean(np.sum(c.normals * (c.vertices - centroid), 1) > 0) > 0.99


def test_face_normals_shade_flat(tmp_path):
    for fn in ("lumpy.ply", "lumpy_bare.ply", "lumpy.obj", "lumpy_bare.obj"):
        path = os.path.join(MESHES, fn)
        s = scene(tmp_path, f'<shape type="{fn[-3:]}"><string name="filename" value="{path}"/>'
                            f'<boolean name="face_normals" value="true"/></shape>')
        assert s.meshes[0].normals is None, fn


def test_obj_with_and_without_vn(tmp_path):
    with_n = os.path.join(MESHES, "lumpy.obj")
    bare = os.path.join(MESHES, "lumpy_bare.obj")
    s = scene(tmp_path, f'<shape type="obj"><string name="filename" value="{with_n}"/></shape>'
                        f'<shape type="obj"><string name="filename" value="{bare}"/></shape>')
    a, b = s.meshes
    ply = S.load_mesh_file(os.path.join(MESHES, "lumpy.ply"))
    # same surface; the OBJ splits vertices at the uv seam, each copy keeps the file's vn
    assert len(a.vertices) > len(ply[0])
    nearest = np.argmin(((a.vertices[:, None, :] - ply[0][None, ::1, :]) ** 2).sum(-1), axis=1)
    np.testing.assert_allclose(a.normals, ply[2][nearest], atol=2e-6)
    assert a.uvs is not None and b.uvs is not None
    np.testing.assert_allclose(b.normals, S.vertex_normals(b.vertices, b.faces), atol=1e-12)


def test_quads_and_polygons_are_fan_triangulated(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-1, 0.5, 0], [2, 0.5, 0]], float)
    path = write_ply(tmp_path / "q.ply", v, None, face_lists=[[0, 1, 2, 3], [3, 4, 0]])
    m = scene(tmp_path, f'<shape type="ply"><string name="filename" value="{path}"/></shape>').meshes[0]
    assert sorted(map(sorted, m.faces.tolist())) == sorted(map(sorted, [[0, 1, 2], [0, 2, 3], [3, 4, 0]]))
    np.testing.assert_allclose(m.normals[:5], np.tile([0, 0, 1], (5, 1)), atol=1e-12)
    np.testing.assert_allclose(m.normals[5], [1, 0, 0])   # unreferenced: Mitsuba's placeholder
    f = S.triangulate(np.array([[0, 1, 2, 3, 4]]))
    assert f.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4]]


def test_ply_bad_face_index_names_the_file(tmp_path):
    v = np.eye(3)
    path = write_ply(tmp_path / "bad.ply", v, [[0, 1, 7]])
    with pytest.raises(SceneError) as ei:
        scene(tmp_path, f'<shape type="ply"><string name="filename" value="{path}"/></shape>')
    msg = str(ei.value)
    assert "bad.ply" in msg and "out of range" in msg and "s.xml:3" in msg


def test_glb_node_transforms_and_normals(tmp_path):
    import trimesh
    mesh = trimesh.Trimesh(vertices=REF["lumpy_vertices"], faces=REF["lumpy_faces"], process=False)
    normals = S.load_mesh_file(os.path.join(MESHES, "lumpy.ply"))[2]
    mesh.vertex_normals = normals
    sc = trimesh.Scene()
    T = trimesh.transformations.translation_matrix([5.0, 0, 0]) @ trimesh.transformations.rotation_matrix(0.5, [0, 0, 1])
    sc.add_geometry(mesh, transform=T)
    path = str(tmp_path / "m.glb")
    sc.export(path)
    v, f, n, uv = S.load_mesh_file(path)
    np.testing.assert_allclose(v, REF["lumpy_vertices"] @ T[:3, :3].T + T[:3, 3], atol=1e-5)
    assert f.tolist() == REF["lumpy_faces"].tolist()
    np.testing.assert_allclose(n, normals @ T[:3, :3].T, atol=1e-5)


def _normals_whole_arrays(v, f):
    """vertex_normals as one pass of whole-mesh arrays (np.bincount per corner): what the
    block-wise version must equal bit for bit."""
    v = np.asarray(v, np.float64)
    f = np.asarray(f, np.int64).reshape(-1, 3)
    i0, i1, i2 = (np.ascontiguousarray(f[:, j]) for j in range(3))
    xyz = [np.ascontiguousarray(v[:, a]) for a in range(3)]
    p0 = [c[i0] for c in xyz]
    e01 = [c[i1] - q for c, q in zip(xyz, p0)]
    e02 = [c[i2] - q for c, q in zip(xyz, p0)]
    e12 = [b - a for a, b in zip(e01, e02)]
    n = [e01[1] * e02[2] - e01[2] * e02[1], e01[2] * e02[0] - e01[0] * e02[2], e01[0] * e02[1] - e01[1] * e02[0]]
    length = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    inv = np.divide(1.0, length, out=np.zeros_like(length), where=length > 0)

    def dot(a, b):
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    out = np.zeros_like(v)
    for idx, d in zip((i0, i1, i2), (dot(e01, e02), -dot(e12, e01), dot(e02, e12))):
        w = np.arctan2(length, d) * inv
        for a in range(3):
            out[:, a] += np.bincount(idx, weights=n[a] * w, minlength=len(v))
    length = np.linalg.norm(out, axis=1)
    good = length > 0
    out[good] /= length[good, None]
    out[~good] = (1.0, 0.0, 0.0)
    return out


@pytest.mark.parametrize("block", [7, 64, 1 << 15])
def test_block_wise_normals_equal_whole_array_ones(monkeypatch, block):
    # blocks of faces (the last one shorter), zero-area faces, a vertex no face uses and
    # vertices shared by many faces: the same bits as whole-array arithmetic
    rng = np.random.default_rng(11)
    v = rng.normal(size=(300, 3))
    f = rng.integers(0, 299, size=(1000, 3))
    f[::17, 1] = f[::17, 0]                  # degenerate: two corners the same vertex
    f[5::23] = f[5::23, :1]                  # all three
    monkeypatch.setattr(S, "NORMALS_BLOCK", block)
    got = S.vertex_normals(v, f)
    assert np.array_equal(got, _normals_whole_arrays(v, f))
    assert np.array_equal(got[299], [1.0, 0.0, 0.0])
    mesh_v, mesh_f = REF["lumpy_vertices"], REF["lumpy_faces"]
    assert np.array_equal(S.vertex_normals(mesh_v, mesh_f), _normals_whole_arrays(mesh_v, mesh_f))
