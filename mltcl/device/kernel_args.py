"""Kernel parameter lists, declared once and bound by name.

Each :class:`Kernel` lists its parameters (:class:`Arg`, or a :class:`Params` group such as
the scene buffers). From that one list come

* the C parameter list: ``#define MLT_KARGS_<kernel> ...`` in the generated
  ``kernels/common/kernel_args.h``; the kernel is written
  ``__kernel MLT_KERNEL_HINT void name(MLT_KARGS_name)`` (MLT_KERNEL_HINT:
  kernels/common/portable.h) and its body reads the parameters by their declared names;
* the host call: ``Kernel.bind(name=value, ...)`` returns the values in declaration order,
  converted to the declared scalar types; a missing or unknown name is an error.

A group's members become a struct too when it asks for one: the scene buffers are the
``SceneData`` struct (``kernels/geometry/scene_params.h``, generated), filled by
``MLT_SCENE_INIT(sc)`` from the kernel parameters.

The Metropolis engine's kernels start with ``MLT_TARGET_PARAMS``, the parameters of the
target compiled into the program (an entry file defines it as one of the declared target
groups, e.g. ``#define MLT_TARGET_PARAMS MLT_PSSMLT_TARGET_PARAMS``); the host binds them
with ``target=TARGET.bind(...)``. :data:`PROGRAMS` says which kernels each entry file
defines with which target; tests/unit/test_kernel_args.py compiles every one with
``-cl-kernel-arg-info`` and compares the device's parameter names and types with this file,
and fails on a ``__kernel`` in kernels/integrators/ or kernels/tests/ that is not declared
here or not written with its macro.

    python -m mltcl.device.generate     # rewrite every generated kernel header
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Mapping, Optional, Tuple, Union

import numpy as np

from mltcl.errors import ParameterError

_SCALARS = {"uint": np.uint32, "int": np.int32, "float": np.float32}
# OpenCL float4 (16 bytes, 16-aligned) by value, as pyopencl.cltypes.float4 lays it out
FLOAT4 = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("w", "<f4")], align=True)


@dataclass(frozen=True)
class Arg:
    """One kernel parameter: a scalar (``ctype`` uint/int/float) or a ``__global`` buffer of
    ``ctype`` elements (``buffer=True``; ``const`` for read-only)."""
    name: str
    ctype: str
    buffer: bool = False
    const: bool = False
    doc: str = ""
    host: str = ""           # host-side attribute name where it differs (PackedScene.camera -> cam)

    def c_type(self) -> str:
        if self.buffer:
            return f"__global {'const ' if self.const else ''}{self.ctype}*"
        return self.ctype

    def value(self, v: Any, where: str) -> Any:
        if self.buffer:
            if v is None or isinstance(v, (int, float, np.generic)):
                raise ParameterError(f"{where}: argument {self.name!r} must be a device buffer, got {v!r}")
            return v
        if self.ctype == "float4":
            a = np.asarray(v, np.float32).reshape(-1)
            if a.shape != (4,) or not np.all(np.isfinite(a)):
                raise ParameterError(f"{where}: argument {self.name!r} must be 4 finite floats, got {v!r}")
            return np.array(tuple(a), dtype=FLOAT4)[()]
        t = _SCALARS[self.ctype]
        if isinstance(v, np.generic) and v.dtype == np.dtype(t):
            return v
        if self.ctype == "uint" and not (isinstance(v, (int, np.integer)) and 0 <= int(v) < 1 << 32):
            raise ParameterError(f"{where}: argument {self.name!r} must be a uint, got {v!r}")
        return t(v)


def scalar(name: str, ctype: str = "uint", doc: str = "") -> Arg:
    return Arg(name, ctype, doc=doc)


def inbuf(name: str, ctype: str = "float", doc: str = "", host: str = "") -> Arg:
    return Arg(name, ctype, buffer=True, const=True, doc=doc, host=host)


def outbuf(name: str, ctype: str = "float", doc: str = "") -> Arg:
    return Arg(name, ctype, buffer=True, doc=doc)


class _ParamList:
    """An ordered parameter list: Args, nested Params groups (their own macro) and Slots."""
    items: Tuple["Item", ...]
    c_prefix: str = ""

    def c_params(self) -> str:
        return ", ".join(it.macro if isinstance(it, (Params, Slot)) else f"{it.c_type()} {self.c_prefix}{it.name}"
                         for it in self.items)

    def flat(self, slots: Optional[Mapping[str, "Params"]] = None) -> List[Tuple[str, Arg]]:
        """(C name, Arg) of every parameter, nested groups expanded, each Slot filled from
        ``slots`` (a KeyError names a Slot it does not fill)."""
        out: List[Tuple[str, Arg]] = []
        for it in self.items:
            if isinstance(it, (Params, Slot)):
                out += ((slots or {})[it.name] if isinstance(it, Slot) else it).flat(slots)
            else:
                out.append((self.c_prefix + it.name, it))
        return out

    def c_flat(self, slots: Optional[Mapping[str, "Params"]] = None) -> List[Tuple[str, str]]:
        """(C name, C type) of every parameter (flat)."""
        return [(name, a.c_type()) for name, a in self.flat(slots)]

    def c_names(self, slots: Optional[Mapping[str, "Params"]] = None) -> List[str]:
        return [n for n, _ in self.c_flat(slots)]

    def c_types(self, slots: Optional[Mapping[str, "Params"]] = None) -> List[str]:
        return [t for _, t in self.c_flat(slots)]

    @property
    def args(self) -> Tuple[Arg, ...]:
        """The plain Args of this list (not those of nested groups)."""
        return tuple(it for it in self.items if isinstance(it, Arg))

    def _values(self, values: Mapping[str, Any], where: str) -> List[Any]:
        names = [it.name for it in self.items]
        missing = [n for n in names if n not in values]
        unknown = sorted(set(values) - set(names))
        if missing or unknown:
            msg = (["missing " + ", ".join(missing)] if missing else []) + \
                  (["unknown " + ", ".join(unknown)] if unknown else [])
            raise ParameterError(f"{where}: arguments do not match the declaration ({'; '.join(msg)}); "
                                 f"declared: {', '.join(names)}")
        out: List[Any] = []
        for it in self.items:
            v = values[it.name]
            if isinstance(it, Slot):
                if not isinstance(v, Bound):
                    raise ParameterError(f"{where}: {it.name!r} must be a bound group (GROUP.bind(...))")
                out += v.values
            elif isinstance(it, Params):
                out += v.values if isinstance(v, Bound) and v.group is it else it.bind(v).values
            else:
                out.append(it.value(v, where))
        return out


@dataclass(frozen=True)
class Params(_ParamList):
    """A named group of parameters with its own C macro (``macro``). ``c_prefix`` is put
    before each member's C parameter name (so struct fields and parameters can share names);
    ``struct`` names the C struct generated from the members, filled by ``init_macro``."""
    name: str = ""
    macro: str = ""
    items: Tuple["Item", ...] = ()
    c_prefix: str = ""
    struct: str = ""
    init_macro: str = ""
    doc: str = ""

    def bind(self, values: Optional[Mapping[str, Any]] = None, **kw: Any) -> "Bound":
        return Bound(self, self._values({**(values or {}), **kw}, f"parameters {self.name}"))


@dataclass(frozen=True)
class Slot:
    """Parameters supplied by the program (``macro`` defined by the entry file), bound on the
    host as a :class:`Bound` group under ``name``."""
    name: str
    macro: str


@dataclass
class Bound:
    """Values of a group, in order, ready to splice into a launch."""
    group: Params
    values: List[Any] = field(default_factory=list)


Item = Union[Arg, Params, Slot]


@dataclass(frozen=True)
class Kernel(_ParamList):
    """A ``__kernel``'s declared parameter list: ``__kernel MLT_KERNEL_HINT void name(MLT_KARGS_name)``."""
    name: str = ""
    items: Tuple[Item, ...] = ()
    doc: str = ""

    @property
    def macro(self) -> str:
        return f"MLT_KARGS_{self.name}"

    def bind(self, **values: Any) -> List[Any]:
        """Launch arguments in declaration order. A Params item takes a mapping (or its
        Bound) under its name, a Slot the Bound of the program's target group."""
        return self._values(values, f"kernel {self.name}")


