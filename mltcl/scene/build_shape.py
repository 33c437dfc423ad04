"""``<shape>``: mesh files (also Mitsuba's serialized), the built-in rectangle/cube/disk,
tessellated cylinders, and analytic spheres.

Every shape has the same frame (:func:`_shape_frame`): a name (its id, or a generated
``<type>_<n>``), ``to_world`` (a ``<transform>``, or an ``<animation>`` with keyframes
at the sensor's shutter open and close), ``flip_normals``, at most one bsdf (nested or
``<ref>``) and at most one nested area emitter. Geometry is then put in world space
(``shapes.py`` holds the object-space builders and the transforms): the renderer never
sees ``to_world``.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from . import serialized
from . import shapes as S
from .nodes import scene_error
from .registry import builder, plugin_type
from .types import Bsdf, Mesh, Sphere
from .values import check_magnitude, parse_float, parse_transform

_SHAPE_PROPS = ("to_world", "flip_normals")
_SHAPE_NESTED = ("bsdf", "ref", "emitter")
# Mitsuba 3 (Shape::Shape): a shape without a bsdf gets a diffuse one, black when the
# shape emits; one of each is shared by all such shapes: id -> albedo
_DEFAULT_BSDF_ALBEDO = {"__default_diffuse": 0.5, "__default_emitter_diffuse": 0.0}


@dataclass
class _ShapeFrame:
    """What every shape has, read before its geometry."""
    name: str
    to_world: Optional[np.ndarray]        # at shutter open (None: identity)
    to_world_t1: Optional[np.ndarray]     # at shutter close (None: not animated)
    to_world_node: object                 # the to_world element, for errors
    flip_normals: bool
    bsdf: int
    emitter: Optional[int]
    ref_names: List[str] = field(default_factory=list)  # named <ref>s: known properties


def _shape_name(ld, node, t):
    name = node.attrs.get("id")
    if not name:
        ld.unnamed_shapes += 1
        name = f"{t}_{ld.unnamed_shapes}"
        while name in ld.ids or name in ld.shape_names:
            ld.unnamed_shapes += 1
            name = f"{t}_{ld.unnamed_shapes}"
    ld.shape_names.add(name)
    return name


def _default_bsdf(ld, bsdf_id):
    if bsdf_id not in ld.default_bsdfs:
        albedo = _DEFAULT_BSDF_ALBEDO[bsdf_id]
        ld.default_bsdfs[bsdf_id] = ld.add_bsdf(Bsdf(kind="diffuse", reflectance=np.full(3, albedo),
                                                     id=bsdf_id))
    return ld.default_bsdfs[bsdf_id]


def _animation(ld, node, w):
    """(to_world at shutter open, at shutter close) of an <animation> with two keyframes."""
    frames = []
    for c in node.children:
        if c.tag != "transform":
            raise scene_error(c, f"{w}: <animation> may only contain <transform time=...> keyframes, "
                                 f"found <{c.tag}>")
        ts = c.attrs.get("time")
        if ts is None:
            raise scene_error(c, f'{w}: animation keyframe needs a "time" attribute')
        frames.append((parse_float(c, ts, f"{w}: keyframe time"), parse_transform(c, f"{w}: keyframe")))
    if len(frames) != 2:
        raise scene_error(node, f"{w}: exactly two animation keyframes are supported, found {len(frames)}")
    (t0, M0), (t1, M1) = frames
    cam = ld.scene.camera
    if not (math.isclose(t0, cam.shutter_open, abs_tol=1e-9)
            and math.isclose(t1, cam.shutter_close, abs_tol=1e-9)):
        raise scene_error(node, f"{w}: keyframe times ({t0:g}, {t1:g}) must equal the sensor's "
                                f"shutter_open/shutter_close ({cam.shutter_open:g}, {cam.shutter_close:g})")
    return M0, M1


def _shape_frame(ld, node, p) -> _ShapeFrame:
    t = node.attrs["type"]
    w = node.what
    name = _shape_name(ld, node, t)
    M0 = M1 = None
    tw = p.props.get("to_world")
    if tw is not None and tw.tag == "animation":
        M0, M1 = _animation(ld, tw, w)
    else:
        M0 = p.transform("to_world")
    flipn = p.bool("flip_normals", False)

    # bsdf / emitter among nested plugins and named refs
    bsdf_idx = None
    emitter_idx = None
    named_refs = [c for c in p.props.values() if c.tag == "ref"]
    for c in list(p.nested) + named_refs:
        if c.tag == "bsdf" or c.tag == "ref":
            if c.tag == "ref":
                idx, tnode = ld.resolve(c, ("bsdf", "emitter"))
                if tnode.tag == "emitter":
                    raise scene_error(c, f"{w}: emitters cannot be referenced; nest the <emitter> in the shape")
            if bsdf_idx is not None:
                raise scene_error(c, f"{w}: more than one bsdf")
            bsdf_idx = idx if c.tag == "ref" else ld.add_bsdf(ld.build(c))
        elif c.tag == "emitter":
            if emitter_idx is not None:
                raise scene_error(c, f"{w}: more than one emitter")
            et = plugin_type(c)
            if et != "area":
                raise scene_error(c, f'{w}: only "area" emitters can be attached to a shape, found "{et}"')
            emitter_idx = ld.add_emitter(ld.build(c))
        elif c.tag == "sensor":
            raise scene_error(c, f'{w}: a <sensor> attached to a shape ("{c.attrs.get("type", "?")}", Mitsuba\'s '
                                 "irradiance meters) is not supported; mltcl renders from one perspective or "
                                 "thinlens <sensor> in the <scene>")
        else:
            raise scene_error(c, f"{w}: unexpected nested <{c.tag}>; allowed here: <bsdf>, <ref>, <emitter>")
    if bsdf_idx is None:
        bsdf_idx = _default_bsdf(ld, "__default_diffuse" if emitter_idx is None
                                 else "__default_emitter_diffuse")
    return _ShapeFrame(name, M0, M1, tw, flipn, bsdf_idx, emitter_idx,
                       [c.attrs["name"] for c in named_refs])


def build_mesh_file(ld, node, p):
    """A mesh file, with its own normals and uvs where it has them (``shapes.py``;
    ``serialized.py`` for Mitsuba's own format, whose ``shape_index`` picks one of the
    meshes in the file). ``face_normals`` drops
    the normals (flat shading); ``flip_tex_coords`` (OBJ only) is Mitsuba's v flip."""
    s = _shape_frame(ld, node, p)
    w = node.what
    if not p.has("filename"):
        raise scene_error(node, f'{w}: needs a "filename" string property')
    fn = p.string("filename", "")
    face_normals = p.bool("face_normals", False)
    flip_tc = p.bool("flip_tex_coords", True)  # read for every type: check() rejects it but for OBJ
    index = p.int("shape_index", 0, minimum=0)  # likewise, but for serialized
    p.check(s.ref_names)
    path = node.path_of(fn)
    if not os.path.isfile(path):
        raise scene_error(p.node_of("filename"), f'{w}: mesh file not found: "{path}"')
    try:
        if node.attrs["type"] == "serialized":
            # the file's own face-normals flag is ignored, as Mitsuba 3's loader ignores it
            data, _, _ = serialized.open_cached(path, ld.serialized_files).mesh(index)
        else:
            data = S.load_mesh_file(path, flip_tc)
    except S.MeshFileError as ex:
        raise scene_error(p.node_of("shape_index" if "shape_index" in str(ex) else "filename"), f"{w}: {ex}")
    if face_normals:
        data = (data[0], data[1], None, data[3])
        normals_from = "flat"
    else:
        normals_from = "file" if data[2] is not None else "recomputed"
    _add_mesh(ld, node, s, data, normals_from)


