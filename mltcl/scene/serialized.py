"""Mitsuba's ``.serialized`` mesh files (numpy and zlib).

The format (Mitsuba 0.4+, read by Mitsuba 3's ``serialized`` shape), little endian:
one record per mesh, each

* ``uint16`` format identifier 0x041C, ``uint16`` version (3 or 4), then a zlib stream of
* ``uint32`` flags (:data:`HAS_NORMALS`, :data:`HAS_TEXCOORDS`, :data:`HAS_COLORS`,
  :data:`FACE_NORMALS`, :data:`SINGLE_PRECISION`, :data:`DOUBLE_PRECISION`),
* version 4 only: the mesh name, a NUL-terminated UTF-8 string,
* ``uint64`` vertex count, ``uint64`` triangle count,
* positions (3 per vertex), normals (3), texture coordinates (2), colours (3), each
  present when its flag is, as float32 or float64,
* triangle indices, ``uint32`` (``uint64`` when there are more than 2^32 - 1 vertices);

and at the end of the file a table of where each record starts (``uint64`` each in
version 4, ``uint32`` in version 3), then the ``uint32`` number of meshes.
"""
from __future__ import annotations

import zlib
from typing import Dict, Optional, Tuple

import numpy as np

from .shapes import MeshData, MeshFileError

FORMAT_ID = 0x041C
VERSIONS = (3, 4)
HAS_NORMALS, HAS_TEXCOORDS, HAS_COLORS, FACE_NORMALS = 0x0001, 0x0002, 0x0008, 0x0010
SINGLE_PRECISION, DOUBLE_PRECISION = 0x1000, 0x2000
_HEADER = np.dtype([("format", "<u2"), ("version", "<u2")])


class SerializedFile:
    """One ``.serialized`` file held in memory: its meshes are read on request (a scene may
    name hundreds of them by ``shape_index``)."""

    def __init__(self, path: str):
        self.path = path
        try:
            with open(path, "rb") as fh:
                self.data = fh.read()
        except OSError as e:
            raise self._fail(f"cannot read it: {e.strerror or e}")
        self.version = self._header(0)
        self._offsets: Optional[np.ndarray] = None

    def _fail(self, msg) -> MeshFileError:
        return MeshFileError(f"serialized file {self.path}: {msg}")

    def _header(self, offset: int) -> int:
        if offset + 4 > len(self.data):
            raise self._fail(f"truncated (no mesh header at byte {offset})")
        h = np.frombuffer(self.data, _HEADER, 1, offset)[0]
        if h["format"] != FORMAT_ID:
            raise self._fail(f"not a Mitsuba serialized mesh (format id 0x{int(h['format']):04x} at byte "
                             f"{offset}, expected 0x{FORMAT_ID:04x})")
        if h["version"] not in VERSIONS:
            raise self._fail(f"unsupported version {int(h['version'])} (supported: 3, 4)")
        return int(h["version"])

    def offsets(self) -> np.ndarray:
        """Where each mesh record starts (the table at the end of the file)."""
        if self._offsets is None:
            n = len(self.data)
            if n < 8:
                raise self._fail("truncated (no table of meshes at its end)")
            count = int(np.frombuffer(self.data, "<u4", 1, n - 4)[0])
            size = 8 if self.version == 4 else 4
            start = n - 4 - size * count
            if count == 0 or start < 4:
                raise self._fail(f"the table at its end is broken (it claims {count} meshes)")
            offs = np.frombuffer(self.data, "<u8" if size == 8 else "<u4", count, start).astype(np.int64)
            if np.any(offs < 0) or np.any(offs >= start):
                raise self._fail("the table at its end points outside the file")
            self._offsets = offs
        return self._offsets

    def count(self) -> int:
        return len(self.offsets())

    def mesh(self, index: int) -> Tuple[MeshData, bool, str]:
        """(vertices, faces, normals|None, uvs|None), whether the file asks for face
        normals, and the mesh's name, of mesh ``index``."""
        if index == 0 and self._offsets is None:
            offset = 0
        else:
            offs = self.offsets()
            if not 0 <= index < len(offs):
                raise self._fail(f"shape_index {index} is out of range: the file holds {len(offs)} "
                                 f"mesh{'es' if len(offs) != 1 else ''} (0..{len(offs) - 1})")
            offset = int(offs[index])
        version = self._header(offset)
        try:
            d = zlib.decompressobj()
            raw = d.decompress(memoryview(self.data)[offset + 4:])
        except zlib.error as e:
            raise self._fail(f"mesh {index}: corrupt compressed data ({e})")
        return _parse(raw, version, lambda msg: self._fail(f"mesh {index}: {msg}"))


def _parse(raw: bytes, version: int, fail) -> Tuple[MeshData, bool, str]:
    pos = 0

    def take(dtype, count):
        nonlocal pos
        dt = np.dtype(dtype)
        end = pos + dt.itemsize * count
        if end > len(raw):
            raise fail("truncated (its data ends early)")
        a = np.frombuffer(raw, dt, count, pos)
        pos = end
        return a

    flags = int(take("<u4", 1)[0])
    name = ""
    if version == 4:
        end = raw.find(b"\0", pos)
        if end < 0:
            raise fail("truncated (no end to its name)")
        name = raw[pos:end].decode("utf-8", errors="replace")
        pos = end + 1
    nv, nf = (int(x) for x in take("<u8", 2))
    real = "<f8" if flags & DOUBLE_PRECISION else "<f4"
    v = take(real, 3 * nv).reshape(nv, 3).astype(np.float64)
    n = take(real, 3 * nv).reshape(nv, 3).astype(np.float64) if flags & HAS_NORMALS else None
    uv = take(real, 2 * nv).reshape(nv, 2).astype(np.float64) if flags & HAS_TEXCOORDS else None
    if flags & HAS_COLORS:
        take(real, 3 * nv)                       # vertex colours: not used
    f = take("<u8" if nv > 0xFFFFFFFF else "<u4", 3 * nf).reshape(nf, 3).astype(np.int64)
    if nf == 0:
        raise fail("has no triangles")
    if f.max() >= nv:
        raise fail(f"triangle index {int(f.max())} out of range (the mesh has {nv} vertices)")
    return (v, f, n, uv), bool(flags & FACE_NORMALS), name


def open_cached(path: str, cache: Dict[str, SerializedFile]) -> SerializedFile:
    """The file at ``path``, read once per ``cache`` (one scene load)."""
    if path not in cache:
        cache[path] = SerializedFile(path)
    return cache[path]