# ============================================================================ declarations
SCENE = Params("scene", "MLT_SCENE_PARAMS", items=(
    inbuf("pos0", doc="9 * n_tris: each triangle's 3 vertices at shutter open"),
    inbuf("pos1", doc="9 * n_tris at shutter close (read for moving tris only)"),
    inbuf("normals", doc="3 * n_vertices (zeros where a mesh has none)"),
    inbuf("uvs", doc="2 * n_vertices"),
    inbuf("tri_vidx", "uint", doc="3 * n_tris"),
    inbuf("tri_info", "TriInfo", doc="n_tris"),
    inbuf("spheres", "Sphere", doc="n_spheres"),
    inbuf("nodes", "MltBvhNode", doc="BvhNode, BvhNode4 or BvhNode8 for -D MLT_BVH_WIDTH 2, 4, 8"),
    inbuf("prim_index", "uint", doc="binary tree: primitive p < n_tris: triangle p, else sphere p - n_tris"),
    inbuf("blocks", "TriBlock", doc="wide tree: leaf blocks at shutter open"),
    inbuf("blocks1", "TriBlock", doc="wide tree: the same at shutter close (moving blocks only)"),
    inbuf("materials", "Material"),
    inbuf("textures", "Texture"),
    inbuf("texels"),
    inbuf("lights", "Light"),
    inbuf("light_cdf", doc="n_lights + 1"),
    inbuf("env_data", doc="envmap CDFs and pdfs, see scene/lights.h"),
    inbuf("cam", "Camera", host="camera"),
    scalar("n_tris"), scalar("n_spheres"), scalar("n_lights"), scalar("env_light"),
), c_prefix="s_", struct="SceneData", init_macro="MLT_SCENE_INIT",
    doc="the packed scene (mltcl/compile.py PackedScene.upload)")

# ---- path tracing (mltcl/integrators/path.py <-> kernels/integrators/path.cl)
# a launch renders pixels [pixel_base, pixel_base + pixel_count) (work-item i: pixel_base + i;
# its outputs at i): films too large for one launch's buffers are split into pixel ranges
_PIXELS = (scalar("pixel_base", doc="first pixel of the launch"), scalar("pixel_count", doc="pixels in the launch"))
_PATH_COMMON = (SCENE, scalar("seed"), scalar("sample_base"), scalar("spp"), *_PIXELS, scalar("max_depth"),
                scalar("rr_depth"))
_PATH_SUMS = (outbuf("out_sum", doc="4 per pixel: r, g, b, n"), outbuf("n_nonfinite", "uint"))
_PATH_RECORDS = (outbuf("out_rec", doc="a splat record per sample"), outbuf("n_nonfinite", "uint"))
PATH_TRACE_PIXELS = Kernel(name="path_trace_pixels", items=_PATH_COMMON + _PATH_SUMS)
PATH_TRACE_RECORDS = Kernel(name="path_trace_records", items=_PATH_COMMON + _PATH_RECORDS)

