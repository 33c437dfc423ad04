"""Shape builders: Mitsuba's unit primitives and mesh files, in object space, plus the
world-space transform applied on load.

Every builder returns ``(vertices (V,3) float64, faces (F,3) int64, normals (V,3)|None,
uvs (V,2)|None)`` in object space, wound counter-clockwise seen from the outside (the
geometric normal ``cross(v1-v0, v2-v0)`` points outward / along +z).
"""
from __future__ import annotations

import os
from typing import Optional, Tuple

import numpy as np

MeshData = Tuple[np.ndarray, np.ndarray, Optional[np.ndarray], Optional[np.ndarray]]

DISK_SEGMENTS = 256


def rectangle() -> MeshData:
    """Mitsuba ``rectangle``: [-1,1]^2 at z=0, normal +z, uv = ((x+1)/2, (y+1)/2)."""
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
    f = np.array([[0, 1, 2], [2, 3, 0]], dtype=np.int64)
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    return v, f, n, uv


def cube() -> MeshData:
    """Mitsuba ``cube``: [-1,1]^3, 12 triangles, 24 vertices (per-face normals
    duplicated so shading is flat), outward normals, uv per face in [0,1]^2."""
    verts, norms, uvs, faces = [], [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            # two tangent axes forming a right-handed frame (t1, t2, n)
            a1 = (axis + 1) % 3
            t1 = np.zeros(3)
            t1[a1] = 1.0
            t2 = np.cross(n, t1)
            base = len(verts)
            for (s, t) in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                verts.append(n + s * t1 + t * t2)
                norms.append(n)
                uvs.append(((s + 1) / 2, (t + 1) / 2))
            faces.append([base, base + 1, base + 2])
            faces.append([base + 2, base + 3, base])
    return (np.array(verts, dtype=np.float64), np.array(faces, dtype=np.int64),
            np.array(norms, dtype=np.float64), np.array(uvs, dtype=np.float64))


def disk(segments: int = DISK_SEGMENTS) -> MeshData:
    """Unit disk at z=0, normal +z, as a triangle fan of ``segments`` triangles.

    NOTE: this approximates Mitsuba's analytic ``disk`` (area smaller by a factor
    sin(2pi/N)/(2pi/N) ~ 0.9999 for N=256). uv follows Mitsuba: (r, phi / 2pi);
    the seam vertex is duplicated so uv is continuous per triangle.
    """
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    ring = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=1)
    ring[-1] = ring[0]
    v = np.vstack([[0.0, 0.0, 0.0], ring])
    f = np.array([[0, i + 1, i + 2] for i in range(segments)], dtype=np.int64)
    n = np.tile([0.0, 0.0, 1.0], (len(v), 1))
    uv = np.concatenate([[[0.0, 0.0]], np.stack([np.ones_like(phi), phi / (2 * np.pi)], 1)])
    return v, f, n, uv


# ----------------------------------------------------------------------------- files
class MeshFileError(Exception):
    """Raised by the file loaders; the XML reader turns it into a SceneError."""


