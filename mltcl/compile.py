"""Scene -> PackedScene: the only place where host objects become the flat arrays the
kernels read (struct layouts in mltcl/device/layout.py, codes in mltcl/device/constants.py,
the kernels' scene parameters in mltcl/device/kernel_args.py SCENE). No pyopencl here except
in ``PackedScene.upload``."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from mltcl.accel.bvh import MAX_DEPTH as BVH_MAX_DEPTH
from mltcl.accel.bvh_device import build_bvh_auto
from mltcl.accel.wide import collapse_bvh, leaf_blocks
from mltcl.device import constants as C, layout as L
from mltcl.device.kernel_args import SCENE
from mltcl.errors import SceneError
from mltcl.scene.bsdf_plugin import fresnel_diffuse_reflectance  # noqa: F401 (tests use it from here)
from mltcl.scene.build_bsdf import BSDF_MODIFIERS, BSDF_PLUGINS
from mltcl.scene.types import Bsdf, Camera, Scene, Texture

# codes shared with the kernels: declared in mltcl/device/constants.py (-> common/constants.h)
NULL_INDEX = C.NULL["NULL_INDEX"]
TRI_HAS_NORMALS, TRI_HAS_UV, PRIM_MOVING, SPHERE_FLIP = (
    C.PRIM_FLAGS[k] for k in ("tri_has_normals", "tri_has_uv", "prim_moving", "sphere_flip"))
MAT_TWOSIDED, MAT_NONLINEAR = C.MAT_FLAGS["twosided"], C.MAT_FLAGS["nonlinear"]
MICROFACET = C.MICROFACET.codes
BSDF_TYPES = {name: p.code for name, p in BSDF_PLUGINS.items()}   # Material.type per Bsdf.kind
(LIGHT_TRIANGLE, LIGHT_SPHERE, LIGHT_POINT, LIGHT_CONSTANT, LIGHT_ENVMAP, LIGHT_SPOT,
 LIGHT_DIRECTIONAL) = (C.LIGHT[k] for k in C.LIGHT.names)
TEX_BITMAP, TEX_CHECKER = C.TEX["bitmap"], C.TEX["checker"]
WRAP = C.WRAP.codes
#: traversal stack entries the kernels have unless the host asks for more (common/portable.h)
BVH_STACK_DEFAULT = 64


def luminance(rgb) -> float:
    r, g, b = np.asarray(rgb, np.float64)[:3]
    return float(0.212671 * r + 0.715160 * g + 0.072169 * b)


@dataclass
class PackedScene:
    camera: np.ndarray
    pos0: np.ndarray          # 9 floats per triangle (BVH leaf order), shutter open
    pos1: np.ndarray          # the same at shutter close (a dummy when nothing moves)
    normals: np.ndarray
    uvs: np.ndarray
    tri_vidx: np.ndarray
    tri_info: np.ndarray
    spheres: np.ndarray
    nodes: np.ndarray         # BvhNode (bvh_width 2) or BvhNode4 / BvhNode8
    prim_index: np.ndarray    # binary tree only (a dummy for wide trees)
    blocks: np.ndarray        # TriBlock leaf blocks (wide trees; a dummy for the binary one)
    blocks1: np.ndarray       # the same at shutter close (a dummy unless a triangle moves)
    materials: np.ndarray
    textures: np.ndarray
    texels: np.ndarray
    lights: np.ndarray
    light_cdf: np.ndarray
    env_data: np.ndarray
    n_tris: int
    n_spheres: int
    n_lights: int
    env_light: int
    width: int
    height: int
    bvh_depth: int
    has_motion: bool = False
    bvh_width: int = 2
    bvh_stack: int = BVH_STACK_DEFAULT
    stats: Dict[str, float] = field(default_factory=dict)

    # the kernels' scene parameters (mltcl/device/kernel_args.py SCENE), by attribute name
    BUFFERS = tuple(a.host or a.name for a in SCENE.args if a.buffer)

    def kernel_defines(self) -> Dict[str, int]:
        """-D values every program that traverses this scene must be built with."""
        d = {"MLT_HAS_MOTION": 1 if self.has_motion else 0, "MLT_BVH_WIDTH": self.bvh_width}
        if self.bvh_stack > BVH_STACK_DEFAULT:
            d["MLT_BVH_STACK"] = self.bvh_stack
        return d

    def upload(self, device) -> dict:
        """The scene's kernel arguments by name (bind with ``scene=`` or SCENE.bind): a
        device buffer per array (a CPU device reads the arrays in place: they are not
        changed after compile_scene), the counts as scalars."""
        return {a.name: device.buffer(np.ascontiguousarray(getattr(self, a.host or a.name)), share=True) if a.buffer
                else getattr(self, a.host or a.name) for a in SCENE.args}

    @property
    def nbytes(self) -> int:
        return int(sum(getattr(self, n).nbytes for n in self.BUFFERS))


# ----------------------------------------------------------------------------- camera
def camera_tan_half(cam: Camera):
    w, h = cam.width, cam.height
    aspect = w / h
    t = math.tan(math.radians(cam.fov_deg) * 0.5)
    axis = cam.fov_axis
    if axis == "smaller":
        axis = "x" if w <= h else "y"
    elif axis == "larger":
        axis = "y" if w <= h else "x"
    if axis == "x":
        return t, t / aspect
    if axis == "y":
        return t * aspect, t
    if axis == "diagonal":
        d = math.hypot(w, h)
        return t * w / d, t * h / d
    raise SceneError(f"unsupported fov_axis {cam.fov_axis!r} (x, y, diagonal, smaller, larger)", cam.loc)


def pack_camera(cam: Camera, hide_emitters: bool = False) -> np.ndarray:
    c = L.CAMERA.zeros(1)
    m = np.asarray(cam.to_world, np.float64)
    c["pos"] = m[:3, 3]
    for name, col in (("axis_x", 0), ("axis_y", 1), ("axis_z", 2)):
        v = m[:3, col]
        n = np.linalg.norm(v)
        if not n > 0:
            raise SceneError("sensor to_world is singular", cam.loc)
        c[name] = v / n
    tx, ty = camera_tan_half(cam)
    c["tan_half_x"], c["tan_half_y"] = tx, ty
    c["near_clip"], c["far_clip"] = cam.near_clip, cam.far_clip
    c["aperture_radius"] = cam.aperture_radius if cam.kind == "thinlens" else 0.0
    c["focus_distance"] = cam.focus_distance
    c["width"], c["height"] = cam.width, cam.height
    c["shutter_open"], c["shutter_close"] = cam.shutter_open, cam.shutter_close
    c["hide_emitters"] = 1 if hide_emitters else 0
    return c


# ----------------------------------------------------------------------------- materials
class _TexturePool:
    def __init__(self):
        self.entries: List[np.void] = []
        self.texels: List[np.ndarray] = []
        self.n_texels = 0
        self._ids: Dict[int, int] = {}
        self.n_main = 0                        # the scene's own Materials come first
        self.sub_materials: List[np.void] = []

    def add(self, tex: Texture) -> int:
        if id(tex) in self._ids:
            return self._ids[id(tex)]
        t = L.TEXTURE.zeros(1)[0]
        uv = np.asarray(tex.to_uv, np.float64)
        t["to_uv"] = [uv[0, 0], uv[0, 1], uv[0, 2], uv[1, 0], uv[1, 1], uv[1, 2]]
        if tex.kind == "checkerboard":
            t["type"] = TEX_CHECKER
            t["color0"], t["color1"] = tex.color0, tex.color1
        else:
            data = np.asarray(tex.data, np.float32)
            if data.ndim == 2:
                data = data[:, :, None]
            if data.shape[2] == 1:
                data = np.repeat(data, 3, axis=2)
            data = np.ascontiguousarray(data[:, :, :3])
            t["type"] = TEX_BITMAP
            t["offset"] = self.n_texels * 3
            t["height"], t["width"] = data.shape[:2]
            t["filter"] = C.TEX_FILTER["nearest" if tex.filter_type == "nearest" else "bilinear"]
            t["wrap"] = WRAP.get(tex.wrap_mode, WRAP["repeat"])
            self.texels.append(data.reshape(-1))
            self.n_texels += data.shape[0] * data.shape[1]
        self.entries.append(t)
        self._ids[id(tex)] = len(self.entries) - 1
        return len(self.entries) - 1

    # what a BSDF's packing uses (mltcl/scene/bsdf_plugin.py)
    NULL = NULL_INDEX
    MAT_NONLINEAR = MAT_NONLINEAR
    MICROFACET = MICROFACET
    MAT_NORMALMAP = C.MAT_FLAGS["normalmap"]

    def material(self, b: Bsdf) -> int:
        """The index of a Material packed for ``b`` after the scene's own (a composite's part)."""
        self.sub_materials.append(None)
        k = len(self.sub_materials) - 1
        self.sub_materials[k] = pack_material(b, self)
        return self.n_main + k

    def spectrum(self, value, default):
        """A reflectance -> (rgb constant, texture index or NULL_INDEX)."""
        return _spectrum(value, default, self)

    def texture(self, tex: Texture) -> int:
        """The index of a texture."""
        return self.add(tex)

    def mean_rgb(self, value, default) -> float:
        """The mean over channels (and texels) of a reflectance."""
        return _mean_rgb(value, default)

    def add_raw(self, data: np.ndarray) -> int:
        """Append RGB texels (no Texture entry); returns the float offset."""
        off = self.n_texels * 3
        data = np.ascontiguousarray(np.asarray(data, np.float32)[:, :, :3])
        self.texels.append(data.reshape(-1))
        self.n_texels += data.shape[0] * data.shape[1]
        return off


def _spectrum(value, default, pool: _TexturePool):
    """-> (rgb constant, texture index or NULL)."""
    if value is None:
        return np.broadcast_to(np.asarray(default, np.float64), (3,)), NULL_INDEX
    if isinstance(value, Texture):
        return np.zeros(3), pool.add(value)
    return np.broadcast_to(np.asarray(value, np.float64), (3,)), NULL_INDEX


def _mean_rgb(value, default) -> float:
    if value is None:
        return float(np.mean(default))
    if isinstance(value, Texture):
        if value.kind == "checkerboard":
            return float(np.mean((np.asarray(value.color0) + np.asarray(value.color1)) / 2))
        return float(np.mean(value.data))
    return float(np.mean(value))


def blank_material(n: int = 1) -> np.ndarray:
    """n Material records with no texture (every tex* NULL_INDEX) and opacity 1."""
    m = L.MATERIAL.zeros(n)
    for t in L.MATERIAL.dtype.names:
        if t.startswith("tex"):
            m[t] = NULL_INDEX
    m["opacity"] = 1.0
    return m


def pack_material(b: Bsdf, pool: _TexturePool) -> np.void:
    """The Material record of ``b``: the plug-in's packing (mltcl/scene/bsdfs/)."""
    m = blank_material()[0]
    plugin = BSDF_PLUGINS.get(b.kind)
    if plugin is None:
        raise SceneError(f"bsdf type {b.kind!r} cannot be compiled", b.loc)
    m["type"] = plugin.code
    m["flags"] = MAT_TWOSIDED if b.twosided else 0
    plugin.pack(b, m, pool)
    for modifier in BSDF_MODIFIERS:
        modifier(b, m, pool)
    return m