# registered in the order errors list the types: mesh files, built-in meshes, sphere
builder("shape", "obj", props=_SHAPE_PROPS + ("filename", "face_normals", "flip_tex_coords"),
        nested=_SHAPE_NESTED)(build_mesh_file)
builder("shape", "ply", "stl", "off", "glb", "gltf", props=_SHAPE_PROPS + ("filename", "face_normals"),
        nested=_SHAPE_NESTED)(build_mesh_file)
builder("shape", "serialized", props=_SHAPE_PROPS + ("filename", "face_normals", "shape_index"),
        nested=_SHAPE_NESTED)(build_mesh_file)

_BUILTIN_MESHES = {"rectangle": S.rectangle, "cube": S.cube, "disk": S.disk}


@builder("shape", *_BUILTIN_MESHES, props=_SHAPE_PROPS, nested=_SHAPE_NESTED)
def build_builtin_mesh(ld, node, p):
    s = _shape_frame(ld, node, p)
    p.check(s.ref_names)
    _add_mesh(ld, node, s, _BUILTIN_MESHES[node.attrs["type"]](), "shape")


@builder("shape", "cylinder", props=_SHAPE_PROPS + ("p0", "p1", "radius"), nested=_SHAPE_NESTED)
def build_cylinder(ld, node, p):
    """Mitsuba 3's open cylinder from ``p0`` to ``p1`` (defaults (0,0,0), (0,0,1)) of
    ``radius`` (default 1), tessellated finely with smooth normals (``shapes.cylinder``)."""
    s = _shape_frame(ld, node, p)
    p0 = p.point("p0", (0.0, 0.0, 0.0))
    p1 = p.point("p1", (0.0, 0.0, 1.0))
    radius = p.float("radius", 1.0, positive=True)
    p.check(s.ref_names)
    if np.linalg.norm(p1 - p0) == 0:
        raise scene_error(p.node_of("p1"), f"{node.what}: p0 and p1 must differ (the cylinder has no length)")
    _add_mesh(ld, node, s, S.cylinder(p0, p1, radius), "shape")