# ---- mlt's side pass (mltcl/integrators/mlt.py <-> kernels/integrators/mlt_side.cl): the path
# tracer's kernels with its weight hook's one parameter
_MLT_SIDE = (scalar("short_edge", "float", doc="d0 of path_space_split.h path_short_edge_h (0: h = 1)"),)
MLT_SIDE_PIXELS = Kernel(name="mlt_side_pixels", items=_PATH_COMMON + _MLT_SIDE + _PATH_SUMS)
MLT_SIDE_RECORDS = Kernel(name="mlt_side_records", items=_PATH_COMMON + _MLT_SIDE + _PATH_RECORDS)

# ---- bidirectional path tracing (mltcl/integrators/bdpt.py <-> kernels/integrators/bdpt.cl)
_BDPT_COMMON = (
    SCENE, scalar("world", "float4", doc="centre and radius of a sphere around the scene"),
    scalar("seed"), scalar("sample_base"), scalar("spp"), *_PIXELS, scalar("max_depth"), scalar("rr_depth"),
    outbuf("out_cam", doc="a splat record per sample: its camera-side strategies"),
    outbuf("out_splat", doc="BDPT_LIGHT_CAP splat records per sample: light tracing (t = 1)"),
    outbuf("n_nonfinite", "uint"))
BDPT_TRACE = Kernel(name="bdpt_trace", items=_BDPT_COMMON)
BDPT_TRACE_STRATEGIES = Kernel(name="bdpt_trace_strategies", items=_BDPT_COMMON + (
    outbuf("out_strat", doc="per camera-side strategy: weighted then unweighted rgb sums per pixel"),
    outbuf("out_splat_uw", doc="the light-tracing records unweighted")))
_LENGTHS = (outbuf("out_len", doc="MLT_BDPT_MAX_DEPTH per sample: its luminance per path length"),
            scalar("use_importance", doc="1: weight each contribution by importance at its pixel"),
            inbuf("importance", doc="per pixel: the factor g of a target g(pixel) Y(f) "
                                    "(mltcl/integrators/importance.py)"))
BDPT_TRACE_LENGTHS = Kernel(name="bdpt_trace_lengths", items=_BDPT_COMMON + _LENGTHS)
# mlt's chains' share of them (kernels/integrators/mlt_side.cl: the E S+ L paths left out)
MLT_CHAIN_LENGTHS = Kernel(name="mlt_chain_lengths", items=_BDPT_COMMON + _LENGTHS + (
    scalar("short_edge", "float", doc="> 0: each contribution times h (path_space_split.h path_short_edge_h), as mlt's chains"),))

# ---- first-hit AOVs (mltcl/aov.py <-> kernels/integrators/aov.cl)
AOV_FIRST_HIT = Kernel(name="aov_first_hit", items=(
    SCENE, scalar("seed"), scalar("spp"),
    outbuf("out", doc="MLT_AOV_NFLOATS per pixel: albedo rgb, shading normal xyz, depth (means over spp)")))

# ---- Metropolis engine, primary-sample plug-in (mltcl/integrators/primary_sample.py <->
# kernels/mlt/engine.h, kernels/mlt/primary_sample.h)
TARGET = Slot("target", "MLT_TARGET_PARAMS")
PRIMARY_SAMPLE_BOOTSTRAP = Kernel(name="primary_sample_bootstrap", items=(
    TARGET, scalar("key"), scalar("index_base"), scalar("n"), outbuf("out_I"),
    outbuf("out_tag", "uint", doc="MLT_TARGET_TAG of each sample"),
    outbuf("out_film", doc="film position (pixels) of each sample, 2 floats"),
    outbuf("out_L", doc="value (sanitised RGB) of each sample, 3 floats")))
PRIMARY_SAMPLE_INIT = Kernel(name="primary_sample_init", items=(
    TARGET, scalar("key"), scalar("n_chains"), scalar("n_dims"), scalar("aos"),
    inbuf("boot_index", "uint"), outbuf("u_cur"), outbuf("chain_I"), outbuf("chain_L"), outbuf("chain_film"),
    outbuf("chain_tag", "uint")))
PRIMARY_SAMPLE_RUN = Kernel(name="primary_sample_run", items=(
    TARGET, scalar("key"), scalar("n_chains"), scalar("chain_offset"), scalar("n_dims"), scalar("aos"),
    outbuf("u_cur"), outbuf("chain_I"), outbuf("chain_L"), outbuf("chain_film"), inbuf("chain_tag", "uint"),
    inbuf("chain_norm", doc="per chain (b, scale): mass = scale w L / (I / b + p_mis)"), inbuf("steps"),
    scalar("iter_base"), scalar("n_iter"), scalar("p_large", "float"),
    scalar("use_mis"), outbuf("rec"), outbuf("counters", "uint"), outbuf("large_I")))
ENGINE_KERNELS = (PRIMARY_SAMPLE_BOOTSTRAP, PRIMARY_SAMPLE_INIT, PRIMARY_SAMPLE_RUN)

# targets of the engine
PSSMLT_TARGET = Params("target", "MLT_PSSMLT_TARGET_PARAMS",
                       items=(SCENE, scalar("max_depth"), scalar("rr_depth")),
                       doc="PSSMLT over the path tracer (integrators/pssmlt.cl)")
