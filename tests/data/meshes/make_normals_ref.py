#!/usr/bin/env python3
"""Store the vertex normals Mitsuba 3 recomputes for meshes without normals
(normals_mitsuba.npz; run once, the output is committed; tests/unit/test_mesh_normals.py
compares mltcl's recomputation against it without needing Mitsuba):

  small_*   a 9-vertex PLY: irregular triangles, a zero-area face and the two vertices only
            it uses, an unreferenced vertex (Mitsuba gives those three (1, 0, 0))
  lumpy_*   tests/data/scenes/meshes/lumpy_bare.ply (2562 vertices, 5120 faces)

    python tests/data/meshes/make_normals_ref.py      (needs `pip install mitsuba`)
"""
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SMALL_V = np.array([[0, 0, 0], [1, 0, 0.2], [0, 1, 0.1], [1, 1, 0.7], [2, 0.3, 0.1],
                    [0.5, 0.5, 0.5], [3, 3, 3], [3, 3, 3], [5, 5, 5]], np.float64)
SMALL_F = np.array([[0, 1, 2], [1, 3, 2], [1, 4, 3], [0, 5, 1], [6, 7, 6], [2, 3, 5]], np.int64)


def write_small_ply(path):
    with open(path, "w") as fh:
        fh.write(f"ply\nformat ascii 1.0\nelement vertex {len(SMALL_V)}\nproperty float x\n"
                 f"property float y\nproperty float z\nelement face {len(SMALL_F)}\n"
                 "property list uchar int vertex_indices\nend_header\n")
        fh.writelines(" ".join(f"{c:.9g}" for c in p) + "\n" for p in SMALL_V)
        fh.writelines("3 " + " ".join(map(str, f)) + "\n" for f in SMALL_F)


def main():
    import tempfile
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        small = os.path.join(tmp, "small.ply")
        write_small_ply(small)
        lumpy = os.path.join(HERE, "..", "scenes", "meshes", "lumpy_bare.ply")
        for key, path in (("small", small), ("lumpy", lumpy)):
            m = mi.load_dict({"type": "ply", "filename": path})
            out[key + "_vertices"] = np.array(m.vertex_positions_buffer(), np.float64).reshape(-1, 3)
            out[key + "_faces"] = np.array(m.faces_buffer(), np.int64).reshape(-1, 3)
            out[key + "_normals"] = np.array(m.vertex_normals_buffer(), np.float64).reshape(-1, 3)
    np.savez_compressed(os.path.join(HERE, "normals_mitsuba.npz"), mitsuba_version=mi.__version__, **out)
    print({k: v.shape for k, v in out.items()})


if __name__ == "__main__":
    main()
