"""A writer of Mitsuba .serialized mesh files for tests (the format: mltcl/scene/serialized.py)."""
import struct
import zlib

import numpy as np


def write_serialized(path, meshes, version=4):
    """``meshes``: dicts with v (V,3), f (F,3) and optionally n (V,3), uv (V,2), colors
    (V,3), name, double (float64 data), face_normals (the file flag)."""
    out = bytearray()
    offsets = []
    for m in meshes:
        offsets.append(len(out))
        real = "<f8" if m.get("double") else "<f4"
        flags = (0x2000 if m.get("double") else 0x1000) | (0x0001 if m.get("n") is not None else 0) \
            | (0x0002 if m.get("uv") is not None else 0) | (0x0008 if m.get("colors") is not None else 0) \
            | (0x0010 if m.get("face_normals") else 0)
        body = bytearray(struct.pack("<I", flags))
        if version == 4:
            body += m.get("name", "").encode("utf-8") + b"\0"
        v = np.asarray(m["v"])
        body += struct.pack("<QQ", len(v), len(m["f"]))
        for key in ("v", "n", "uv", "colors"):
            if m.get(key) is not None:
                body += np.asarray(m[key], real).tobytes()
        body += np.asarray(m["f"], "<u4").tobytes()
        out += struct.pack("<HH", 0x041C, version) + zlib.compress(bytes(body))
    out += np.asarray(offsets, "<u8" if version == 4 else "<u4").tobytes() + struct.pack("<I", len(meshes))
    with open(path, "wb") as fh:
        fh.write(bytes(out))
