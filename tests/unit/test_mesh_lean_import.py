"""The ``mltcl`` command imports trimesh without scipy (mltcl.scene.shapes.lean_trimesh):
every mesh format then loads the same arrays as with the full trimesh import, and scipy
stays unimported."""
import os
import subprocess
import sys

import numpy as np

from mltcl.scene import shapes as S

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MESHES = os.path.join(ROOT, "tests", "data", "scenes", "meshes")

LEAN_LOAD = """
import sys
import numpy as np
from mltcl.scene import shapes as S
S.lean_trimesh()
out = {}
for i, path in enumerate(sys.argv[2:]):
    for k, a in zip("vfnu", S.load_mesh_file(path)):
        if a is not None:
            out[f"{i}{k}"] = a
out["scipy"] = np.array(["scipy" in sys.modules])
np.savez(sys.argv[1], **out)
"""


def _files(tmp_path):
    import trimesh
    box = trimesh.creation.box()
    paths = [os.path.join(MESHES, n) for n in ("lumpy.ply", "lumpy_bare.ply", "lumpy.obj", "lumpy_bare.obj")]
    for ext in ("stl", "off", "glb"):
        paths.append(str(tmp_path / f"b.{ext}"))
        box.export(paths[-1])
    sc = trimesh.Scene()     # a glTF scene graph: node transforms applied on load
    sc.add_geometry(box, transform=trimesh.transformations.translation_matrix([5.0, 0, 0]))
    sc.add_geometry(box.copy(), transform=trimesh.transformations.rotation_matrix(0.5, [0, 0, 1]))
    paths.append(str(tmp_path / "scene.glb"))
    sc.export(paths[-1])
    return paths


def test_lean_trimesh_loads_every_format_alike(tmp_path):
    paths = _files(tmp_path)
    out = tmp_path / "lean.npz"
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    subprocess.run([sys.executable, "-c", LEAN_LOAD, str(out), *paths], check=True, env=env, cwd=ROOT)
    lean = np.load(out)
    assert not lean["scipy"][0]
    for i, path in enumerate(paths):
        for k, a in zip("vfnu", S.load_mesh_file(path)):
            if a is None:
                assert f"{i}{k}" not in lean.files, (path, k)
            else:
                assert np.array_equal(lean[f"{i}{k}"], a), (path, k)