MMLT_TARGET = Params("target", "MLT_MMLT_TARGET_PARAMS",
                     items=(SCENE, scalar("world", "float4", doc="centre and radius of a sphere around the scene"),
                            scalar("depth_lo", doc="shortest path length (segments) of the chains"),
                            scalar("n_depths", doc="path lengths depth_lo .. depth_lo + n_depths - 1")),
                     doc="multiplexed MLT over BDPT (integrators/mmlt.cl)")
# path-space MLT's: MMLT's (its bootstrap) and its chains' short-edge weight
PATH_SPACE_TARGET = Params("target", "MLT_PATH_SPACE_TARGET_PARAMS", items=MMLT_TARGET.items + (
    scalar("short_edge", "float", doc="d0 of the chains' weight h of a path with a short edge "
                                      "(path_space_split.h path_short_edge_h; 0: h = 1)"),),
                     doc="path-space MLT (integrators/path_space.cl), its bootstrap MMLT's")
# path-space MLT (mltcl/integrators/mlt.py <-> kernels/integrators/path_space.cl, the engine's
# path-space plug-in); its bootstrap is MMLT's (integrators/mmlt.h)
_PATH_SPACE_STATE = (scalar("n_chains"), scalar("aos"),
                     outbuf("verts", "uint", doc="PATH_SPACE_MAX_V path vertices (PathVertexStore) per chain"),
                     outbuf("chain_n", "uint", doc="vertices of each chain's path"), outbuf("chain_time"),
                     outbuf("chain_log_I", doc="log luminance of f"), outbuf("chain_film", doc="2 per chain"))
_PATH_SPACE_IMPORTANCE = inbuf("importance", doc="per pixel: the factor g of the chains' target g Y(f) "
                                          "(mltcl/integrators/importance.py)")
PATH_SPACE_CHECK = Kernel(name="path_space_check", items=(
    PATH_SPACE_TARGET, scalar("key"), scalar("index_base"), scalar("n"), _PATH_SPACE_IMPORTANCE,
    outbuf("out", doc="PATH_SPACE_CHECK_FLOATS per bootstrap sample (record PATH_SPACE_CHECK_*)")))
PATH_SPACE_INIT = Kernel(name="path_space_init", items=(PATH_SPACE_TARGET, scalar("key"), inbuf("boot_index", "uint"))
                   + _PATH_SPACE_STATE + (_PATH_SPACE_IMPORTANCE,))
PATH_SPACE_RUN = Kernel(name="path_space_run", items=(
    PATH_SPACE_TARGET, scalar("key"), scalar("chain_offset")) + _PATH_SPACE_STATE + (_PATH_SPACE_IMPORTANCE,) + (
    scalar("max_vertices", doc="longest path (vertices) a mutation may make"),
    inbuf("chain_norm", doc="per chain (b, scale): mass = b w f / I(f)"),
    scalar("iter_base"), scalar("n_iter"),
    inbuf("kind_p", doc="PATH_SPACE_NKIND: probability of each kind PATH_SPACE_KIND_* (kind 0, bidirectional, the rest)"),
    scalar("lens_r1", "float", doc="film perturbation radii (pixels)"), scalar("lens_r2", "float"),
    scalar("caustic_t1", "float", doc="caustic perturbation angles (radians)"), scalar("caustic_t2", "float"),
    outbuf("rec"), outbuf("counters", "uint", doc="MLT_NCOUNT per chain (kind x MLT_COUNT_*)"),
    outbuf("len_weight", doc="PATH_SPACE_MAX_V + 1 per chain: the recorded weight of the states with n vertices")))
MMLT_LAYOUT = Kernel(name="mmlt_layout", items=(outbuf("out", "uint", doc="dims, film_x, strategy"),))
MMLT_READS_OF = Kernel(name="mmlt_reads_of", items=(
    scalar("k"), scalar("s"), outbuf("out", "uint", doc="n, then n ranges [a, b) of the coordinates strategy s reads")))
MMLT_POOL = Kernel(name="mmlt_pool", items=(
    MMLT_TARGET, scalar("key"), scalar("index_base"), scalar("n"),
    outbuf("out_f", doc="MLT_BDPT_MAX_DEPTH + 1 per point: f_k of each strategy s of its length"),
    scalar("records", doc="nonzero: write each strategy's splat record into out_rec"),
    outbuf("out_rec", doc="MLT_BDPT_MAX_DEPTH + 1 splat records per point (records != 0)")))
MMLT_INIT_CHAINS = Kernel(name="mmlt_init_chains", items=(
    MMLT_TARGET, scalar("key"), scalar("n_chains"), scalar("n_dims"), scalar("aos"),
    inbuf("candidate", "uint", doc="per chain (MLT_BDPT_MAX_DEPTH + 1) * point + strategy"), outbuf("u_cur"),
    outbuf("chain_I"), outbuf("chain_L"), outbuf("chain_film"), outbuf("chain_tag", "uint")))
MMLT_KERNELS = (MMLT_LAYOUT, MMLT_READS_OF, MMLT_POOL, MMLT_INIT_CHAINS)
TOY_TARGET = Params("target", "MLT_TOY_TARGET_PARAMS", items=(scalar("toy_w"), scalar("toy_h")),
                    doc="toy integrands (integrators/toy.cl)")

# ---- toy quadratures (mltcl/toy.py <-> kernels/integrators/toy.cl)
TOY1D_QUADRATURE = Kernel(name="toy1d_quadrature", items=(scalar("bins"), scalar("n_sub"), outbuf("out")))
TOY_QUADRATURE = Kernel(name="toy_quadrature", items=(scalar("w"), scalar("h"), scalar("n_sub"), scalar("n_t"),
                                                      outbuf("out")))

