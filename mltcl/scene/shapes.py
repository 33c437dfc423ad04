"""Shape geometry: Mitsuba's unit primitives and mesh files, in object space, plus the
world-space transform applied on load.

Every builder returns ``(vertices (V,3) float64, faces (F,3) int64, normals (V,3)|None,
uvs (V,2)|None)`` in object space, wound counter-clockwise seen from the outside (the
geometric normal ``cross(v1-v0, v2-v0)`` points outward / along +z).
"""
from __future__ import annotations

import importlib.abc
import os
import sys
from typing import Optional, Tuple

import numpy as np

from mltcl.scene import ply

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


#: segments around a tessellated cylinder (as DISK_SEGMENTS: its area is short by a factor
#: sin(2 pi/N) / (2 pi/N), about 1e-4, and its silhouette by r (1 - cos(pi/N)), about 8e-5 r)
CYLINDER_SEGMENTS = 256


def onb(n: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Two unit vectors s, t with (s, t, n) right-handed and orthonormal: the frame
    Mitsuba 3 builds around a unit ``n`` (Duff et al. 2017), which fixes where a
    cylinder's u = 0 is."""
    x, y, z = n
    sign = 1.0 if z >= 0 else -1.0
    a = -1.0 / (sign + z)
    b = x * y * a
    return (np.array([1 + sign * x * x * a, sign * b, -sign * x]), np.array([b, sign + y * y * a, -y]))


def cylinder(p0, p1, radius: float, segments: int = CYLINDER_SEGMENTS) -> MeshData:
    """Mitsuba 3's ``cylinder`` (open, no caps: the side of radius ``radius`` around the
    segment p0 -> p1), tessellated into ``segments`` quads around with the exact smooth
    normals (outward) at the vertices. uv as Mitsuba: u = phi / 2pi about the axis (phi
    measured from the frame's s towards t, :func:`onb`), v = 0 at p0 and 1 at p1; the
    seam's vertices are doubled so that u runs 0..1 on it."""
    p0, p1 = np.asarray(p0, np.float64), np.asarray(p1, np.float64)
    d = p1 - p0
    sv, tv = onb(d / np.linalg.norm(d))
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    ring = np.cos(phi)[:, None] * sv + np.sin(phi)[:, None] * tv
    ring[-1] = ring[0]
    v = np.vstack([p0 + radius * ring, p1 + radius * ring])
    n = np.vstack([ring, ring])
    u = phi / (2.0 * np.pi)
    uv = np.concatenate([np.stack([u, np.zeros_like(u)], 1), np.stack([u, np.ones_like(u)], 1)])
    j = np.arange(segments)
    top = j + segments + 1
    f = np.concatenate([np.stack([j, j + 1, top + 1], 1), np.stack([j, top + 1, top], 1)]).astype(np.int64)
    return v, f, n, uv


# ----------------------------------------------------------------------------- files
class MeshFileError(Exception):
    """Raised by the file loaders; the XML reader turns it into a SceneError."""


#: OBJ statements that only split a file into objects, groups, materials or smoothing
#: groups: mltcl reads an OBJ file as one mesh (as Mitsuba 3 does), so they are dropped
#: before trimesh sees the text (it would make one mesh per chunk)
_OBJ_GROUPING = (b"o", b"g", b"usemtl", b"mtllib", b"s")
_OBJ_ATTRIBUTES = (b"v", b"vt", b"vn")


def _obj_text_for_trimesh(path: str, data: bytes) -> bytes:
    """The OBJ text trimesh loads, after a check of every v/vt/vn/f statement (errors
    name the file:line, which trimesh's loader cannot): numbers must parse, a face needs
    3 or more corners whose indices exist. Negative (relative) indices become absolute
    ones, counted from the statement as OBJ and Mitsuba define them (trimesh counts them
    from the end of the file); polygons become Mitsuba's fans of triangles (0, i, i+1).
    Grouping statements are dropped."""
    counts = dict.fromkeys(_OBJ_ATTRIBUTES, 0)
    out = []
    for lineno, line in enumerate(data.splitlines(), 1):
        parts = line.split()
        if not parts or parts[0] in _OBJ_GROUPING:
            continue
        tag = parts[0]
        try:
            if tag in counts:
                [float(x) for x in parts[1:]]
                if len(parts) < (3 if tag == b"vt" else 4):
                    raise ValueError
                counts[tag] += 1
            elif tag == b"f":
                if len(parts) < 4:
                    raise MeshFileError(f"{path}:{lineno}: face with fewer than 3 vertices")
                corners = []
                for c in parts[1:]:
                    idx = c.split(b"/")
                    fixed = []
                    for kind, i in zip(_OBJ_ATTRIBUTES, idx):
                        if not i:
                            fixed.append(b"")
                            continue
                        k = int(i)
                        k = k if k > 0 else counts[kind] + k + 1
                        if not 1 <= k <= counts[kind]:
                            raise MeshFileError(f"{path}:{lineno}: face index {i.decode()} out of range "
                                                f"({counts[kind]} {kind.decode()} so far)")
                        fixed.append(b"%d" % k)
                    corners.append(b"/".join(fixed))
                # polygons as fans (0, i, i+1) here: trimesh's own split of quads differs
                out.extend(b"f " + b" ".join((corners[0], corners[i], corners[i + 1]))
                           for i in range(1, len(corners) - 1))
                continue
        except ValueError:
            raise MeshFileError(f"{path}:{lineno}: cannot parse {line.decode(errors='replace').strip()!r}")
        out.append(line)
    if not any(ln.startswith(b"f ") for ln in out):
        raise MeshFileError(f"{path}: OBJ file has no faces")
    return b"\n".join(out)


def load_obj(path: str, flip_tex_coords: bool = True) -> MeshData:
    """A Wavefront OBJ file through trimesh's OBJ loader, as Mitsuba 3 reads it: one mesh,
    one vertex per distinct ``v/vt/vn`` triple (trimesh's "unmerge" of the face indices),
    in the order the faces first use them, polygons split into fans, normals and uvs kept
    when every face has them. ``flip_tex_coords`` (Mitsuba's default) stores v as 1 - v."""
    import io
    trimesh = import_trimesh()
    with open(path, "rb") as fh:
        text = _obj_text_for_trimesh(path, fh.read())
    try:
        kw = trimesh.exchange.obj.load_obj(io.BytesIO(text), group_material=False, skip_materials=True,
                                           maintain_order=False)
        # one geometry per chunk, at the origin (OBJ has no node transforms)
        parts = [_mesh_arrays(g) for g in (kw["geometry"] if "geometry" in kw else {"": kw}).values()]
    except MeshFileError as e:
        raise MeshFileError(f"cannot read OBJ file {path}: {e}")
    except Exception as e:  # trimesh raises many kinds (IndexError, ValueError, ...)
        raise MeshFileError(f"cannot read OBJ file {path}: {type(e).__name__}: {e}")
    parts = [q for q in parts if len(q[1])]
    if len(parts) != 1:
        raise MeshFileError(f"cannot read OBJ file {path}: trimesh found {len(parts)} meshes in it")
    v, f, n, uv = _first_use_order(*parts[0])
    if uv is not None and flip_tex_coords:
        uv = np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])
    return v, f, n, uv