def _add_mesh(ld, node, s: _ShapeFrame, data, normals_from):
    """Put object-space mesh ``data`` in world space and add it to the scene."""
    w = node.what
    if s.flip_normals:
        data = S.flip(data)
    v, f, n, uv = data
    M0 = s.to_world
    if M0 is not None:
        if abs(np.linalg.det(M0[:3, :3])) < 1e-300:
            raise scene_error(s.to_world_node, f"{w}: to_world is singular")
        v0 = S.transform_points(M0, v)
        n0 = None if n is None else S.transform_normals(M0, n)
    else:
        v0, n0 = v.copy(), (None if n is None else n.copy())
    if normals_from == "recomputed":
        # Mitsuba 3 recomputes smooth normals for a mesh file without any, on the
        # world-space vertices (after flip_normals' reversed winding, so they flip too)
        n0 = S.vertex_normals(v0, f)
    mesh = Mesh(name=s.name, vertices=v0, faces=f, normals=n0, uvs=uv, bsdf=s.bsdf,
                emitter=s.emitter, normals_from=normals_from, loc=node.loc)
    if s.to_world_t1 is not None:
        mesh.vertices_t1 = S.transform_points(s.to_world_t1, v)
    for key in ("vertices", "vertices_t1"):
        check_magnitude(node, w, "its geometry after to_world", getattr(mesh, key, None))
    ld.scene.meshes.append(mesh)


@builder("shape", "sphere", props=_SHAPE_PROPS + ("center", "radius"), nested=_SHAPE_NESTED)
def build_sphere(ld, node, p):
    """An analytic sphere; ``to_world`` must be a similarity (it moves and scales the
    sphere), and an animation must not change the radius."""
    s = _shape_frame(ld, node, p)
    w = node.what
    center = p.point("center", (0.0, 0.0, 0.0))
    radius = p.float("radius", 1.0, positive=True)
    p.check(s.ref_names)
    centers = []
    radii = []
    mats = [np.eye(4) if s.to_world is None else s.to_world]
    if s.to_world_t1 is not None:
        mats.append(s.to_world_t1)
    for M in mats:
        scale = S.uniform_scale(M)
        if scale is None:
            raise scene_error(s.to_world_node, f"{w}: to_world of a sphere must be a similarity transform "
                                               f"(uniform scale, rotation, translation); non-uniform scale found")
        centers.append(S.transform_points(M, center))
        radii.append(radius * scale)
    for c, r in zip(centers, radii):
        check_magnitude(node, w, "its geometry after to_world", c, float(r))
    if len(radii) == 2 and not np.isclose(radii[0], radii[1], rtol=1e-6):
        raise scene_error(s.to_world_node, f"{w}: the sphere's radius must not change during the animation")
    sph = Sphere(name=s.name, center=centers[0], radius=float(radii[0]), bsdf=s.bsdf,
                 emitter=s.emitter, flip_normals=s.flip_normals, loc=node.loc)
    if len(centers) == 2:
        sph.center_t1 = centers[1]
    ld.scene.spheres.append(sph)
