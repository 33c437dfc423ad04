"""The numpy fast path for binary triangle PLYs (mltcl/scene/ply_fast.py) returns the same
arrays as trimesh's loader, and declines (so trimesh reads the file) anything else."""
import os

import numpy as np
import pytest

from mltcl.scene import shapes as S
from mltcl.scene.ply_fast import read_binary_triangles

trimesh = pytest.importorskip("trimesh")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MESHES = os.path.join(ROOT, "tests", "data", "scenes", "meshes")


def via_trimesh(path):
    loader = trimesh.exchange.load.mesh_loaders["ply"]
    with open(path, "rb") as fh:
        kw = loader(fh, file_type="ply", resolver=None, fix_texture=False, skip_materials=True)
    return S._concatenate(S._trimesh_parts(kw))


def assert_same(a, b):
    for x, y in zip(a, b):
        assert (x is None) == (y is None)
        if x is not None:
            assert x.dtype == y.dtype and np.array_equal(x, y)


def _uv_ply(tmp_path, encoding="binary"):
    m = trimesh.creation.icosphere(subdivisions=2)
    m.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(m.vertices), 2)))
    p = tmp_path / f"uv_{encoding}.ply"
    p.write_bytes(trimesh.exchange.ply.export_ply(m, encoding=encoding, vertex_normal=True))
    return str(p)


@pytest.mark.parametrize("name", ["lumpy.ply", "lumpy_bare.ply"])
def test_same_arrays_as_trimesh(name):
    path = os.path.join(MESHES, name)
    fast = read_binary_triangles(path, S.PLY_UV_NAMES)
    assert fast is not None
    assert_same(fast, via_trimesh(path))
    assert (fast[2] is None) == (name == "lumpy_bare.ply")


def test_normals_and_uvs(tmp_path):
    path = _uv_ply(tmp_path)
    fast = read_binary_triangles(path, S.PLY_UV_NAMES)
    assert fast is not None and fast[2] is not None and fast[3] is not None
    assert_same(fast, via_trimesh(path))
    assert_same(S.load_mesh_file(path), fast)


def test_declines_other_layouts(tmp_path):
    assert read_binary_triangles(_uv_ply(tmp_path, "ascii"), S.PLY_UV_NAMES) is None
    m = trimesh.creation.box()
    quads = tmp_path / "quads.ply"       # a face list of 4 indices: trimesh splits it
    v = np.asarray(m.vertices, np.float32)
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            f"end_header\n").encode()
    quads.write_bytes(head + v.tobytes() + np.uint8(4).tobytes() + np.array([0, 1, 2, 3], "<i4").tobytes())
    assert read_binary_triangles(str(quads), S.PLY_UV_NAMES) is None
    assert S.load_mesh_file(str(quads))[1].shape == (2, 3)
    bad = tmp_path / "bad.ply"           # an index out of range: trimesh's path reports it
    bad.write_bytes(head + v.tobytes()
                    + np.uint8(3).tobytes() + np.array([0, 1, 99], "<i4").tobytes())
    assert read_binary_triangles(str(bad), S.PLY_UV_NAMES) is None
    with pytest.raises(S.MeshFileError, match="out of range"):
        S.load_mesh_file(str(bad))