def _first_use_order(v, f, n, uv) -> MeshData:
    """The vertices renumbered in the order the faces first use them (the order of
    Mitsuba's OBJ loader); unused vertices dropped."""
    used, first = np.unique(f.reshape(-1), return_index=True)
    order = used[np.argsort(first, kind="stable")]
    new_index = np.full(len(v), -1, np.int64)
    new_index[order] = np.arange(len(order))
    return (v[order], new_index[f], None if n is None else n[order], None if uv is None else uv[order])


class _NoScipy(importlib.abc.MetaPathFinder):
    """An import finder that refuses scipy and its submodules."""

    def find_spec(self, name, path=None, target=None):
        if name == "scipy" or name.startswith("scipy."):
            raise ImportError(f"{name} left out of trimesh's import (mltcl.scene.shapes.lean_trimesh)")
        return None


#: whether import_trimesh() imports trimesh without scipy (lean_trimesh() sets it)
_lean = False


def lean_trimesh() -> None:
    """Make :func:`import_trimesh` import trimesh without scipy, for a process that uses
    trimesh only through this module (the ``mltcl`` command): trimesh imports
    scipy.spatial and scipy.sparse at its import for features the format loaders never
    use, and keeps a placeholder that raises ImportError when such a feature is called."""
    global _lean
    _lean = True


