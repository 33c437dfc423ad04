"""Scene build benchmark: BVH build speed and quality, and time to first render of a
1.3 M-triangle binary PLY. Prints one JSON object

    {"bench": "build", "commit": ..., "device": ..., "figures": {...}}

figures:
  build       per input (cbox; ajar (its torus.obj); the test mesh lumpy_bare.ply; soups of
              10k / 100k / 1M triangles as bench_bvh.py makes them; the 1.3 M-triangle
              icosphere): the numpy builder (``host``, mltcl.accel.bvh, the builder before
              issue 7) and the device builder (``device``, mltcl.accel.bvh_device), runs
              alternated, median seconds and M triangles/s of each, and the SAH cost of both
              trees: ``sah`` binary (traversal 1 + intersection 1 per primitive) and
              ``sah_wide8`` (the 8-wide tree the renderer traverses: 1 per node visit, 1 per
              4-triangle block); ``sah_ratio`` = device / host (1.0: same quality)
  trace       Mrays/s of camera, diffuse-bounce and shadow rays through the 8-wide trees of both
              builders on cbox + the 1.3 M-triangle icosphere (kernels/tests/bvh_test.cl, as
              bench_traverse.py; alternated): render speed must not drop
  first_render whole-process seconds of ``python -m mltcl render cbox_1m_ply.xml --spp 1``
              (load the PLY, vertex normals, compile, BVH build, upload, kernel build, one
              launch of 1 spp, EXR write): ``cold`` with empty mltcl and PoCL kernel caches,
              ``warm`` with filled ones (median of --rounds), ``host_builder`` warm with
              MLTCL_BVH_BUILDER=host; with --baseline DIR also another checkout (``baseline``
              warm, ``cold_baseline`` alternated with ``cold``);
              ``mitsuba``: a Mitsuba 3 process (load_file, render at 1 spp, write; Dr.Jit's
              kernel cache warm) alternated with them, ``ratio_warm_over_mitsuba``
              (issue 25 wants <= 1; --first-render-only: these figures alone). The checkouts'
              Python bytecode is compiled first (compileall), as an installed package's is:
              with $PYTHONDONTWRITEBYTECODE set, every run would compile mltcl's ~100 modules
              from source (0.2 s), which Mitsuba's and the libraries' installed ones never do

Environment: MLTCL_DEVICE picks the OpenCL device. BENCH_QUICK=1: soups up to 100k, a
82k-triangle icosphere, one round. Takes ~3 minutes on a 2-core CPU (the numpy builder on
the 1.3 M mesh is most of it).

    python bench/bench_build.py [--rounds 3] [--baseline /path/to/old/checkout] >> bench/history.jsonl
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import REPO, device_name, emit, log, run_timed  # noqa: E402

import numpy as np  # noqa: E402

from bench_bvh import sphere_soup  # noqa: E402
from bench_path import _LLVM, _mesh_scene_xml  # noqa: E402
from mltcl.accel.bvh import build_bvh  # noqa: E402
from mltcl.accel.bvh_device import build_bvh_device  # noqa: E402
from mltcl.accel.wide import TRI_BLOCK, collapse_bvh, leaf_blocks, wide_sah_cost  # noqa: E402
from mltcl.compile import compile_scene  # noqa: E402
from mltcl.device import select_device  # noqa: E402
from mltcl.render import default_scene_path  # noqa: E402
from mltcl.scene import load_scene  # noqa: E402

QUICK = os.environ.get("BENCH_QUICK", "") not in ("", "0")


def scene_bounds(scene_path):
    """Primitive bounds of a scene as compile_scene passes them to the builder."""
    ps = compile_scene(load_scene(scene_path), bvh_width=2)
    p = ps.pos0.reshape(-1, 3, 3)[:ps.n_tris]
    lo, hi = p.min(axis=1), p.max(axis=1)
    if ps.n_spheres:
        c, r = ps.spheres["center"], ps.spheres["radius"][:, None]
        lo, hi = np.concatenate([lo, c - r]), np.concatenate([hi, c + r])
    return lo, hi


def _wide8_sah(bvh):
    wide = collapse_bvh(bvh, 8)
    leaf_blocks(bvh, wide, TRI_BLOCK)
    return wide_sah_cost(wide)


def bench_builders(dev, name, lo, hi, reps):
    times = {"host": [], "device": []}
    trees = {}
    for _ in range(reps):
        for k, fn in (("host", lambda: build_bvh(lo, hi)), ("device", lambda: build_bvh_device(dev, lo, hi))):
            t = time.perf_counter()
            trees[k] = fn()
            times[k].append(time.perf_counter() - t)
    n = len(lo)
    f = {"tris": n}
    for k, v in times.items():
        s = float(np.median(v))
        f[k] = {"seconds": round(s, 4), "mtris_per_s": round(n / s / 1e6, 3), "all_s": [round(x, 4) for x in v],
                "sah": round(trees[k].sah_cost, 4), "sah_wide8": round(_wide8_sah(trees[k]), 4),
                "depth": trees[k].depth, "nodes": trees[k].n_nodes}
    f["speedup"] = round(f["host"]["seconds"] / f["device"]["seconds"], 2)
    f["sah_ratio"] = round(f["device"]["sah"] / f["host"]["sah"], 5)
    f["sah_wide8_ratio"] = round(f["device"]["sah_wide8"] / f["host"]["sah_wide8"], 5)
    log(name, f)
    return f


def bench_trace(dev, scene_path, reps=10):
    """Camera and bounce rays through the 8-wide trees of both builders (alternated)."""
    import mltcl.accel.bvh_device as bd
    from bench_traverse import N_RAYS, Tracer, bounce_rays, camera_rays, hit_frames, shadow_rays
    scene = load_scene(scene_path)
    tracers = {}
    for k in ("host", "device"):
        os.environ["MLTCL_BVH_BUILDER"] = k
        try:
            tracers[k] = Tracer(dev, compile_scene(scene, bvh_width=8, device=dev))
        finally:
            del os.environ["MLTCL_BVH_BUILDER"]
    assert bd.builder_choice() == "auto"
    rng = np.random.default_rng(0)
    ps = tracers["host"].ps
    cam = camera_rays(ps, rng, N_RAYS)
    t, p, _ = tracers["host"].trace(dev.buffer(cam), len(cam), 0)
    pt, nrm = hit_frames(ps, cam, t, p)
    fig = {}
    kinds = (("camera", cam, 0), ("bounce", bounce_rays(pt, nrm, rng), 0), ("shadow", shadow_rays(ps, pt, nrm, rng), 1))
    for kind, rays, any_hit in kinds:
        buf = dev.buffer(rays)
        res = {k: [] for k in tracers}
        hits = {k: float((tr.trace(buf, len(rays), any_hit)[1] != 0xFFFFFFFF).mean()) for k, tr in tracers.items()}
        for r in range(reps):   # order alternated too: identical trees differ by a few % by position
            for k, tr in (list(tracers.items()) if r % 2 == 0 else list(tracers.items())[::-1]):
                res[k] += tr.trace(buf, len(rays), any_hit)[2]
        fig[kind] = {"rays": len(rays), "hit_fraction": {k: round(v, 4) for k, v in hits.items()},
                     **{f"{k}_mrays_s": round(len(rays) / float(np.median(v)) / 1e6, 3) for k, v in res.items()}}
        fig[kind]["ratio_device_over_host"] = round(fig[kind]["device_mrays_s"] / fig[kind]["host_mrays_s"], 3)
        log(kind, fig[kind])
    return fig


def _render_s(scene_path, out, env):
    return run_timed([sys.executable, "-m", "mltcl", "render", scene_path, "--spp", "1", "-q", "-o", out], env)


MITSUBA_FIRST = """
import sys, mitsuba as mi
mi.set_variant(sys.argv[3])
mi.util.write_bitmap(sys.argv[2], mi.render(mi.load_file(sys.argv[1]), spp=1))
"""


def _mitsuba_env():
    """The environment of a Mitsuba 3 process (llvm_ad_rgb with Debian's libLLVM, as
    bench_vs_mitsuba.py), or None when mitsuba does not import."""
    e = dict(os.environ)
    if "DRJIT_LIBLLVM_PATH" not in e and os.path.exists(_LLVM):
        e["DRJIT_LIBLLVM_PATH"] = _LLVM
    try:
        subprocess.run([sys.executable, "-c", "import mitsuba"], env=e, check=True, capture_output=True)
    except subprocess.CalledProcessError:
        return None
    return e


def _compile_bytecode(tree):
    """The .pyc files of ``tree``'s mltcl package, as pip's install writes them."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", os.path.join(tree, "mltcl")], check=True,
                   capture_output=True)