# ---- test wrappers around single device functions (kernels/tests/*.cl <-> tests/)
BVH_TEST_INTERSECT = Kernel(name="bvh_test_intersect", items=(
    SCENE, inbuf("rays", doc="ox oy oz dx dy dz tmax time"), scalar("n"), scalar("any_hit"),
    outbuf("out_t"), outbuf("out_prim", "uint")))
# the same queries 16 rays per work-item (kernels/tests/bvh_packet_test.cl, geometry/bvh_packet.h)
BVH_TEST_PACKET = Kernel(name="bvh_test_packet", items=BVH_TEST_INTERSECT.items)
# the wavefront path tracer (kernels/integrators/path_wavefront.cl <-> mltcl/integrators/path_wavefront.py)
# and its probe (kernels/tests/wavefront_probe.cl <-> bench/bench_wavefront.py): path queues in
# global memory, their layouts passed by -D WF_*
#: (field, words) of each buffer, in order: the path state, the shadow record, the hit
WF_LAYOUTS = {
    "S": (("O", 3), ("D", 3), ("TMIN", 1), ("TMAX", 1), ("TIME", 1), ("BETA", 3), ("L", 3), ("ETA", 1),
          ("PREV_PDF", 1), ("PREV_DELTA", 1), ("PREV_P", 3), ("PIXEL", 1), ("SAMPLE", 1)),
    "SH": (("O", 3), ("D", 3), ("TMAX", 1), ("TIME", 1), ("A", 3), ("C", 1), ("VALID", 1)),
    "H": (("T", 1), ("PRIM", 1), ("B1", 1), ("B2", 1)),
}
WF_WORDS_NAMES = {"S": "WF_STATE_WORDS", "SH": "WF_SHADOW_WORDS", "H": "WF_HIT_WORDS"}


def wf_offsets(kind: str) -> dict:
    """Field -> first word of the WF_LAYOUTS[kind] record, and "WORDS" -> its length."""
    out, w = {}, 0
    for name, k in WF_LAYOUTS[kind]:
        out[name] = w
        w += k
    out["WORDS"] = w
    return out


#: -D values of the layouts: WF_<kind>_<field> (first word), WF_<...>_WORDS, and the SoA order
WF_LAYOUT_DEFINES = tuple(
    [(f"WF_{kind}_{f}", w) for kind in WF_LAYOUTS for f, w in wf_offsets(kind).items() if f != "WORDS"]
    + [(WF_WORDS_NAMES[kind], wf_offsets(kind)["WORDS"]) for kind in WF_LAYOUTS] + [("WF_AOS", 0), ("WF_BLOCK", 64)]
    + [("WF_PACKET", 16)])       # rays per pwf_trace / pwf_shadow work-item: geometry/bvh_packet.h's float16 lanes
WF_PROBE_DEFINES = WF_LAYOUT_DEFINES + (
    ("WF_ITEMS", 1), ("WF_HINT", 0), ("WF_DIFFUSE", 0), ("WF_SCALAR", 0), ("WF_CDF_STEPS", 1),
    ("WF_SPHERES", 0), ("WF_CONDUCTOR", 0), ("WF_DIELECTRIC", 0), ("WF_TRAFFIC_WORDS", 24))
WF_CAMERA = Kernel(name="wf_camera", items=(
    SCENE, scalar("seed"), scalar("sample_base"), scalar("n", doc="paths"), outbuf("state", doc="path states")))
WF_INTERSECT = Kernel(name="wf_intersect", items=(
    SCENE, inbuf("rays", doc="path states (shadow 0) or shadow records (shadow 1)"), scalar("n"),
    scalar("shadow"), scalar("any_hit"), outbuf("hits", doc="t, prim, b1, b2 per path")))
WF_SHADE = Kernel(name="wf_shade", items=(
    SCENE, outbuf("state", doc="path states, updated in place"), inbuf("hits"), scalar("n"), scalar("depth"),
    scalar("seed"), scalar("max_depth"), scalar("rr_depth"),
    outbuf("shadow", doc="shadow ray and pending contribution per path"), outbuf("alive", "uint")))
WF_CONNECT = Kernel(name="wf_connect", items=(
    outbuf("state"), inbuf("shadow"), inbuf("hits", doc="the shadow rays' any-hit queries"), scalar("n")))
WF_TRAFFIC = Kernel(name="wf_traffic", items=(inbuf("src"), scalar("n"), outbuf("dst")))
WF_KERNELS = (WF_CAMERA, WF_INTERSECT, WF_SHADE, WF_CONNECT, WF_TRAFFIC)
_PWF_QUEUE = (scalar("count", doc="paths in the queue"), scalar("cap", doc="the queues' stride (paths)"))
PWF_CAMERA = Kernel(name="pwf_camera", items=(
    SCENE, scalar("seed"), scalar("sample_base"), *_PIXELS, scalar("first", doc="the chunk's first path"), *_PWF_QUEUE,
    outbuf("state", doc="path states")))
PWF_TRACE = Kernel(name="pwf_trace", items=(SCENE, inbuf("state"), *_PWF_QUEUE,
                                            outbuf("hits", doc="t, prim, b1, b2 per path")))
PWF_SHADE = Kernel(name="pwf_shade", items=(
    SCENE, outbuf("state", doc="path states, updated in place"), inbuf("hits"), *_PWF_QUEUE, scalar("depth"),
    scalar("seed"), scalar("max_depth"), scalar("rr_depth"),
    outbuf("shadow", doc="shadow ray and pending contribution per path"), outbuf("alive", "uint")))