def import_trimesh():
    """The trimesh module; without scipy after :func:`lean_trimesh` while trimesh and
    scipy are not imported yet."""
    if _lean and "trimesh" not in sys.modules and "scipy" not in sys.modules:
        finder = _NoScipy()
        sys.meta_path.insert(0, finder)
        try:
            import trimesh
        finally:
            sys.meta_path.remove(finder)
    import trimesh
    return trimesh


# PLY vertex properties holding texture coordinates, in the order Mitsuba 3's PLY loader
# tries them (it reads them as they are: no v flip for PLY)
PLY_UV_NAMES = (("u", "v"), ("s", "t"), ("texture_u", "texture_v"))


def load_mesh_file(path: str, flip_tex_coords: bool = True) -> MeshData:
    """Load a mesh file with the vertex normals and uvs it holds (``None`` where it holds
    none; :func:`vertex_normals` recomputes them as Mitsuba 3 does).

    OBJ: :func:`load_obj` (trimesh's OBJ loader). Binary PLY: mltcl.scene.ply (numpy; the
    keywords trimesh's PLY loader returns, without importing trimesh). PLY, STL, OFF, GLB,
    glTF: trimesh's format loaders (``trimesh.exchange.load.mesh_loaders``), which return
    the file's arrays as Trimesh constructor keywords. No Trimesh object is built from them, so nothing is merged,
    reordered or cached away: the vertices are the file's, in the file's order."""
    if not os.path.isfile(path):
        raise MeshFileError(f"mesh file not found: {path}")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext == "obj":
        return load_obj(path, flip_tex_coords)
    try:
        kw = ply.read_binary_ply(path) if ext == "ply" else None
        if kw is None:
            kw = _trimesh_load(path, ext)
        parts = _trimesh_parts(kw)
    except MeshFileError as e:
        raise MeshFileError(f"cannot read mesh file {path}: {e}")
    except Exception as e:  # trimesh raises many kinds
        raise MeshFileError(f"cannot read mesh file {path}: {type(e).__name__}: {e}")
    parts = [q for q in parts if len(q[1])]
    if not parts:
        raise MeshFileError(f"mesh file {path} has no triangles")
    v, f, n, uv = _concatenate(parts)
    if uv is not None and ext in ("glb", "gltf"):
        # trimesh turns glTF's top-left uv origin into OpenGL's bottom-left; the file's
        # own values are what Mitsuba's texture lookup expects (as OBJ's after its v flip)
        uv = np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])
    return v, f, n, uv


def _trimesh_load(path: str, ext: str):
    """trimesh's format loader's output (Trimesh constructor keywords) for the file."""
    trimesh = import_trimesh()
    loader = trimesh.exchange.load.mesh_loaders.get(ext)
    if loader is None:
        raise MeshFileError(f"unsupported extension .{ext}")
    extra = {"fix_texture": False, "skip_materials": True} if ext == "ply" else {}
    with open(path, "rb") as fh:
        return loader(fh, file_type=ext, resolver=trimesh.resolvers.FilePathResolver(path), **extra)


