"""Binary PLY mesh files read with numpy: one ``np.frombuffer`` per element, without
importing trimesh (0.2 s of the ``mltcl`` command's start).

:func:`read_binary_ply` takes the common case: ``binary_little_endian`` or
``binary_big_endian``, scalar properties, and a ``face`` element whose only list is its
vertex indices (``vertex_indices`` or ``vertex_index``), every face with the same number
of vertices. It returns the keywords trimesh's PLY loader returns for such a file
(``vertices``, ``vertex_normals``, ``faces``, ``metadata["_ply_raw"]``), so that
mltcl.scene.shapes turns both into the same arrays; for any other file (ASCII, other list
properties, faces of mixed sizes, no vertices or faces) it returns None and trimesh
reads the file."""
from __future__ import annotations

from typing import Optional

import numpy as np

#: PLY scalar type -> numpy type code (without byte order)
PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
             "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
             "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}
#: the names exporters give a face's vertex index list (trimesh takes both)
FACE_INDEX_NAMES = ("vertex_indices", "vertex_index")
_BYTE_ORDER = {b"binary_little_endian": "<", b"binary_big_endian": ">"}
#: the header is read in pieces of this size until its end_header line
_HEADER_CHUNK = 1 << 16


def _header(fh):
    """(header lines, offset of the data) of an open PLY file, or None."""
    head = b""
    while True:
        chunk = fh.read(_HEADER_CHUNK)
        head += chunk
        at = head.find(b"\nend_header")       # the line, not the words in a comment
        if at >= 0:
            nl = head.find(b"\n", at + 1)
            if nl >= 0:
                return head[:at].split(b"\n"), nl + 1
        if not chunk or len(head) > 64 * _HEADER_CHUNK:
            return None


def _elements(lines):
    """(byte order, [(name, count, [(property name, type code | (count code, index code))])])
    from the header lines, or None where this reader does not take the file."""
    if not lines or lines[0].strip() != b"ply":
        return None
    order, elements = None, []
    for line in lines[1:]:
        w = line.split()
        if not w or w[0] in (b"comment", b"obj_info"):
            continue
        if w[0] == b"format" and len(w) == 3:
            order = _BYTE_ORDER.get(w[1])
        elif w[0] == b"element" and len(w) == 3 and w[2].isdigit():
            elements.append((w[1].decode("ascii", "replace"), int(w[2]), []))
        elif w[0] == b"property" and elements and len(w) == 3 and w[1].decode("ascii", "replace") in PLY_TYPES:
            elements[-1][2].append((w[2].decode("ascii", "replace"), PLY_TYPES[w[1].decode("ascii")]))
        elif w[0] == b"property" and elements and len(w) == 5 and w[1] == b"list":
            ct, it = (PLY_TYPES.get(x.decode("ascii", "replace")) for x in w[2:4])
            if ct is None or it is None:
                return None
            elements[-1][2].append((w[4].decode("ascii", "replace"), (ct, it)))
        else:
            return None
    return (order, elements) if order is not None else None


def read_binary_ply(path: str) -> Optional[dict]:
    """The trimesh PLY loader's keywords for the binary PLY file at ``path``, or None where
    trimesh has to read it (see the module docstring)."""
    with open(path, "rb") as fh:
        parsed = _header(fh)
        if parsed is None:
            return None
        lines, offset = parsed
        layout = _elements(lines)
        if layout is None:
            return None
        fh.seek(offset)
        data = fh.read()
    order, elements = layout
    names = [name for name, _, _ in elements]
    if "vertex" not in names or "face" not in names:
        return None
    pos, out = 0, {}
    for name, count, props in elements:
        lists = [p for p in props if isinstance(p[1], tuple)]
        if lists and (name != "face" or len(lists) > 1 or lists[0][0] not in FACE_INDEX_NAMES):
            return None
        if lists and not count:
            return None
        if lists:
            # every face as long as the first: the count field of each record says so
            first = pos + sum(np.dtype(order + t).itemsize for n, t in props[:props.index(lists[0])])
            ct, it = lists[0][1]
            if first + np.dtype(order + ct).itemsize > len(data):
                return None
            k = int(np.frombuffer(data, order + ct, 1, first)[0])
            if k < 3:
                return None
            fields = [(n, order + t) if n != lists[0][0] else (n, [("n", order + ct), ("i", order + it, (k,))])
                      for n, t in props]
        else:
            fields = [(n, order + t) for n, t in props]
        dt = np.dtype(fields)
        if pos + dt.itemsize * count > len(data):
            return None
        out[name] = np.frombuffer(data, dt, count, pos)
        pos += dt.itemsize * count
    vertex, face = out["vertex"], out["face"]
    if not len(vertex) or not len(face) or not all(c in vertex.dtype.names for c in "xyz"):
        return None
    index = next(n for n in FACE_INDEX_NAMES if n in face.dtype.names)
    if not (face[index]["n"] == face[index]["i"].shape[1]).all():
        return None
    faces = np.empty(face[index]["i"].shape, np.int64)   # one pass over the packed records
    faces[...] = face[index]["i"]
    kw = {"metadata": {"_ply_raw": {n: {"data": a, "length": len(a)} for n, a in out.items()}},
          "vertices": np.column_stack([vertex[c] for c in "xyz"]), "faces": faces}
    if all(c in vertex.dtype.names for c in ("nx", "ny", "nz")):
        kw["vertex_normals"] = np.column_stack([vertex[c] for c in ("nx", "ny", "nz")])
    return kw
