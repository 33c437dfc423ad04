#!/usr/bin/env python3
"""Generate the smooth test meshes of the mesh scenes (run once; outputs are committed).

One lumpy sphere (icosphere of 5120 faces, displaced radially by a smooth function), written
as
  lumpy.ply          binary PLY with vertex normals nx ny nz (the displaced surface's true
                     normals, by finite differences: neither trimesh's nor Mitsuba's
                     recomputed ones, so a render tells which normals were used)
  lumpy_bare.ply     the same vertices and faces, no normals
  lumpy.obj          v / vt / vn (spherical uvs with a seam, so vertices split there)
  lumpy_bare.obj     v / vt only (normals recomputed on the seam-split vertices)
"""
import os

import numpy as np
import trimesh

HERE = os.path.dirname(os.path.abspath(__file__))
AMP = 0.18


def radius(u):
    """Radius along unit directions u (N, 3): a smooth lumpy field."""
    x, y, z = u[:, 0], u[:, 1], u[:, 2]
    return 1.0 + AMP * (np.sin(3.1 * x + 0.4) * np.sin(2.3 * y + 1.1) * np.sin(2.7 * z + 0.3)
                        + 0.5 * np.sin(5.0 * x * y + 2.0 * z))


def surface(u):
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    return u * radius(u)[:, None]


def true_normals(u, h=1e-5):
    """Normal of the surface p(u) = r(u) u: cross product of its derivatives along two
    tangents of the unit sphere, by central differences."""
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    a = np.cross(u, np.where(np.abs(u[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = np.cross(u, a)
    dpa = (surface(u + h * a) - surface(u - h * a)) / (2 * h)
    dpb = (surface(u + h * b) - surface(u - h * b)) / (2 * h)
    n = np.cross(dpa, dpb)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return np.where(np.sum(n * u, 1, keepdims=True) < 0, -n, n)


def main():
    ico = trimesh.creation.icosphere(subdivisions=4)
    u = np.asarray(ico.vertices, np.float64)
    faces = np.asarray(ico.faces, np.int64)
    v = surface(u)
    n = true_normals(u)
    assert np.all(np.sum(np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
                         * v[faces].mean(1), 1) > 0), "faces must wind outward"

    header = ("ply\nformat binary_little_endian 1.0\nelement vertex {nv}\n"
              "property float x\nproperty float y\nproperty float z\n{normals}"
              "element face {nf}\nproperty list uchar int vertex_indices\nend_header\n")
    for name, with_n in (("lumpy.ply", True), ("lumpy_bare.ply", False)):
        vert = np.concatenate([v, n], 1) if with_n else v
        rec = np.zeros(len(faces), dtype=[("k", "u1"), ("i", "<i4", (3,))])
        rec["k"] = 3
        rec["i"] = faces
        with open(os.path.join(HERE, name), "wb") as fh:
            fh.write(header.format(nv=len(v), nf=len(faces),
                                   normals="property float nx\nproperty float ny\nproperty float nz\n"
                                   if with_n else "").encode())
            fh.write(vert.astype("<f4").tobytes())
            fh.write(rec.tobytes())

    # spherical uvs per corner; a face straddling the seam gets its small u's lifted by 1
    uc = u[faces] / np.linalg.norm(u[faces], axis=2, keepdims=True)
    phi = (np.arctan2(uc[..., 1], uc[..., 0]) / (2 * np.pi)) % 1.0
    straddle = phi.max(1) - phi.min(1) > 0.5
    phi[straddle] = np.where(phi[straddle] < 0.5, phi[straddle] + 1.0, phi[straddle])
    theta = np.arccos(np.clip(uc[..., 2], -1, 1)) / np.pi
    corner_uv = np.round(np.stack([phi, 1.0 - theta], -1), 6).reshape(-1, 2)
    vt, vt_index = np.unique(corner_uv, axis=0, return_inverse=True)
    vt_index = vt_index.reshape(-1, 3)
    for name, with_n in (("lumpy.obj", True), ("lumpy_bare.obj", False)):
        lines = ["# lumpy sphere (make_meshes.py)", "o lumpy"]
        lines += [f"v {a:.7f} {b:.7f} {c:.7f}" for a, b, c in v]
        lines += [f"vt {a:.6f} {b:.6f}" for a, b in vt]
        if with_n:
            lines += [f"vn {a:.7f} {b:.7f} {c:.7f}" for a, b, c in n]
        for fv, ft in zip(faces + 1, vt_index + 1):
            lines.append("f " + " ".join(f"{a}/{b}/{a}" if with_n else f"{a}/{b}" for a, b in zip(fv, ft)))
        with open(os.path.join(HERE, name), "w") as fh:
            fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