def _trimesh_parts(kw) -> list:
    """(vertices, faces, normals|None, uvs|None) per mesh in a trimesh loader's output: one
    mesh's keywords, a list of them, or a scene (``geometry`` + ``graph``), whose node
    transforms are applied to the positions and normals."""
    if isinstance(kw, (list, tuple)):
        return [q for k in kw for q in _trimesh_parts(k)]
    if "geometry" in kw:
        trimesh = import_trimesh()
        geometry = {name: _mesh_arrays(g) for name, g in kw["geometry"].items()
                    if isinstance(g, dict) and "faces" in g}
        graph = trimesh.scene.transforms.SceneGraph(base_frame=kw.get("base_frame", "world"))
        graph.from_edgelist([(e["frame_from"], e["frame_to"],
                              {k: v for k, v in e.items() if k not in ("frame_from", "frame_to")})
                             for e in kw.get("graph") or ()])
        parts = []
        for node in graph.nodes_geometry:
            M, name = graph[node]
            if name in geometry:
                v, f, n, uv = geometry[name]
                M = np.asarray(M, np.float64)
                parts.append((transform_points(M, v), f, None if n is None else transform_normals(M, n), uv))
        if not graph.nodes_geometry:   # no graph: every geometry at the origin
            parts = list(geometry.values())
        return parts
    return [_mesh_arrays(kw)]


def _mesh_arrays(kw) -> MeshData:
    v = np.asarray(kw.get("vertices", np.zeros((0, 3))), dtype=np.float64).reshape(-1, 3)
    f = triangulate(kw.get("faces", np.zeros((0, 3), np.int64)))
    if len(f) and (f.min() < 0 or f.max() >= len(v)):
        raise MeshFileError(f"face index {int(f.max()) if f.max() >= len(v) else int(f.min())} "
                            f"out of range (the file has {len(v)} vertices)")
    n = kw.get("vertex_normals")
    n = np.asarray(n, np.float64) if n is not None and np.shape(n) == v.shape else None
    uv = None
    ply = (kw.get("metadata") or {}).get("_ply_raw")
    if ply is not None and "vertex" in ply:
        fields = ply["vertex"]["data"]
        names = getattr(getattr(fields, "dtype", None), "names", None) or list(fields)
        for a, b in PLY_UV_NAMES:
            if a in names and b in names:
                uv = np.stack([np.asarray(fields[a], np.float64).reshape(-1),
                               np.asarray(fields[b], np.float64).reshape(-1)], 1)
                break
    else:
        vis_uv = getattr(kw.get("visual"), "uv", None)
        if vis_uv is not None and np.shape(vis_uv) == (len(v), 2):
            uv = np.asarray(vis_uv, np.float64)
    return v, f, n, uv


def triangulate(faces) -> np.ndarray:
    """Faces as (F, 3) int64: polygons (a (F, k) array or a list of index lists) split into
    fans (0, i, i+1), the way Mitsuba 3's OBJ loader splits them."""
    if isinstance(faces, np.ndarray) and faces.dtype != object and faces.ndim == 2:
        rows = [faces]
    else:
        rows = [np.atleast_2d(np.asarray(q)) for q in faces]
    tris = []
    for q in rows:
        q = np.asarray(q, np.int64).reshape(len(q), -1)
        if q.shape[1] == 3 and len(rows) == 1:
            return q                      # triangles already: no fan to split
        if q.shape[1] < 3:
            if len(q):
                raise MeshFileError("a face with fewer than 3 vertices")
            continue
        fan = [[0, i, i + 1] for i in range(1, q.shape[1] - 1)]
        tris.append(q[:, fan].reshape(-1, 3))      # each face's triangles together, in face order
    return np.concatenate(tris) if tris else np.zeros((0, 3), np.int64)


def _concatenate(parts) -> MeshData:
    """One mesh from several; normals (uvs) are kept only when every part has them."""
    if len(parts) == 1:
        return parts[0]
    offs = np.cumsum([0] + [len(q[0]) for q in parts[:-1]])
    v = np.concatenate([q[0] for q in parts])
    f = np.concatenate([q[1] + o for q, o in zip(parts, offs)])
    n = np.concatenate([q[2] for q in parts]) if all(q[2] is not None for q in parts) else None
    uv = np.concatenate([q[3] for q in parts]) if all(q[3] is not None for q in parts) else None
    return v, f, n, uv