# ----------------------------------------------------------------------------- envmap
def _rotation_part(to_world) -> np.ndarray:
    """The rotation in a 4x4 transform: the orthonormal factor of its 3x3 part (its polar
    decomposition), which a light's frame keeps; scale and shear are dropped."""
    u, _, vt = np.linalg.svd(np.asarray(to_world, np.float64)[:3, :3])
    return u @ vt


def _frame_along(d) -> np.ndarray:
    """A world -> local rotation whose local +z is the unit vector d (rows: s, t, d)."""
    d = np.asarray(d, np.float64)
    a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    s = np.cross(a, d)
    s /= np.linalg.norm(s)
    return np.stack([s, np.cross(d, s), d])


def _env_distribution(data: np.ndarray):
    """Sampling distribution of an envmap (kernels/scene/lights.h): piecewise constant over
    the w x (h - 1) cells between texels in Mitsuba's layout (texel (i, j) at
    u = (i + 0.5) / w, v = j / (h - 1)), cell weight = mean corner luminance x sin(theta) at
    the cell centre. Returns marginal cdf (h), conditional cdfs ((h - 1) x (w + 1)) and the
    per-cell density over the uv square ((h - 1) x w)."""
    h, w = data.shape[:2]
    lum = (0.212671 * data[:, :, 0] + 0.715160 * data[:, :, 1] + 0.072169 * data[:, :, 2]).astype(np.float64)
    lum = np.maximum(lum, 0.0)
    lum = lum + np.roll(lum, -1, axis=1)           # columns i and i + 1 (periodic)
    corner = 0.25 * (lum[:-1] + lum[1:])            # rows j and j + 1
    hc = h - 1
    theta = (np.arange(hc) + 0.5) / hc * np.pi
    f = corner * np.sin(theta)[:, None]
    total = f.sum()
    if not total > 0:
        return None
    row = f.sum(1)
    marg = np.concatenate([[0.0], np.cumsum(row)]) / total
    cond = np.zeros((hc, w + 1))
    for_rows = np.cumsum(f, axis=1)
    safe = np.where(row > 0, row, 1.0)
    cond[:, 1:] = for_rows / safe[:, None]
    cond[row <= 0, 1:] = np.arange(1, w + 1) / w
    marg[-1] = 1.0
    cond[:, -1] = 1.0
    pdf_uv = f / (total / (w * hc))
    return np.concatenate([marg, cond.reshape(-1), pdf_uv.reshape(-1)]).astype(np.float32)


