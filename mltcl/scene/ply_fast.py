"""Fast path for the common binary PLY: read with numpy alone, without importing trimesh.

trimesh's import costs 0.2 s, and 1 s where scipy is installed (trimesh imports it), which
is a fifth of the time a 1.3 M-triangle scene takes to start rendering. This reader takes
only the layout that mesh exporters write for triangle meshes (trimesh, Blender, Mitsuba):
``binary_little_endian``, one ``vertex`` element of float/double properties, one ``face``
element holding only a ``list uchar int|uint vertex_indices`` (or ``vertex_index``) with
three indices in every face. It returns None for anything else, and the caller then uses
trimesh's loader (mltcl/scene/shapes.py), so both give the same arrays: positions, the
normals where the file has nx/ny/nz, and the uvs named as in ``PLY_UV_NAMES``.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

_SCALARS = {"float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8"}
_INDEX = {"int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4"}
_COUNT = ("uchar", "uint8")


def _header(fh) -> Optional[tuple]:
    if fh.readline().strip() != b"ply":
        return None
    elements = []          # [name, count, [(prop name, type tokens)]]
    fmt = None
    for _ in range(10000):
        line = fh.readline()
        if not line:
            return None
        tok = line.decode("ascii", "replace").split()
        if not tok or tok[0] in ("comment", "obj_info"):
            continue
        if tok[0] == "end_header":
            return fmt, elements
        if tok[0] == "format" and len(tok) >= 2:
            fmt = tok[1]
        elif tok[0] == "element" and len(tok) == 3:
            elements.append([tok[1], int(tok[2]), []])
        elif tok[0] == "property" and elements:
            elements[-1][2].append((tok[-1], tok[1:-1]))
        else:
            return None
    return None


def read_binary_triangles(path: str, uv_names) -> Optional[tuple]:
    """(vertices (V, 3) float64, faces (F, 3) int64, normals or None, uvs or None), or None
    when the file is not a binary little-endian triangle PLY of the simple layout."""
    with open(path, "rb") as fh:
        try:
            head = _header(fh)
        except (ValueError, UnicodeError):
            return None
        if head is None:
            return None
        fmt, elements = head
        if fmt != "binary_little_endian" or [e[0] for e in elements] != ["vertex", "face"]:
            return None
        (_, n_v, vprops), (_, n_f, fprops) = elements
        if any(len(t) != 1 or t[0] not in _SCALARS for _, t in vprops):
            return None
        if len(fprops) != 1 or fprops[0][0] not in ("vertex_indices", "vertex_index"):
            return None
        t = fprops[0][1]
        if len(t) != 3 or t[0] != "list" or t[1] not in _COUNT or t[2] not in _INDEX:
            return None
        vdt = np.dtype([(name, _SCALARS[t[0]]) for name, t in vprops])
        fdt = np.dtype([("n", "u1"), ("i", _INDEX[t[2]], (3,))])
        data = fh.read(vdt.itemsize * n_v + fdt.itemsize * n_f)
    if len(data) != vdt.itemsize * n_v + fdt.itemsize * n_f:
        return None
    vert = np.frombuffer(data, vdt, n_v)
    face = np.frombuffer(data, fdt, n_f, offset=vdt.itemsize * n_v)
    names = vdt.names
    if not all(k in names for k in "xyz") or n_f == 0 or not (face["n"] == 3).all():
        return None                       # polygons, no faces, an odd file: trimesh (and its errors)
    idx = face["i"]
    if idx.min() < 0 or idx.max() >= n_v:
        return None
    v = np.stack([vert[k].astype(np.float64) for k in "xyz"], axis=1)
    f = idx.astype(np.int64)
    n = np.stack([vert[k].astype(np.float64) for k in ("nx", "ny", "nz")], axis=1) \
        if all(k in names for k in ("nx", "ny", "nz")) else None
    uv = None
    for a, b in uv_names:
        if a in names and b in names:
            uv = np.stack([vert[a].astype(np.float64), vert[b].astype(np.float64)], axis=1)
            break
    return v, f, n, uv
