"""Path-tracer benchmark: prints one JSON object

    {"bench": "path", "commit": ..., "device": ..., "figures": {...}}

figures:
  cbox            the bundled Cornell box (256x256, max_depth 8, box filter): samples/s over
                  SPP samples per pixel, after a 1-spp warm-up launch (kernel build excluded)
  cbox_depth      samples/s with max_depth 1, 2, 3 on the same scene. max_depth 1 traces only
                  the camera ray of each sample, so its samples/s is the camera-ray rate
                  (camera_mrays_s). max_depth 2 adds one next-event shadow ray and one
                  BSDF-sampled ray (its emitter hit is MIS-weighted). The extra time per
                  sample from depth 2 to 3 is one diffuse bounce (a bounce ray + a shadow
                  ray): bounce_mrays_s = 2 / that time (rays per second, both kinds counted).
  mesh_1m         cbox plus an icosphere of ~1.3 M triangles (temporary OBJ + XML):
                  load_s (XML + OBJ), build_s (compile: BVH build + packing + upload),
                  samples/s at SPP_MESH spp and at max_depth 1 (camera rays)
  mitsuba         when ``mitsuba`` imports: Mitsuba 3's path tracer on the same cbox.xml at
                  the same spp (llvm_ad_rgb when DRJIT_LIBLLVM_PATH is set, which this
                  script does if /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 exists; else
                  scalar_rgb), after a warm-up render (JIT compile excluded); ratio =
                  mltcl samples/s / Mitsuba samples/s.

Environment: MLTCL_DEVICE picks the OpenCL device; BENCH_SPP (default 32) and
BENCH_QUICK=1 (smaller mesh, fewer spp) adjust the workload. Runs in well under 5 minutes
on a 2-core CPU with PoCL.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import device_name, emit, log  # noqa: E402

_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(_LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = _LLVM

import warnings  # noqa: E402

import numpy as np  # noqa: E402

warnings.filterwarnings("ignore", message=".*retrieved more than once.*")

from mltcl.device import select_device  # noqa: E402
from mltcl.integrators.path import PathSettings, run_path  # noqa: E402
from mltcl.render import RenderContext, default_scene_path  # noqa: E402
from mltcl.scene import load_scene  # noqa: E402

QUICK = os.environ.get("BENCH_QUICK", "") not in ("", "0")
SPP = int(os.environ.get("BENCH_SPP", "8" if QUICK else "32"))


def _path(ctx, spp, max_depth, seed=1):
    r = run_path(ctx, PathSettings(spp=spp, seed=seed, max_depth=max_depth))
    return r.stats


def bench_cbox(dev, scene_path):
    scene = load_scene(scene_path)
    ctx = RenderContext(scene, dev)
    md = scene.defaults.max_depth
    t = time.perf_counter()
    _path(ctx, 1, md)  # warm-up: kernel build / cache load, first launch
    warm = time.perf_counter() - t
    st = _path(ctx, SPP, md)
    fig = {"width": ctx.packed.width, "height": ctx.packed.height, "spp": st["spp"],
           "max_depth": md, "seconds": round(st["seconds"], 4),
           "samples_per_s": round(st["samples_per_s"], 1), "warmup_s": round(warm, 3)}
    depth = {}
    spp_d = max(4, SPP // 2)
    for d in (1, 2, 3):
        s = _path(ctx, spp_d, d)
        depth[f"max_depth_{d}"] = round(s["samples_per_s"], 1)
    fig_d = {"spp": spp_d, "samples_per_s": depth,
             "camera_mrays_s": round(depth["max_depth_1"] / 1e6, 4)}
    dt = 1.0 / depth["max_depth_3"] - 1.0 / depth["max_depth_2"]
    fig_d["bounce_mrays_s"] = round(2.0 / dt / 1e6, 4) if dt > 0 else None
    return fig, fig_d


def _icosphere_obj(path, subdivisions):
    import trimesh
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    v = np.asarray(m.vertices, np.float64)
    f = np.asarray(m.faces, np.int64) + 1
    with open(path, "w") as fh:
        fh.write("# icosphere\n")
        np.savetxt(fh, v, fmt="v %.7f %.7f %.7f")
        np.savetxt(fh, f, fmt="f %d %d %d")
    return len(f)


def _icosphere_ply(path, subdivisions):
    """The same icosphere as a binary little-endian PLY (trimesh's writer)."""
    import trimesh
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    with open(path, "wb") as fh:
        fh.write(trimesh.exchange.ply.export_ply(m, encoding="binary", vertex_normal=False))
    return len(m.faces)


def _mesh_scene_xml(scene_path, tmp, subdiv, fmt="obj"):
    """cbox.xml with its small box replaced by an icosphere of 20 * 4^subdiv triangles, in
    an OBJ (``fmt="obj"``) or binary PLY (``fmt="ply"``) file."""
    obj = os.path.join(tmp, f"icosphere.{fmt}")
    n_tris = (_icosphere_ply if fmt == "ply" else _icosphere_obj)(obj, subdiv)
    with open(scene_path) as fh:
        xml = fh.read()
    shape = (f'<shape type="{fmt}" id="bigmesh"><string name="filename" value="{obj}"/>'
             '<transform name="to_world"><scale value="0.3"/>'
             '<translate x="0.335" y="-0.7" z="0.38"/></transform><ref id="white"/></shape>\n</scene>')
    start = xml.find('<shape type="cube" id="small-box">')
    if start >= 0:  # replace the small box with the sphere
        end = xml.find("</shape>", start) + len("</shape>")
        xml = xml[:start] + xml[end:]
    xml = xml.replace("</scene>", shape)
    xml_path = os.path.join(tmp, f"cbox_1m_{fmt}.xml")
    with open(xml_path, "w") as fh:
        fh.write(xml)
    return xml_path, n_tris


def bench_mesh(dev, scene_path, tmp):
    subdiv = 6 if QUICK else 8   # 20 * 4^8 = 1.31 M triangles
    t = time.perf_counter()
    xml_path, n_tris = _mesh_scene_xml(scene_path, tmp, subdiv)
    gen = time.perf_counter() - t
    t = time.perf_counter()
    scene = load_scene(xml_path)
    load_s = time.perf_counter() - t
    t = time.perf_counter()
    ctx = RenderContext(scene, dev)
    build_s = time.perf_counter() - t
    md = scene.defaults.max_depth
    _path(ctx, 1, md)
    spp = max(2, SPP // 4)
    st = _path(ctx, spp, md)
    st1 = _path(ctx, spp, 1)
    return {"triangles": scene.n_triangles, "mesh_triangles": n_tris, "generate_s": round(gen, 3),
            "load_s": round(load_s, 3), "build_s": round(build_s, 3), "spp": spp,
            "samples_per_s": round(st["samples_per_s"], 1),
            "camera_mrays_s": round(st1["samples_per_s"] / 1e6, 4)}


def bench_mitsuba(scene_path, spp):
    try:
        import mitsuba as mi
    except Exception as e:
        return {"skipped": f"mitsuba not importable: {e}"}
    variant = os.environ.get("BENCH_MITSUBA_VARIANT") or \
        ("llvm_ad_rgb" if os.environ.get("DRJIT_LIBLLVM_PATH") else "scalar_rgb")
    try:
        mi.set_variant(variant)
    except Exception as e:
        if variant == "scalar_rgb":
            return {"skipped": f"mitsuba variant {variant}: {e}"}
        log(f"mitsuba variant {variant} unavailable ({e}); using scalar_rgb")
        variant = "scalar_rgb"
        mi.set_variant(variant)
    scene = mi.load_file(scene_path)
    w, h = scene.sensors()[0].film().crop_size()
    t = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=0)
    np.asarray(img)  # force evaluation
    warm = time.perf_counter() - t
    t = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=1)
    np.asarray(img)
    secs = time.perf_counter() - t
    return {"variant": mi.variant(), "version": getattr(mi, "__version__", None), "spp": spp,
            "seconds": round(secs, 4), "warmup_s": round(warm, 3),
            "samples_per_s": round(w * h * spp / secs, 1)}


def main():
    dev = select_device()
    scene_path = default_scene_path()
    figures = {}
    t0 = time.perf_counter()
    log("cbox ...")
    figures["cbox"], figures["cbox_depth"] = bench_cbox(dev, scene_path)
    log("1M-triangle mesh ...")
    with tempfile.TemporaryDirectory(prefix="mltcl_bench_") as tmp:
        figures["mesh_1m"] = bench_mesh(dev, scene_path, tmp)
    log("mitsuba ...")
    mit = bench_mitsuba(scene_path, figures["cbox"]["spp"])
    if "samples_per_s" in mit:
        mit["ratio_mltcl_over_mitsuba"] = round(figures["cbox"]["samples_per_s"] / mit["samples_per_s"], 3)
    figures["mitsuba"] = mit
    figures["total_s"] = round(time.perf_counter() - t0, 2)
    emit("path", figures, device=device_name(dev))


if __name__ == "__main__":
    main()