#: faces per block of :func:`vertex_normals`' per-face arithmetic: its temporaries stay in
#: the CPU's caches and are reused (a fresh array of every face per operation cost a page
#: fault per 4 KiB: 300 MB, 0.15 s, for a 1.3 M-triangle mesh)
NORMALS_BLOCK = 1 << 15


def vertex_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Smooth vertex normals as Mitsuba 3 recomputes them for a mesh without any
    (``Mesh::recompute_vertex_normals``): the sum over the faces around a vertex of the
    unit face normal times the face's interior angle at that vertex (Thuermer and
    Wuethrich 1998), normalised. Faces of zero area add nothing; a vertex whose sum is
    zero gets Mitsuba's placeholder (1, 0, 0). Per corner and coordinate the faces add in
    their order (np.add.at, block after block), and the three corners' sums then in turn."""
    v = np.asarray(v, np.float64)
    f = np.asarray(f, np.int64).reshape(-1, 3)
    n_faces = len(f)
    xyz = [np.ascontiguousarray(v[:, a]) for a in range(3)]
    acc = np.zeros((3, 3, len(v)))        # [corner, coordinate, vertex]
    blk = min(NORMALS_BLOCK, max(n_faces, 1))
    p0, e01, e02, e12, n = ([np.empty(blk) for _ in range(3)] for _ in range(5))
    t, length, inv, d, w = (np.empty(blk) for _ in range(5))

    def dot(a, b, out):
        np.multiply(a[0], b[0], out=out)
        np.multiply(a[1], b[1], out=t)
        out += t
        np.multiply(a[2], b[2], out=t)
        out += t

    for lo in range(0, n_faces, blk):
        m = min(blk, n_faces - lo)
        if m < blk:   # the last block: views of its length
            p0, e01, e02, e12, n = ([x[:m] for x in xs] for xs in (p0, e01, e02, e12, n))
            t, length, inv, d, w = (x[:m] for x in (t, length, inv, d, w))
        corners = np.ascontiguousarray(f[lo:lo + m].T)
        for a in range(3):
            np.take(xyz[a], corners[0], out=p0[a])
            np.take(xyz[a], corners[1], out=e01[a])
            np.take(xyz[a], corners[2], out=e02[a])
            e01[a] -= p0[a]
            e02[a] -= p0[a]
            np.subtract(e02[a], e01[a], out=e12[a])
        for a, (b, c) in enumerate(((1, 2), (2, 0), (0, 1))):     # n = e01 x e02
            np.multiply(e01[b], e02[c], out=n[a])
            np.multiply(e01[c], e02[b], out=t)
            n[a] -= t
        dot(n, n, length)
        np.sqrt(length, out=length)
        inv[:] = 0.0                                            # zero-area faces add nothing
        np.divide(1.0, length, out=inv, where=length > 0)
        # interior angle at each corner: atan2(|a x b|, a . b); |a x b| is twice the area at all three
        for k in range(3):
            if k == 0:
                dot(e01, e02, d)
            elif k == 1:
                dot(e12, e01, d)
                np.negative(d, out=d)
            else:
                dot(e02, e12, d)
            np.arctan2(length, d, out=w)
            w *= inv
            for a in range(3):
                np.multiply(n[a], w, out=t)
                np.add.at(acc[k, a], corners[k], t)
    out = np.zeros_like(v)
    for k in range(3):
        for a in range(3):
            out[:, a] += acc[k, a]
    length = np.linalg.norm(out, axis=1)
    good = length > 0
    out[good] /= length[good, None]
    out[~good] = (1.0, 0.0, 0.0)
    return out


# ----------------------------------------------------------------------------- transforms
def transform_points(M: np.ndarray, p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    h = p @ M[:3, :3].T + M[:3, 3]
    if np.allclose(M[3], [0, 0, 0, 1]):
        return h
    w = p @ M[3, :3] + M[3, 3]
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