PWF_COUNT = Kernel(name="pwf_count", items=(
    inbuf("alive", "uint"), inbuf("shadow"), *_PWF_QUEUE, outbuf("blocks", "uint", doc="2 per WF_BLOCK paths")))
PWF_SCAN = Kernel(name="pwf_scan", items=(outbuf("blocks", "uint"), scalar("n_blocks"),
                                          outbuf("counters", "uint", doc="live paths, shadow rays")))
PWF_LISTS = Kernel(name="pwf_lists", items=(
    inbuf("state"), inbuf("shadow"), inbuf("alive", "uint"), *_PWF_QUEUE, scalar("sample_base"), *_PIXELS,
    inbuf("blocks", "uint", doc="each block's first places (pwf_scan)"),
    outbuf("src", "uint", doc="per next-queue place: its path"), outbuf("shadow_src", "uint"),
    outbuf("dst", "uint", doc="per path: its next-queue or radiance place"),
    outbuf("radiance", doc="3 per path of the launch")))
PWF_GATHER = Kernel(name="pwf_gather", items=(
    inbuf("state"), inbuf("src", "uint"), inbuf("counters", "uint"), *_PWF_QUEUE, outbuf("next_state")))
PWF_SHADOW = Kernel(name="pwf_shadow", items=(
    SCENE, inbuf("shadow"), inbuf("shadow_src", "uint"), inbuf("dst", "uint"), inbuf("alive", "uint"), *_PWF_QUEUE,
    outbuf("next_state"), outbuf("radiance")))
PWF_ACCUMULATE = Kernel(name="pwf_accumulate", items=(
    inbuf("radiance"), scalar("spp"), scalar("pixel_count"), outbuf("out_sum", doc="4 per pixel: r, g, b, n"),
    outbuf("n_nonfinite", "uint")))
PWF_KERNELS = (PWF_CAMERA, PWF_TRACE, PWF_SHADE, PWF_COUNT, PWF_SCAN, PWF_LISTS, PWF_GATHER, PWF_SHADOW, PWF_ACCUMULATE)
# ---- device BVH build (mltcl/accel/bvh_device.py <-> kernels/accel/bvh_build.cl)
BVH_BUILD_LEVEL = Kernel(name="bvh_build_level", items=(
    outbuf("lo", "float4", doc="primitive boxes' min (w: the primitive id's bits); median splits reorder"),
    outbuf("hi", "float4"),
    inbuf("open_start", "uint", doc="first primitive slot of each open node"), inbuf("open_count", "uint"),
    inbuf("open_id", "uint", doc="node id of each open node"),
    inbuf("open_rec", "uint", doc="each open node's record in rec"), scalar("n_open"),
    inbuf("rec", "float4", doc="4 per record: box min, max; centroid min, max"),
    scalar("level"), scalar("max_leaf"), scalar("max_sah_leaf"), scalar("max_depth"),
    outbuf("node_lo", "float4", doc="by node id"), outbuf("node_hi", "float4"),
    outbuf("prim_index", "uint", doc="leaves' primitive ids, at their slots"),
    outbuf("split_out", "uint", doc="2 per open node: mode (leaf, bins, median), left count"),
    outbuf("dst_lo", "float4", doc="split nodes' ranges, partitioned"), outbuf("dst_hi", "float4"),
    outbuf("child_rec", "float4", doc="2 records per open node")))
_BSDF_TEST = (inbuf("mats", "Material"), inbuf("texs", "Texture"), inbuf("texels"), scalar("mat"), scalar("n"),
              inbuf("wi"))
BSDF_TEST_SAMPLE = Kernel(name="bsdf_test_sample", items=_BSDF_TEST + (inbuf("u"), outbuf("out")))
BSDF_TEST_EVAL = Kernel(name="bsdf_test_eval", items=_BSDF_TEST + (inbuf("wo"), outbuf("out")))
BSDF_TEST_BIDIR = Kernel(name="bsdf_test_bidir", items=_BSDF_TEST + (inbuf("wo"), scalar("u_lobe", "float"),
                                                                     outbuf("out")))
SAMPLING_TEST_WARP = Kernel(name="sampling_test_warp", items=(inbuf("u"), scalar("n"), scalar("mode"), outbuf("out")))
SAMPLING_TEST_CDF = Kernel(name="sampling_test_cdf", items=(
    inbuf("cdf"), scalar("n_entries"), inbuf("u"), scalar("n"), outbuf("out", "uint")))
SAMPLING_TEST_RNG = Kernel(name="sampling_test_rng", items=(
    inbuf("q", "uint"), scalar("n"), outbuf("out_f"), outbuf("out_hash", "uint"), outbuf("out_key", "uint")))
_CAMERA_TEST = (inbuf("cam", "Camera"), inbuf("data"), scalar("n"), outbuf("out"))
CAMERA_TEST_WE = Kernel(name="camera_test_we", items=_CAMERA_TEST)
CAMERA_TEST_ROUNDTRIP = Kernel(name="camera_test_roundtrip", items=_CAMERA_TEST)
CAMERA_TEST_SAMPLE_WI = Kernel(name="camera_test_sample_wi", items=_CAMERA_TEST)
EMISSION_TEST_SAMPLE = Kernel(name="emission_test_sample", items=(
    SCENE, scalar("world", "float4"), inbuf("u", doc="5 per sample"), scalar("n"), outbuf("out", doc="16 per sample")))
PATH_VERTEX_TEST_ROUNDTRIP = Kernel(name="path_vertex_test_roundtrip", items=(
    inbuf("in", doc="24 floats per vertex"), scalar("n"), outbuf("aos", "uint"), outbuf("soa", "uint"),
    outbuf("back", "uint")))