# ----------------------------------------------------------------------------- scene
def compile_scene(scene: Scene, hide_emitters: bool | None = None, bvh_width: int = 8,
                  device=None) -> PackedScene:
    """Flatten ``scene`` into kernel arrays. ``bvh_width``: 2 (binary BVH) or one of the
    wide widths in ``layout.BVH_WIDTHS`` (kernels built with -D MLT_BVH_WIDTH to match).
    ``device``: an mltcl Device that builds the BVH of a large scene (mltcl.accel.bvh_device;
    without one, or for a small scene, the numpy builder does)."""
    if bvh_width not in L.BVH_WIDTHS:
        raise ValueError(f"bvh_width must be one of {L.BVH_WIDTHS}, got {bvh_width!r}")
    cam = scene.camera
    pool = _TexturePool()
    pool.n_main = max(len(scene.bsdfs), 1)
    materials = [pack_material(b, pool) for b in scene.bsdfs] or [pack_material(Bsdf("diffuse"), pool)]
    materials += pool.sub_materials

    # ---- triangles
    verts0, verts1, norms, uvs, vidx, info = [], [], [], [], [], []
    tri_first = [0]   # first triangle of each mesh (for emitters)
    v_off = 0
    for m in scene.meshes:
        nv = len(m.vertices)
        verts0.append(np.asarray(m.vertices, np.float32))
        moving = m.vertices_t1 is not None
        verts1.append(m.vertices_t1 if moving else m.vertices)
        norms.append(np.asarray(m.normals, np.float32) if m.normals is not None else np.zeros((nv, 3), np.float32))
        uvs.append(np.asarray(m.uvs, np.float32) if m.uvs is not None else np.zeros((nv, 2), np.float32))
        f = np.asarray(m.faces, np.int64)
        if len(f) and (f.min() < 0 or f.max() >= nv):
            raise SceneError(f"mesh {m.name!r}: face index out of range", m.loc)
        vidx.append((f + v_off).astype(np.uint32))
        ti = L.TRI_INFO.zeros(len(f))
        ti["material"] = m.bsdf
        ti["light"] = NULL_INDEX
        ti["flags"] = ((TRI_HAS_NORMALS if m.normals is not None else 0) | (TRI_HAS_UV if m.uvs is not None else 0)
                       | (PRIM_MOVING if moving else 0))
        info.append(ti)
        tri_first.append(tri_first[-1] + len(f))
        v_off += nv

    def cat(xs, shape, dt):   # one mesh's array as it is (no copy)
        if not xs:
            return np.zeros(shape, dt)
        if len(xs) == 1:
            return xs[0].astype(dt, copy=False)
        out = L.aligned_empty((sum(len(x) for x in xs),) + tuple(shape[1:]), dt)   # uploaded in place
        return np.concatenate(xs, out=out, casting="unsafe")
    pos0 = cat(verts0, (0, 3), np.float32)
    any_moving = any(m.vertices_t1 is not None for m in scene.meshes)
    pos1 = cat([np.asarray(v, np.float32) for v in verts1], (0, 3), np.float32) if any_moving else pos0
    normals = cat(norms, (0, 3), np.float32)
    uv = cat(uvs, (0, 2), np.float32)
    tri_vidx = cat(vidx, (0, 3), np.uint32)
    tri_info = cat(info, (0,), L.TRI_INFO.dtype)
    n_tris = len(tri_vidx)

    # ---- spheres
    spheres = L.SPHERE.zeros(len(scene.spheres))
    for i, s in enumerate(scene.spheres):
        spheres[i]["center"] = s.center
        spheres[i]["center1"] = s.center if s.center_t1 is None else s.center_t1
        spheres[i]["radius"] = s.radius
        spheres[i]["material"] = s.bsdf
        spheres[i]["light"] = NULL_INDEX
        spheres[i]["flags"] = (PRIM_MOVING if s.center_t1 is not None else 0) | (SPHERE_FLIP if s.flip_normals else 0)

    # ---- lights (Mitsuba 3: each emitter picked in proportion to its sampling_weight, the
    # triangles of a mesh by area)
    lights, weights = [], []
    lit = [e for e in scene.emitters if e.kind != "area"] + [scene.emitters[x.emitter] for x in scene.meshes + scene.spheres
                                                              if x.emitter is not None]
    total_weight = sum(e.sampling_weight for e in lit)
    if lit and not total_weight > 0:
        raise SceneError("every emitter has sampling_weight 0: light sampling needs one above 0", lit[0].loc)

    def share(e):   # the emitter's selection probability, as 1 / n when every weight is 1
        return 0.0 if e.sampling_weight == 0 else 1.0 / (total_weight / e.sampling_weight)
    env_light = NULL_INDEX
    for mi, m in enumerate(scene.meshes):
        if m.emitter is None:
            continue
        em = scene.emitters[m.emitter]
        tris = np.arange(tri_first[mi], tri_first[mi + 1])
        p0, p1, p2 = (pos0[tri_vidx[tris, k]].astype(np.float64) for k in range(3))
        areas = 0.5 * np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1)
        total = areas.sum()
        if not total > 0:
            raise SceneError(f"emitting shape {m.name!r} has zero area", m.loc)
        for t, a in zip(tris, areas):
            if a <= 0:
                continue
            ent = L.LIGHT.zeros(1)[0]
            ent["type"], ent["prim"] = LIGHT_TRIANGLE, t
            ent["radiance"], ent["area"] = em.radiance, a
            tri_info[t]["light"] = len(lights)
            lights.append(ent)
            weights.append(0.0 if em.sampling_weight == 0 else a / total / (total_weight / em.sampling_weight))
    for si, s in enumerate(scene.spheres):
        if s.emitter is None:
            continue
        ent = L.LIGHT.zeros(1)[0]
        ent["type"], ent["prim"] = LIGHT_SPHERE, n_tris + si
        ent["radiance"] = scene.emitters[s.emitter].radiance
        ent["area"] = 4.0 * math.pi * s.radius ** 2
        spheres[si]["light"] = len(lights)
        lights.append(ent)
        weights.append(share(scene.emitters[s.emitter]))
    n_infinite = 0
    env_data_arr = None
    for e in scene.emitters:
        if e.kind == "area":
            continue
        ent = L.LIGHT.zeros(1)[0]
        ent["to_local"] = np.eye(3).reshape(-1)
        if e.kind == "point":
            ent["type"] = LIGHT_POINT
            ent["pos"], ent["radiance"] = e.position, e.intensity
        elif e.kind == "spot":
            ent["type"] = LIGHT_SPOT
            ent["pos"], ent["radiance"] = e.position, e.intensity
            ent["to_local"] = _rotation_part(e.to_world).T.reshape(-1)
            cutoff, beam = math.radians(e.cutoff_angle), math.radians(e.beam_width)
            ent["cutoff"] = cutoff
            ent["scale"] = 1.0 / (cutoff - beam) if cutoff > beam else np.inf
        elif e.kind == "directional":
            ent["type"], ent["radiance"] = LIGHT_DIRECTIONAL, e.irradiance
            ent["to_local"] = _frame_along(e.direction).reshape(-1)
        elif e.kind in ("constant", "envmap"):
            n_infinite += 1
            if n_infinite > 1:
                raise SceneError("only one infinite emitter (constant or envmap) per scene is supported", e.loc)
            if e.kind == "constant":
                ent["type"], ent["radiance"] = LIGHT_CONSTANT, e.radiance
            else:
                data = np.asarray(e.data, np.float32)
                if data.ndim == 2:
                    data = np.repeat(data[:, :, None], 3, axis=2)
                data = data[:, :, :3]
                if data.shape[0] == 1:   # texel rows sit on the poles: need two
                    data = np.concatenate([data, data], axis=0)
                dist = _env_distribution(data)
                if dist is None:
                    raise SceneError("envmap is black everywhere", e.loc)
                ent["type"] = LIGHT_ENVMAP
                ent["env_h"], ent["env_w"] = data.shape[:2]
                ent["env_tex"] = pool.add_raw(data)
                ent["env_cdf"] = 0   # one envmap per scene: its data starts env_data
                ent["scale"] = e.scale
                env_data_arr = dist
                ent["to_local"] = _rotation_part(e.to_world).T.reshape(-1)
            env_light = len(lights)
        else:
            raise SceneError(f"emitter type {e.kind!r} cannot be compiled", e.loc)
        lights.append(ent)
        weights.append(share(e))
    n_lights = len(lights)
    w = np.asarray(weights, np.float64)
    light_cdf = np.concatenate([[0.0], np.cumsum(w) / w.sum()]) if n_lights else np.zeros(1)
    if n_lights:
        light_cdf[-1] = 1.0
    light_arr = np.array(lights, dtype=L.LIGHT.dtype) if lights else L.LIGHT.zeros(0)
    env_data = env_data_arr if env_data_arr is not None else np.zeros(1, np.float32)

    # ---- BVH over triangles then spheres (bounds cover both shutter times)
    if n_tris:   # float32 corners: their bounds are exact
        # np.take(axis=0) copies whole rows (2-4x faster than fancy indexing of rows)
        corners = [np.take(pos0, tri_vidx[:, k], axis=0) for k in range(3)]
        if (tri_info["flags"] & PRIM_MOVING).any():
            corners += [np.take(pos1, tri_vidx[:, k], axis=0) for k in range(3)]
        tb_min, tb_max = np.minimum(corners[0], corners[1]), np.maximum(corners[0], corners[1])
        for c in corners[2:]:
            np.minimum(tb_min, c, out=tb_min)
            np.maximum(tb_max, c, out=tb_max)
    else:
        tb_min = tb_max = np.zeros((0, 3))
    if len(spheres):
        c0 = spheres["center"].astype(np.float64)
        c1 = spheres["center1"].astype(np.float64)
        r = spheres["radius"].astype(np.float64)[:, None]
        sb_min, sb_max = np.minimum(c0, c1) - r, np.maximum(c0, c1) + r
    else:
        sb_min = sb_max = np.zeros((0, 3), np.float32)
    if len(sb_min):
        tb_min, tb_max = np.concatenate([tb_min, sb_min]), np.concatenate([tb_max, sb_max])
    bvh = build_bvh_auto(tb_min, tb_max, device)
    if bvh.depth > BVH_MAX_DEPTH:
        raise SceneError(f"BVH depth {bvh.depth} exceeds the traversal stack ({BVH_MAX_DEPTH})", None)

    # ---- triangles in BVH leaf order, positions unindexed (9 floats each): a leaf's
    # triangles are contiguous in memory and traversal needs no index indirection
    prim_index = bvh.prim_index.astype(np.int64)
    tri_order = prim_index[prim_index < n_tris]
    new_of_old = np.empty(n_tris, np.int64)
    new_of_old[tri_order] = np.arange(n_tris)
    prim_index = np.where(prim_index < n_tris, new_of_old[np.minimum(prim_index, max(n_tris - 1, 0))],
                          prim_index) if n_tris else prim_index
    # the uploaded arrays in memory a CPU device reads in place (layout.aligned_empty);
    # mode="clip" (the indices are in range) writes into out directly, "raise" buffers it
    tri_vidx = np.take(tri_vidx, tri_order, axis=0, out=L.aligned_empty(tri_vidx.shape, tri_vidx.dtype), mode="clip")
    tri_info = np.take(tri_info, tri_order, axis=0, out=L.aligned_empty(tri_info.shape, tri_info.dtype), mode="clip")
    if len(light_arr):
        is_tri = light_arr["type"] == LIGHT_TRIANGLE
        light_arr["prim"][is_tri] = new_of_old[light_arr["prim"][is_tri]]
    moving = bool((tri_info["flags"] & PRIM_MOVING).any()) if n_tris else False
    tri_pos0 = (np.take(pos0, tri_vidx, axis=0, out=L.aligned_empty(tri_vidx.shape + (3,), pos0.dtype),
                        mode="clip").reshape(-1)
                if n_tris else np.zeros(9, np.float32))
    tri_pos1 = (np.take(pos1, tri_vidx, axis=0, out=L.aligned_empty(tri_vidx.shape + (3,), pos1.dtype),
                        mode="clip").reshape(-1)
                if moving else np.zeros(9, np.float32))
    has_motion = moving or bool(len(spheres) and (spheres["flags"] & PRIM_MOVING).any())

    stats = {"bvh_width": bvh_width, "bvh_depth": bvh.depth}
    blocks = blocks1 = L.TRI_BLOCK_S.zeros(1)
    bvh_stack = BVH_STACK_DEFAULT
    if bvh_width == 2:
        nodes = L.BVH_NODE.zeros(len(bvh.count))
        nodes["bmin"], nodes["bmax"] = bvh.bmin, bvh.bmax
        nodes["left_first"], nodes["count"] = bvh.left_first, bvh.count
        stats["bvh_nodes"] = len(nodes)
    else:
        wide = collapse_bvh(bvh, bvh_width)
        slot_block, slot_lane, n_blocks = leaf_blocks(bvh, wide, L.TRI_BLOCK)
        node_t = L.BVH_NODE4 if bvh_width == 4 else L.BVH_NODE8
        nodes = node_t.zeros(wide.n_nodes)
        nodes["bounds"] = wide.bounds.reshape(wide.n_nodes, -1)
        nodes["child"] = wide.child
        blocks, blocks1 = _pack_blocks(prim_index, slot_block, slot_lane, max(n_blocks, 1), n_tris,
                                       tri_pos0, tri_pos1 if moving else None, tri_info)
        prim_index = np.zeros(1, np.int64)
        if wide.stack_need > BVH_STACK_DEFAULT:
            bvh_stack = 1 << int(math.ceil(math.log2(wide.stack_need)))
        stats.update({"bvh_nodes": wide.n_nodes, "bvh_wide_depth": wide.depth, "bvh_blocks": n_blocks,
                      "bvh_stack_need": wide.stack_need})

    textures = np.array(pool.entries, dtype=L.TEXTURE.dtype) if pool.entries else L.TEXTURE.zeros(0)
    texels = np.concatenate(pool.texels).astype(np.float32) if pool.texels else np.zeros(4, np.float32)
    hide = scene.defaults.hide_emitters if hide_emitters is None else hide_emitters
    return PackedScene(
        camera=pack_camera(cam, hide), pos0=tri_pos0.astype(np.float32, copy=False),
        pos1=tri_pos1.astype(np.float32, copy=False),
        normals=normals.reshape(-1), uvs=uv.reshape(-1), tri_vidx=tri_vidx.reshape(-1),
        tri_info=tri_info, spheres=spheres, nodes=nodes, prim_index=prim_index.astype(np.uint32),
        blocks=blocks, blocks1=blocks1,
        materials=np.array(materials, dtype=L.MATERIAL.dtype), textures=textures, texels=texels,
        lights=light_arr, light_cdf=light_cdf.astype(np.float32), env_data=env_data,
        n_tris=n_tris, n_spheres=len(spheres), n_lights=n_lights, env_light=env_light,
        width=cam.width, height=cam.height, bvh_depth=bvh.depth, has_motion=has_motion,
        bvh_width=bvh_width, bvh_stack=bvh_stack, stats=stats)


