"""Stand-in assets for the published scene files in this folder (their meshes and textures
are not stored: SOURCES.md says where each file comes from).

``make_assets(xml_path, dest_dir)`` copies the XML (and the files it ``<include>``s, when
they are stored beside it) into ``dest_dir`` and writes, at every path the files name, a
small file of the same format: an icosphere as .obj / .ply (trimesh), a Mitsuba
.serialized with as many meshes as the highest ``shape_index`` asks for
(tests/unit/serialized_writer.py), an 8x8 image as .png / .jpg / .tga / .bmp / .exr / .hdr /
.pfm (OpenImageIO), a two-line .spd spectrum. ``$name`` in a filename is resolved with the
file's ``<default>`` values. Returns the path of the copied XML.
"""
from __future__ import annotations

import os
import re
import shutil
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "unit"))
from serialized_writer import write_serialized  # noqa: E402

MESH_EXT = {".obj", ".ply"}
IMAGE_EXT = {".png", ".jpg", ".jpeg", ".tga", ".bmp", ".exr", ".hdr", ".pfm", ".tif", ".tiff"}


def _defaults(root):
    return {e.get("name"): e.get("value", "") for e in root.iter("default")}


def _subst(value, defaults):
    return re.sub(r"\$(\w+)", lambda m: defaults.get(m.group(1), m.group(0)), value)


def _mesh():
    import trimesh
    m = trimesh.creation.icosphere(subdivisions=1, radius=0.5)
    uv = np.stack([0.5 + 0.5 * m.vertices[:, 0], 0.5 + 0.5 * m.vertices[:, 1]], -1)
    m.visual = trimesh.visual.TextureVisuals(uv=uv)
    return m


def _write_mesh(path):
    _mesh().export(path)


def _write_serialized(path, count):
    m = _mesh()
    uv = np.asarray(m.visual.uv)
    meshes = [dict(v=np.asarray(m.vertices), f=np.asarray(m.faces), n=np.asarray(m.vertex_normals),
                   uv=uv, name=f"mesh{i}") for i in range(count)]
    write_serialized(path, meshes)


def _write_image(path):
    import OpenImageIO as oiio
    y, x = np.mgrid[0:8, 0:8]
    img = np.stack([x / 7.0, y / 7.0, 0.25 + 0.5 * ((x + y) % 2)], -1) * 0.9 + 0.05
    ext = os.path.splitext(path)[1].lower()
    hdr = ext in (".exr", ".hdr", ".pfm")
    data = img.astype(np.float32) if hdr else np.round(img * 255).astype(np.uint8)
    spec = oiio.ImageSpec(8, 8, 3, oiio.FLOAT if hdr else oiio.UINT8)
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise RuntimeError(f"OpenImageIO cannot write {path}: {oiio.geterror()}")
    out.open(path, spec)
    out.write_image(data)
    out.close()


def _write_spd(path):
    with open(path, "w") as fh:
        fh.write("400 0.5\n700 0.5\n")


def _referenced(root, defaults):
    """(relative filename, kind, shape_index) for every file the scene names."""
    refs = []
    for el in root.iter():
        if el.tag == "include":
            refs.append((_subst(el.get("filename", ""), defaults), "include", None))
            continue
        fn = None
        for child in el:
            if child.tag == "string" and child.get("name") == "filename":
                fn = _subst(child.get("value", ""), defaults)
        if el.tag == "spectrum" and el.get("filename"):
            refs.append((_subst(el.get("filename"), defaults), "spd", None))
        if fn is None:
            continue
        index = 0
        for child in el:
            if child.tag == "integer" and child.get("name") in ("shape_index", "shapeIndex"):
                try:
                    index = int(_subst(child.get("value", "0"), defaults))
                except ValueError:
                    index = 0
        refs.append((fn, el.tag, index))
    return refs


def make_assets(xml_path, dest_dir):
    os.makedirs(dest_dir, exist_ok=True)
    src_dir = os.path.dirname(os.path.abspath(xml_path))
    out_xml = os.path.join(dest_dir, os.path.basename(xml_path))
    shutil.copyfile(xml_path, out_xml)
    todo = [out_xml]
    serialized = defaultdict(int)
    done = set()
    while todo:
        path = todo.pop()
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError:
            continue        # the loader reports it
        defaults = _defaults(root)
        base = os.path.dirname(path)
        for fn, kind, index in _referenced(root, defaults):
            if not fn or "$" in fn:
                continue
            target = os.path.normpath(os.path.join(base, fn.replace("\\", "/")))
            ext = os.path.splitext(target)[1].lower()
            os.makedirs(os.path.dirname(target), exist_ok=True)
            if kind == "include":
                stored = os.path.join(src_dir, os.path.relpath(target, dest_dir))
                if target not in done and os.path.isfile(stored):
                    shutil.copyfile(stored, target)
                    todo.append(target)
                done.add(target)
            elif ext == ".serialized":
                serialized[target] = max(serialized[target], index + 1)
            elif target in done or os.path.exists(target):
                continue
            elif ext in MESH_EXT:
                _write_mesh(target)
            elif ext in IMAGE_EXT:
                _write_image(target)
            elif ext == ".spd" or kind == "spd":
                _write_spd(target)
            done.add(target)
    for path, count in serialized.items():
        _write_serialized(path, count)
    return out_xml