# BDPT's MIS weights of a path sum to 1 (kernels/tests/bdpt_mis_test.cl <-> tests/unit/test_bdpt_mis.py)
BDPT_MIS_TEST = Kernel(name="bdpt_mis_test", items=(
    SCENE, scalar("world", "float4"), scalar("key"), scalar("n"),
    scalar("k", doc="path segments, 2 .. MLT_BDPT_MAX_DEPTH"),
    outbuf("out", doc="BMT_NOUT per work-item: see the kernel")))
MANIFOLD_TEST_CONNECT = Kernel(name="manifold_test_connect", items=(
    SCENE, inbuf("q", doc="12 per query: x0, ng0, y, ny"), scalar("n"), scalar("k_max"),
    scalar("light", doc="light index of the y (area density), NULL_INDEX: none"),
    outbuf("out", doc="MLT_MFTEST_FLOATS per query")))
# path-space MLT's mutations pairwise (kernels/tests/path_space_balance_test.cl <-> tests/statistical/test_path_space_balance.py)
PATH_SPACE_BALANCE_TEST = Kernel(name="path_space_balance_test", items=(
    PATH_SPACE_TARGET, scalar("key"), scalar("n_chains"), scalar("aos"),
    inbuf("verts", "uint", doc="the chains' paths, as PathSpaceChains keeps them"), inbuf("chain_n", "uint"),
    inbuf("chain_time"), scalar("max_vertices"), scalar("kind", doc="PATH_SPACE_KIND_* of every proposal"),
    scalar("iter_base"), scalar("n_iter", doc="proposals per chain, from its one state"),
    scalar("p_lens", "float"), scalar("p_caustic", "float"), scalar("lens_r1", "float"), scalar("lens_r2", "float"),
    scalar("caustic_t1", "float"), scalar("caustic_t2", "float"),
    outbuf("out", doc="BAL_NOUT (40) per proposal, chain-major: see the kernel")))
# the manifold walk pairwise (kernels/tests/manifold_walk_test.cl <-> tests/statistical/test_manifold_walk_balance.py)
MANIFOLD_WALK_TEST = Kernel(name="manifold_walk_test", items=(
    PATH_SPACE_TARGET, scalar("key"), scalar("n_chains"), scalar("aos"),
    inbuf("verts", "uint", doc="the chains' paths, as PathSpaceChains keeps them"), inbuf("chain_n", "uint"),
    inbuf("chain_time"), scalar("max_vertices"), scalar("iter_base"),
    scalar("n_iter", doc="proposals per chain, from its one state"),
    scalar("p_lens", "float"), scalar("p_caustic", "float"), scalar("p_manifold", "float"),
    scalar("lens_r1", "float"), scalar("lens_r2", "float"), scalar("caustic_t1", "float"),
    scalar("caustic_t2", "float"),
    outbuf("out", doc="MWT_NOUT (24) per proposal, chain-major: see the kernel")))
TEST_KERNELS = (BVH_TEST_INTERSECT, BVH_TEST_PACKET, EMISSION_TEST_SAMPLE, PATH_VERTEX_TEST_ROUNDTRIP, BSDF_TEST_SAMPLE, BSDF_TEST_EVAL, BSDF_TEST_BIDIR, SAMPLING_TEST_WARP, SAMPLING_TEST_CDF,
                SAMPLING_TEST_RNG, CAMERA_TEST_WE, CAMERA_TEST_ROUNDTRIP, CAMERA_TEST_SAMPLE_WI, PATH_SPACE_BALANCE_TEST,
                MANIFOLD_TEST_CONNECT, MANIFOLD_WALK_TEST, BDPT_MIS_TEST) + WF_KERNELS

KERNELS = ((PATH_TRACE_PIXELS, PATH_TRACE_RECORDS, MLT_SIDE_PIXELS, MLT_SIDE_RECORDS, BDPT_TRACE,
            BDPT_TRACE_STRATEGIES, BDPT_TRACE_LENGTHS, MLT_CHAIN_LENGTHS, AOV_FIRST_HIT) + PWF_KERNELS + ENGINE_KERNELS + MMLT_KERNELS
           + (PATH_SPACE_CHECK, PATH_SPACE_INIT, PATH_SPACE_RUN, TOY1D_QUADRATURE, TOY_QUADRATURE)
           + (BVH_BUILD_LEVEL,) + TEST_KERNELS)
GROUPS = (SCENE, PSSMLT_TARGET, MMLT_TARGET, PATH_SPACE_TARGET, TOY_TARGET)


@dataclass(frozen=True)
class Program:
    """An entry file, the -D defines of one variant, its engine target and its kernels."""
    entry: str
    kernels: Tuple[Kernel, ...]
    target: Optional[Params] = None
    defines: Tuple[Tuple[str, Any], ...] = ()