def _pack_blocks(prim_index, slot_block, slot_lane, n_blocks, n_tris, tri_pos0, tri_pos1, tri_info):
    """TriBlock arrays (shutter open, shutter close) for the wide BVH leaves: slot j of
    prim_index goes to lane slot_lane[j] of block slot_block[j]. Edges are computed in
    float32, exactly as the kernel's binary path computes them from pos0."""
    B = L.TRI_BLOCK
    blocks = L.TRI_BLOCK_S.zeros(n_blocks)
    blocks1 = L.TRI_BLOCK_S.zeros(n_blocks if tri_pos1 is not None else 1)
    is_tri = prim_index < n_tris
    lane = slot_block * B + slot_lane          # (block, lane) as one flat index
    tf, tp, sf, sp = lane[is_tri], prim_index[is_tri], lane[~is_tri], prim_index[~is_tri]
    src = np.full(n_blocks * B, -1, np.int64)   # (block, lane) slot -> its triangle, -1: none
    src[tf] = tp
    empty = src < 0
    for dst, pos in ((blocks, tri_pos0), (blocks1, tri_pos1)):
        if pos is None or not len(tp):
            continue
        # every slot's row gathered (np.take: a row copy loop), empty lanes zeroed, then
        # each block transposed to v's layout (row 3k + a, lane l): contiguous passes
        lanes = np.take(pos.reshape(-1, 9), src, axis=0, mode="clip")
        lanes[empty] = 0.0
        # written through a (block, row, lane) view of v: no transposed copy of every lane
        v = dst["v"].reshape(n_blocks, 9, B)
        v[...] = lanes.reshape(n_blocks, B, 9).transpose(0, 2, 1)
    prim = np.full(n_blocks * B, NULL_INDEX, np.uint32)
    prim[tf] = tp
    prim[sf] = sp
    blocks["prim"] = prim.reshape(n_blocks, B)
    # lanes are distinct bits of their block's flags: a sum per block is their OR
    bits = np.concatenate([np.left_shift(1, slot_lane[~is_tri]), np.left_shift(1, slot_lane[is_tri] + B + 1)])
    flags = np.bincount(np.concatenate([slot_block[~is_tri], slot_block[is_tri]]), weights=bits,
                        minlength=n_blocks).astype(np.uint32)
    if tri_pos1 is not None and len(tp):
        mv = (tri_info["flags"][tp] & PRIM_MOVING) != 0
        flags[slot_block[is_tri][mv]] |= np.uint32(1 << B)
        blocks1["prim"] = blocks["prim"]
    blocks["flags"] = flags
    return blocks, blocks1