def bench_first_render(scene_path, tmp, rounds, baseline):
    out = os.path.join(tmp, "out.exr")
    for tree in [REPO] + ([baseline] if baseline else []):
        _compile_bytecode(tree)
    mi_env = _mitsuba_env()
    variant = "llvm_ad_rgb" if mi_env and mi_env.get("DRJIT_LIBLLVM_PATH") else "scalar_rgb"
    base_env = dict(os.environ)
    base_env["PYTHONPATH"] = REPO + os.pathsep + base_env.get("PYTHONPATH", "")
    cold_dir = os.path.join(tmp, "cold")
    base_tree = dict(base_env, PYTHONPATH=os.path.abspath(baseline) + os.pathsep
                     + os.environ.get("PYTHONPATH", "")) if baseline else None
    colds = {"cold": base_env, **({"cold_baseline": base_tree} if baseline else {})}
    cold = {k: [] for k in colds}
    for i in range(rounds):   # alternated, each with caches of its own
        for k, env in colds.items():
            e = dict(env, MLTCL_CACHE_DIR=os.path.join(cold_dir, f"{k}-mltcl{i}"),
                     POCL_CACHE_DIR=os.path.join(cold_dir, f"{k}-pocl{i}"))
            cold[k].append(_render_s(scene_path, out, e))
        log("cold render", {k: round(v[-1], 2) for k, v in cold.items()})
    contestants = {"warm": base_env, "host_builder": dict(base_env, MLTCL_BVH_BUILDER="host")}
    if baseline:
        contestants["baseline"] = base_tree
    def mitsuba_s():
        return run_timed([sys.executable, "-c", MITSUBA_FIRST, scene_path, out, variant], mi_env)

    for e in contestants.values():   # warm-up: kernel caches
        _render_s(scene_path, out, e)
    times = {k: [] for k in contestants}
    if mi_env:
        mitsuba_s()                   # warm-up: Dr.Jit's kernel cache
        times["mitsuba"] = []
    for _ in range(rounds):
        for k, e in contestants.items():
            times[k].append(_render_s(scene_path, out, e))
        if mi_env:
            times["mitsuba"].append(mitsuba_s())
        log("first render", {k: round(v[-1], 2) for k, v in times.items()})
    fig = {}
    for k, v in list(cold.items()) + list(times.items()):
        fig[k] = {"median_s": round(float(np.median(v)), 3), "all_s": [round(x, 3) for x in v]}
    if mi_env:
        fig["mitsuba_variant"] = variant
        fig["ratio_warm_over_mitsuba"] = round(fig["warm"]["median_s"] / fig["mitsuba"]["median_s"], 3)
    return fig


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=1 if QUICK else 3)
    ap.add_argument("--baseline", default=None, help="another mltcl checkout to time in first_render")
    ap.add_argument("--first-render-only", action="store_true", help="only the first_render figures")
    args = ap.parse_args()
    dev = select_device()
    figures = {"build": {}}
    if args.first_render_only:
        with tempfile.TemporaryDirectory(prefix="mltcl_bench_build_") as tmp:
            xml_path, n_tris = _mesh_scene_xml(default_scene_path(), tmp, 6 if QUICK else 8, fmt="ply")
            figures = {"first_render": bench_first_render(xml_path, tmp, args.rounds, args.baseline)}
            figures["first_render"]["scene_tris"] = n_tris
        emit("build", figures, device=device_name(dev))
        return
    build_bvh_device(dev, *sphere_soup(1000))      # build kernel compiled / loaded from cache
    inputs = [("cbox", lambda: scene_bounds(default_scene_path())),
              ("lumpy_ply", lambda: scene_bounds(os.path.join(REPO, "tests", "data", "scenes", "meshes",
                                                              "ply_bare.xml"))),
              ("ajar", lambda: scene_bounds(os.path.join(REPO, "scenes", "ajar.xml")))]
    inputs += [(f"soup_{k}", lambda n=n: sphere_soup(n)) for k, n in
               [("10k", 10_000), ("100k", 100_000)] + ([] if QUICK else [("1M", 1_000_000)])]
    with tempfile.TemporaryDirectory(prefix="mltcl_bench_build_") as tmp:
        xml_path, n_tris = _mesh_scene_xml(default_scene_path(), tmp, 6 if QUICK else 8, fmt="ply")
        inputs.append(("icosphere_ply", lambda: scene_bounds(xml_path)))
        for name, make in inputs:
            lo, hi = make()
            figures["build"][name] = bench_builders(dev, name, lo, hi, 3 if len(lo) <= 200_000 else 2)
        figures["trace"] = bench_trace(dev, xml_path)
        figures["first_render"] = bench_first_render(xml_path, tmp, args.rounds, args.baseline)
        figures["first_render"]["scene_tris"] = n_tris
    emit("build", figures, device=device_name(dev))


if __name__ == "__main__":
    main()