PROGRAMS = (
    Program("integrators/path.cl", (PATH_TRACE_PIXELS, PATH_TRACE_RECORDS)),
    Program("integrators/path_wavefront.cl", PWF_KERNELS, defines=WF_LAYOUT_DEFINES + (("WF_CDF_STEPS", 1),)),
    Program("integrators/mlt_side.cl", (MLT_SIDE_PIXELS, MLT_SIDE_RECORDS)),
    Program("integrators/mlt_side.cl", (MLT_CHAIN_LENGTHS,), defines=(("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("integrators/bdpt.cl", (BDPT_TRACE, BDPT_TRACE_STRATEGIES, BDPT_TRACE_LENGTHS),
            defines=(("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("integrators/pssmlt.cl", ENGINE_KERNELS, PSSMLT_TARGET),
    Program("integrators/mmlt.cl", ENGINE_KERNELS + MMLT_KERNELS, MMLT_TARGET, (("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("integrators/path_space.cl", (PATH_SPACE_CHECK, PATH_SPACE_INIT, PATH_SPACE_RUN), PATH_SPACE_TARGET,
            (("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("integrators/aov.cl", (AOV_FIRST_HIT,)),
    Program("integrators/toy.cl", ENGINE_KERNELS + (TOY1D_QUADRATURE,), TOY_TARGET, (("MLT_TOY_1D", 1),)),
    Program("integrators/toy.cl", ENGINE_KERNELS + (TOY_QUADRATURE,), TOY_TARGET, (("MLT_TOY_IMAGE", 1),)),
    Program("accel/bvh_build.cl", (BVH_BUILD_LEVEL,)),
    Program("tests/bvh_test.cl", (BVH_TEST_INTERSECT,)),
    Program("tests/bvh_packet_test.cl", (BVH_TEST_PACKET,)),
    Program("tests/wavefront_probe.cl", WF_KERNELS, defines=WF_PROBE_DEFINES),
    Program("tests/bsdf_test.cl", (BSDF_TEST_SAMPLE, BSDF_TEST_EVAL, BSDF_TEST_BIDIR)),
    Program("tests/sampling_test.cl", (SAMPLING_TEST_WARP, SAMPLING_TEST_CDF, SAMPLING_TEST_RNG)),
    Program("tests/camera_test.cl", (CAMERA_TEST_WE, CAMERA_TEST_ROUNDTRIP, CAMERA_TEST_SAMPLE_WI)),
    Program("tests/emission_test.cl", (EMISSION_TEST_SAMPLE,)),
    Program("tests/manifold_test.cl", (MANIFOLD_TEST_CONNECT,)),
    Program("tests/bdpt_mis_test.cl", (BDPT_MIS_TEST,), defines=(("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("tests/bdpt_mis_test.cl", (BDPT_MIS_TEST,), defines=(("MLT_BDPT_MAX_DEPTH", 6), ("MLT_BDPT_MANIFOLD_NEE", 1))),
    Program("tests/path_vertex_test.cl", (PATH_VERTEX_TEST_ROUNDTRIP,), defines=(("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("tests/path_space_balance_test.cl", (PATH_SPACE_BALANCE_TEST,), PATH_SPACE_TARGET, (("MLT_BDPT_MAX_DEPTH", 4),)),
    Program("tests/manifold_walk_test.cl", (MANIFOLD_WALK_TEST,), PATH_SPACE_TARGET, (("MLT_BDPT_MAX_DEPTH", 4),)),
)


# ============================================================================ generation
BANNER = "/* GENERATED by mltcl/device/kernel_args.py (python -m mltcl.device.generate); do not edit. */\n"
HEADER = "common/kernel_args.h"
SCENE_HEADER = "geometry/scene_params.h"


def _wrap_macro(name: str, params: str) -> str:
    parts = [p.strip() for p in params.split(", ")] if params else []
    lines, cur = [], ""
    for p in parts:
        piece = p + ","
        if cur and len(cur) + len(piece) > 92:
            lines.append(cur.rstrip())
            cur = ""
        cur += piece + " "
    if cur:
        lines.append(cur.rstrip())
    if lines:
        lines[-1] = lines[-1].rstrip(",")
    return f"#define {name} \\\n    " + " \\\n    ".join(lines) if lines else f"#define {name}"


def generate_header() -> str:
    """Parameter-list macros of every declared kernel and group (no types: any entry can
    include it)."""
    parts = [BANNER, "#ifndef MLT_KERNEL_ARGS_H\n#define MLT_KERNEL_ARGS_H\n"]
    for g in GROUPS:
        if g is SCENE:
            continue   # with its struct, in geometry/scene_params.h
        parts.append(f"/* {g.doc} */\n" + _wrap_macro(g.macro, g.c_params()) + "\n")
    for k in KERNELS:
        parts.append(_wrap_macro(k.macro, k.c_params()) + "\n")
    parts.append("#endif\n")
    return "\n".join(parts)


def generate_scene_header() -> str:
    g = SCENE
    width = max(len(a.c_type()) + 1 + len(a.name) + 1 for a in g.args if a.buffer)
    lines = [BANNER, "#ifndef MLT_SCENE_PARAMS_H\n#define MLT_SCENE_PARAMS_H\n",
             f"/* {g.doc}: a private struct of pointers into the global buffers */", "typedef struct {"]
    for a in g.args:
        if a.buffer:
            decl = f"{a.c_type()} {a.name};"
            lines.append((f"    {decl.ljust(width)}  /* {a.doc} */" if a.doc else f"    {decl}"))
    scalars = [a for a in g.args if not a.buffer]
    for ctype in sorted({a.ctype for a in scalars}):
        lines.append(f"    {ctype} " + ", ".join(a.name for a in scalars if a.ctype == ctype) + ";")
    lines.append(f"}} {g.struct};\n")
    lines.append(_wrap_macro(g.macro, g.c_params()) + "\n")
    assigns = [f"(sc).{a.name} = {g.c_prefix}{a.name};" for a in g.args]
    lines.append(f"#define {g.init_macro}(sc) do {{ \\")
    cur = "   "
    body = []
    for s in assigns:
        if len(cur) + len(s) > 92:
            body.append(cur + " \\")
            cur = "   "
        cur += " " + s
    body.append(cur + " } while (0)")
    lines += body
    lines.append("\n#endif")
    return "\n".join(lines) + "\n"