def load_obj(path: str, flip_tex_coords: bool = True) -> MeshData:
    """Minimal Wavefront OBJ reader (v / vt / vn / f, polygons fan-triangulated, negative
    indices). Vertices are unified per (v, vt, vn) triple so file normals/uvs are kept
    exactly. ``flip_tex_coords`` (Mitsuba's default) stores v as 1 - v."""
    P, T, N = [], [], []
    key_index = {}
    out_v, out_t, out_n, faces = [], [], [], []
    has_t = has_n = True
    any_face = False
    with open(path, "r", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            tag = parts[0]
            try:
                if tag == "v":
                    P.append([float(x) for x in parts[1:4]])
                elif tag == "vt":
                    T.append([float(x) for x in parts[1:3]] + [0.0] * (2 - len(parts[1:3])))
                elif tag == "vn":
                    N.append([float(x) for x in parts[1:4]])
                elif tag == "f":
                    any_face = True
                    idx = []
                    for c in parts[1:]:
                        s = c.split("/")
                        vi = int(s[0])
                        vi = vi - 1 if vi > 0 else len(P) + vi
                        ti = int(s[1]) if len(s) > 1 and s[1] else None
                        ni = int(s[2]) if len(s) > 2 and s[2] else None
                        if ti is not None:
                            ti = ti - 1 if ti > 0 else len(T) + ti
                        if ni is not None:
                            ni = ni - 1 if ni > 0 else len(N) + ni
                        if not (0 <= vi < len(P)) or (ti is not None and not 0 <= ti < len(T)) \
                                or (ni is not None and not 0 <= ni < len(N)):
                            raise MeshFileError(f"{path}:{lineno}: face index out of range")
                        has_t &= ti is not None
                        has_n &= ni is not None
                        key = (vi, ti, ni)
                        j = key_index.get(key)
                        if j is None:
                            j = key_index[key] = len(out_v)
                            out_v.append(vi)
                            out_t.append(ti)
                            out_n.append(ni)
                        idx.append(j)
                    if len(idx) < 3:
                        raise MeshFileError(f"{path}:{lineno}: face with fewer than 3 vertices")
                    for i in range(1, len(idx) - 1):
                        faces.append([idx[0], idx[i], idx[i + 1]])
            except ValueError:
                raise MeshFileError(f"{path}:{lineno}: cannot parse {line.strip()!r}")
    if not any_face:
        raise MeshFileError(f"{path}: OBJ file has no faces")
    P = np.asarray(P, dtype=np.float64)
    v = P[np.asarray(out_v)]
    n = uv = None
    if has_n and N:
        n = np.asarray(N, dtype=np.float64)[np.asarray(out_n)]
    if has_t and T:
        uv = np.asarray(T, dtype=np.float64)[np.asarray(out_t)]
        if flip_tex_coords:
            uv[:, 1] = 1.0 - uv[:, 1]
    return v, np.asarray(faces, dtype=np.int64), n, uv


def load_mesh_file(path: str, flip_tex_coords: bool = True) -> MeshData:
    """Load a mesh file: OBJ with the reader above, anything else through trimesh
    (``process=False, force='mesh'``), keeping vertex normals / uvs the file has."""
    if not os.path.isfile(path):
        raise MeshFileError(f"mesh file not found: {path}")
    if path.lower().endswith(".obj"):
        return load_obj(path, flip_tex_coords)
    import trimesh
    try:
        m = trimesh.load(path, process=False, force="mesh")
    except Exception as e:  # trimesh raises many kinds
        raise MeshFileError(f"cannot read mesh file {path}: {e}")
    if not hasattr(m, "faces") or len(m.faces) == 0:
        raise MeshFileError(f"mesh file {path} has no triangles")
    v = np.asarray(m.vertices, dtype=np.float64)
    f = np.asarray(m.faces, dtype=np.int64)
    n = None
    cached = m._cache.cache.get("vertex_normals") if hasattr(m, "_cache") else None
    if cached is not None and len(cached) == len(v):
        n = np.asarray(cached, dtype=np.float64)
    uv = None
    vis = getattr(m, "visual", None)
    if vis is not None and getattr(vis, "kind", None) == "texture" and getattr(vis, "uv", None) is not None:
        if len(vis.uv) == len(v):
            uv = np.asarray(vis.uv, dtype=np.float64)
    return v, f, n, uv


# ----------------------------------------------------------------------------- transforms
def transform_points(M: np.ndarray, p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    h = p @ M[:3, :3].T + M[:3, 3]
    w = p @ M[3, :3] + M[3, 3]
    if np.allclose(M[3], [0, 0, 0, 1]):
        return h
    return h / w[..., None]


def transform_normals(M: np.ndarray, n: np.ndarray) -> np.ndarray:
    inv_t = np.linalg.inv(M[:3, :3]).T
    out = np.asarray(n, dtype=np.float64) @ inv_t.T
    ln = np.linalg.norm(out, axis=-1, keepdims=True)
    ln[ln == 0] = 1.0
    return out / ln


def flip(data: MeshData) -> MeshData:
    """flip_normals: reverse the winding and negate the vertex normals."""
    v, f, n, uv = data
    return v, f[:, [0, 2, 1]].copy(), (None if n is None else -n), uv


def uniform_scale(M: np.ndarray, tol: float = 1e-6) -> Optional[float]:
    """The uniform scale factor of an affine similarity transform, or None."""
    if not np.allclose(M[3], [0, 0, 0, 1], atol=tol):
        return None
    A = M[:3, :3]
    G = A.T @ A
    s2 = float(np.trace(G) / 3.0)
    if s2 <= 0 or not np.allclose(G, s2 * np.eye(3), atol=tol * max(1.0, s2)):
        return None
    return float(np.sqrt(s2))
