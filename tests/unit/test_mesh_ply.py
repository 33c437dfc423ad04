"""Binary PLY files read with numpy (mltcl.scene.ply) give the arrays trimesh's PLY loader
gives (mltcl.scene.shapes.load_mesh_file, either way); files the reader does not take go
to trimesh."""
import os

import numpy as np
import pytest

from mltcl.scene import ply
from mltcl.scene import shapes as S

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MESHES = os.path.join(ROOT, "tests", "data", "scenes", "meshes")

NP_TYPE = {v: k for k, v in ply.PLY_TYPES.items() if k in ("char", "uchar", "short", "ushort", "int", "uint",
                                                          "float", "double")}


def write_binary_ply(path, vertex_props, faces, order="<", count_type="u1", index_type="i4", before=None,
                     comment="written by test_mesh_ply"):
    """A binary PLY: vertex_props [(name, array)] (one dtype each), faces a list of index
    lists; ``before``: an element (name, [(prop, array)]) written ahead of the vertices."""
    fmt = {"<": "binary_little_endian", ">": "binary_big_endian"}[order]
    head = ["ply", f"format {fmt} 1.0", f"comment {comment}"]
    body = b""
    for name, props in ([before] if before else []) + [("vertex", vertex_props)]:
        head.append(f"element {name} {len(props[0][1])}")
        head += [f"property {NP_TYPE[np.dtype(a.dtype).str[1:]]} {n}" for n, a in props]
        rec = np.empty(len(props[0][1]), [(n, order + np.dtype(a.dtype).str[1:]) for n, a in props])
        for n, a in props:
            rec[n] = a
        body += rec.tobytes()
    head += [f"element face {len(faces)}",
             f"property list {NP_TYPE[count_type]} {NP_TYPE[index_type]} vertex_indices", "end_header"]
    for f in faces:
        body += np.array([len(f)], order + count_type).tobytes() + np.asarray(f, order + index_type).tobytes()
    path.write_bytes(("\n".join(head) + "\n").encode() + body)
    return str(path)


def _grid(n=5, dtype=np.float32):
    rng = np.random.default_rng(3)
    v = rng.normal(size=(n * n, 3)).astype(dtype)
    tris = [[i * n + j, i * n + j + 1, (i + 1) * n + j] for i in range(n - 1) for j in range(n - 1)]
    quads = [[i * n + j, i * n + j + 1, (i + 1) * n + j + 1, (i + 1) * n + j] for i in range(n - 1) for j in range(n - 1)]
    return v, tris, quads, rng


def _via_trimesh(monkeypatch, path):
    with monkeypatch.context() as m:
        m.setattr(ply, "read_binary_ply", lambda p: None)
        return S.load_mesh_file(path)


def _same(a, b):
    for x, y in zip(a, b):
        assert (x is None) == (y is None)
        if x is not None:
            assert x.dtype == y.dtype and np.array_equal(x, y)


def _cases(tmp_path):
    v, tris, quads, rng = _grid()
    xyz = [(c, v[:, i]) for i, c in enumerate("xyz")]
    nrm = [(c, rng.normal(size=len(v)).astype(np.float32)) for c in ("nx", "ny", "nz")]
    cases = {
        "plain": write_binary_ply(tmp_path / "plain.ply", xyz, tris),
        "normals_uv": write_binary_ply(tmp_path / "nuv.ply", xyz + nrm + [("u", v[:, 0] * 0.5), ("v", v[:, 1])], tris),
        "st_uint_be": write_binary_ply(tmp_path / "st.ply", xyz + [("s", v[:, 2]), ("t", v[:, 0])], tris, order=">",
                                       index_type="u4"),
        "texture_uv_double": write_binary_ply(
            tmp_path / "tuv.ply", [(c, a.astype(np.float64)) for c, a in xyz]
            + [("texture_u", v[:, 1]), ("texture_v", v[:, 2]), ("red", np.arange(len(v), dtype=np.uint8))], tris),
        "quads_int_count": write_binary_ply(tmp_path / "quads.ply", xyz, quads, count_type="i4"),
        "element_before": write_binary_ply(tmp_path / "before.ply", xyz, tris,
                                           before=("material", [("id", np.arange(3, dtype=np.int16))])),
    }
    return cases


def test_numpy_reader_gives_trimeshs_arrays(tmp_path, monkeypatch):
    cases = _cases(tmp_path)
    cases["lumpy"] = os.path.join(MESHES, "lumpy.ply")
    cases["lumpy_bare"] = os.path.join(MESHES, "lumpy_bare.ply")
    for name, path in cases.items():
        assert ply.read_binary_ply(path) is not None, name
        _same(S.load_mesh_file(path), _via_trimesh(monkeypatch, path))
    assert S.load_mesh_file(cases["normals_uv"])[3] is not None    # uvs read (u, v)
    assert S.load_mesh_file(cases["st_uint_be"])[3] is not None
    assert len(S.load_mesh_file(cases["quads_int_count"])[1]) == 2 * 16


def test_other_files_go_to_trimesh(tmp_path, monkeypatch):
    v, tris, quads, _ = _grid()
    xyz = [(c, v[:, i]) for i, c in enumerate("xyz")]
    mixed = write_binary_ply(tmp_path / "mixed.ply", xyz, tris[:3] + quads[:2] + tris[3:])
    ascii_path = tmp_path / "a.ply"
    ascii_path.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    assert ply.read_binary_ply(str(ascii_path)) is None
    _same(S.load_mesh_file(str(ascii_path)), _via_trimesh(monkeypatch, str(ascii_path)))
    # faces of mixed sizes: trimesh's binary reader takes one list length, as before
    assert ply.read_binary_ply(mixed) is None
    for load in (S.load_mesh_file, lambda p: _via_trimesh(monkeypatch, p)):
        with pytest.raises(S.MeshFileError, match="mixed.ply"):
            load(mixed)


def test_truncated_file_is_a_mesh_file_error(tmp_path):
    v, tris, _, _ = _grid()
    path = write_binary_ply(tmp_path / "t.ply", [(c, v[:, i]) for i, c in enumerate("xyz")], tris)
    data = open(path, "rb").read()
    open(path, "wb").write(data[:-7])
    assert ply.read_binary_ply(path) is None
    with pytest.raises(S.MeshFileError, match="t.ply"):
        S.load_mesh_file(path)


def test_out_of_range_index_is_a_mesh_file_error(tmp_path):
    v, tris, _, _ = _grid()
    path = write_binary_ply(tmp_path / "r.ply", [(c, v[:, i]) for i, c in enumerate("xyz")], tris + [[0, 1, 99]])
    assert ply.read_binary_ply(path) is not None
    with pytest.raises(S.MeshFileError, match="r.ply.*out of range"):
        S.load_mesh_file(path)


def test_binary_ply_loads_without_trimesh():
    import subprocess
    import sys
    code = ("import sys\nfrom mltcl.scene import shapes as S\n"
            f"S.load_mesh_file({os.path.join(MESHES, 'lumpy.ply')!r})\nprint('trimesh' in sys.modules)")
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=ROOT, capture_output=True, text=True)
    assert out.stdout.split() == ["False"]


def test_a_header_comment_naming_end_header_is_a_comment(tmp_path, monkeypatch):
    v, tris, _, _ = _grid()
    xyz = [(c, v[:, i]) for i, c in enumerate("xyz")]
    plain = write_binary_ply(tmp_path / "plain.ply", xyz, tris)
    tricky = write_binary_ply(tmp_path / "tricky.ply", xyz, tris, comment="the data follows end_header")
    _same(S.load_mesh_file(tricky), _via_trimesh(monkeypatch, plain))
