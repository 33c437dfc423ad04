"""CPU OpenCL runtimes side by side: the same mltcl kernels on pip PoCL 3.0 (the default,
bundled with pyopencl by ``pocl-binary-distribution``), Debian's PoCL 3.1
(``apt-get install pocl-opencl-icd``) and Intel's CPU runtime (``pip install
intel-opencl-rt intel-cmplr-lib-rt``). Prints one JSON object

    {"bench": "runtimes", "commit": ..., "device": ..., "figures": {...}}

    python bench/bench_runtimes.py [--rounds 2] [--spp 64] [--runtimes pocl_pip pocl_debian intel]

Run it with the Python whose environment holds the runtimes (Intel's wheel installs into
that environment's ``lib/``). Each measurement is a fresh subprocess, because the ICD
loader reads its environment once, when pyopencl loads:

  pocl_pip     OCL_ICD_VENDORS = pyopencl's bundled ``.libs/pocl.icd`` (only that platform,
               whatever /etc/OpenCL/vendors holds); mltcl's default device
  pocl_debian  OCL_ICD_FILENAMES = /usr/lib/x86_64-linux-gnu/libpocl.so.2 (BENCH_DEBIAN_POCL
               overrides); the first device whose driver version names "debian"
  intel        OCL_ICD_FILENAMES = <sys.prefix>/lib/libintelocl.so (BENCH_INTEL_OCL
               overrides); the first device of the "Intel" platform (the loader may list
               others before it, e.g. Oclgrind)

A runtime whose library is missing, or that the loader skips (e.g. a missing dependency:
the dlopen error is reported), is ``{"status": "unavailable", "reason": ...}``, never an
error of the bench; one that fails to build or run the kernels is ``"failed"`` with the
error's text. The runtimes alternate over ``--rounds`` (A B C A B C ...); figures are
medians over the rounds.

figures[runtime]:
  device         description (device name, platform, version, driver version) and
                 ``platform_version`` (which names the PoCL / LLVM version)
  build_s        cold program build: every program the render builds, summed (mltcl's
                 cache and PoCL's kernel cache in empty temp folders), ``programs`` = count
  warmup_s       the whole 1-spp warm-up render (build + first launch)
  samples_per_s  the path tracer on scenes/cbox.xml (256 x 256, max_depth 8) at --spp, after
                 the warm-up; ``seconds`` = that render's time
  relmse, bias   that render (seed 1) against tests/refs/cbox.exr, as bench/bench_refs.py
                 computes them (the same on every runtime up to noise: compare with pocl_pip)
  relmse_vs_default  the render against the default's render of the same round (same seed;
                 figures["default"]: pocl_pip, or pocl_debian where pip's PoCL cannot run):
                 ~0 when the runtimes compute the same samples, about 2 x relmse when the
                 paths decorrelate (float differences change a few paths), larger = wrong
  ratio_samples_per_s_over_default, ratio_build_s_over_default: medians of per-round ratios

Finding (Intel runtime 2026.2 on an AMD EPYC, AVX2): before the kernels carried
MLT_KERNEL_HINT (kernels/common/portable.h, vec_type_hint(float4)), Intel's 8-wide
work-item vectorization returned path_li's float3 shifted by one float from lane to lane
(cbox at 4 spp: relmse 4.9e60, 19762 non-finite samples; pssmlt not deterministic); with
work-groups of <= 4 items, or with the hint, its images equal PoCL's bit for bit. A large
relmse_vs_default here means such a miscompile is back.

Compare only within one JSON object (bench/README.md). About 5 minutes on a 2-core CPU
with all three runtimes at the defaults.
"""
from __future__ import annotations

import argparse
import ctypes
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import REPO, emit, log  # noqa: E402

import numpy as np  # noqa: E402

SCENE = os.path.join(REPO, "scenes", "cbox.xml")
REF = os.path.join(REPO, "tests", "refs", "cbox.exr")
DEBIAN_POCL = "/usr/lib/x86_64-linux-gnu/libpocl.so.2"
ICD_VARS = ("OCL_ICD_FILENAMES", "OCL_ICD_VENDORS", "MLTCL_DEVICE", "POCL_DEVICES")


# --------------------------------------------------------------------------- runtimes

def _bundled_pocl_icd() -> str | None:
    """pyopencl's bundled PoCL ICD file (found without importing pyopencl here)."""
    import importlib.util
    spec = importlib.util.find_spec("pyopencl")
    if spec is None or not spec.origin:
        return None
    path = os.path.join(os.path.dirname(spec.origin), ".libs", "pocl.icd")
    return path if os.path.isfile(path) else None


def runtimes() -> dict:
    """name -> {"env": extra environment, "pick": device spec, "marker": text the chosen
    device's platform name + version must contain} or {"unavailable": reason}."""
    out = {}
    icd = _bundled_pocl_icd()
    out["pocl_pip"] = ({"env": {"OCL_ICD_VENDORS": icd}, "pick": None, "marker": "PoCL"} if icd else
                       {"unavailable": "pyopencl has no bundled .libs/pocl.icd (pip install pocl-binary-distribution)"})
    deb = os.environ.get("BENCH_DEBIAN_POCL", DEBIAN_POCL)
    out["pocl_debian"] = ({"env": {"OCL_ICD_FILENAMES": deb}, "pick": "marker", "marker": "debian"}
                          if os.path.exists(deb) else
                          {"unavailable": f"{deb} not found (apt-get install pocl-opencl-icd)"})
    intel = os.environ.get("BENCH_INTEL_OCL", os.path.join(sys.prefix, "lib", "libintelocl.so"))
    out["intel"] = ({"env": {"OCL_ICD_FILENAMES": intel}, "pick": "marker", "marker": "Intel"}
                    if os.path.exists(intel) else
                    {"unavailable": f"{intel} not found (pip install intel-opencl-rt intel-cmplr-lib-rt "
                                    "in this environment, or set BENCH_INTEL_OCL)"})
    return out


# --------------------------------------------------------------------------- one measurement (child)

def child(pick, marker: str, spp: int, image_out: str) -> dict:
    """One runtime, one round: cold build + warm-up, samples/s, image check. Runs in its
    own process, with the ICD environment set by the parent."""
    lib = os.environ.get("OCL_ICD_FILENAMES")
    if lib:  # why the loader would skip it (a missing dependency), before pyopencl loads it
        try:
            ctypes.CDLL(lib)
        except OSError as e:
            return {"status": "unavailable", "reason": f"{lib} does not load: {e}"}

    from mltcl.device import program as _program
    from mltcl.device.context import list_devices, select_device
    from mltcl.imageio import read_image
    from mltcl.integrators.path import PathSettings, run_path
    from mltcl.render import RenderContext
    from mltcl.scene import load_scene

    infos = list_devices()
    if pick == "marker":   # the first device of the runtime asked for (the loader may list others first: Oclgrind)
        pick = next((i.index for i in infos
                     if marker.lower() in f"{i.platform} {i.version} {i.driver_version}".lower()), 0)
    dev = select_device(pick)
    plat_version = dev.cl_device.platform.version.strip()
    if marker.lower() not in f"{dev.platform_name} {plat_version}".lower():
        return {"status": "unavailable",
                "reason": f"device {pick} is {dev.description}, not the runtime asked for "
                          f"(the loader skipped it?); devices: {[f'{i.platform}: {i.name}' for i in infos]}"}

    builds = []
    real_build = _program.build_source

    def counted(*a, **k):
        prg = real_build(*a, **k)
        builds.append((prg.mltcl_build_time, prg.mltcl_cache_hit))
        return prg

    _program.build_source = counted
    scene = load_scene(SCENE)
    t = time.perf_counter()
    ctx = RenderContext(scene, dev)
    md = scene.defaults.max_depth
    run_path(ctx, PathSettings(spp=1, seed=7, max_depth=md))      # builds the program(s)
    warm = time.perf_counter() - t
    r = run_path(ctx, PathSettings(spp=spp, seed=1, max_depth=md))
    img = np.asarray(r.image, np.float64)
    np.save(image_out, img)
    ref = read_image(REF).astype(np.float64)
    return {"status": "ok", "device": dev.description, "platform_version": plat_version,
            "opencl_c": dev.cl_device.opencl_c_version.strip(),
            "build_s": round(sum(s for s, _ in builds), 3), "programs": len(builds),
            "cache_hits": sum(bool(h) for _, h in builds), "warmup_s": round(warm, 3),
            "width": ctx.packed.width, "height": ctx.packed.height, "spp": r.stats["spp"],
            "seconds": round(r.stats["seconds"], 4), "samples_per_s": round(r.stats["samples_per_s"], 1),
            "relmse": float(np.mean((img - ref) ** 2 / (ref ** 2 + 1e-2))),
            "bias": float(img.mean() / ref.mean() - 1),
            "nonfinite": r.stats.get("nonfinite_samples")}


def run_child(name: str, rt: dict, spp: int, tmp: str, rnd: int) -> dict:
    work = os.path.join(tmp, f"{name}_{rnd}")
    os.makedirs(work)
    env = {k: v for k, v in os.environ.items() if k not in ICD_VARS}
    env.update(rt["env"])
    env.update(MLTCL_CACHE_DIR=os.path.join(work, "mltcl"), POCL_CACHE_DIR=os.path.join(work, "pocl"),
               XDG_CACHE_HOME=os.path.join(work, "xdg"), PYTHONPATH=REPO)
    image = os.path.join(work, "image.npy")
    arg = json.dumps({"pick": rt["pick"], "marker": rt["marker"], "spp": spp, "image": image})
    t = time.perf_counter()
    p = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", arg], env=env, cwd=work,
                       capture_output=True, text=True)
    wall = time.perf_counter() - t
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode != 0 or not lines:
        err = (p.stderr or p.stdout).strip()
        return {"status": "failed", "returncode": p.returncode, "error": err[-3000:]}
    res = json.loads(lines[-1])
    res["process_s"] = round(wall, 2)
    if res.get("status") == "ok":
        res["image"] = image
    return res


# --------------------------------------------------------------------------- parent

def _median(xs):
    xs = [x for x in xs if x is not None]
    return float(np.median(xs)) if xs else None


def summarize(name: str, runs: list, default_runs: list | None) -> dict:
    ok = [r for r in runs if r.get("status") == "ok"]
    if not ok:
        bad = runs[0]
        return {k: v for k, v in bad.items() if k != "image"}
    fig = {"status": "ok", "device": ok[0]["device"], "platform_version": ok[0]["platform_version"],
           "opencl_c": ok[0]["opencl_c"], "rounds": len(ok), "spp": ok[0]["spp"],
           "width": ok[0]["width"], "height": ok[0]["height"], "programs": ok[0]["programs"]}
    for k in ("build_s", "warmup_s", "samples_per_s", "seconds", "relmse", "bias", "process_s"):
        fig[k] = _median([r[k] for r in ok])
        fig[f"{k}_all"] = [r[k] for r in ok]
    fig["cache_hits"] = sum(r["cache_hits"] for r in ok)
    fig["nonfinite"] = [r["nonfinite"] for r in ok]
    if len(ok) < len(runs):
        fig["failed_rounds"] = [r for r in runs if r.get("status") != "ok"]
    if default_runs is not None:
        pairs = [(r, d) for r, d in zip(runs, default_runs) if r.get("status") == "ok" and d.get("status") == "ok"]
        if pairs:
            fig["ratio_samples_per_s_over_default"] = _median([r["samples_per_s"] / d["samples_per_s"] for r, d in pairs])
            fig["ratio_build_s_over_default"] = _median([r["build_s"] / d["build_s"] for r, d in pairs])
            diffs = []
            for r, d in pairs:
                x, y = np.load(r["image"]), np.load(d["image"])
                diffs.append(float(np.mean((x - y) ** 2 / (y ** 2 + 1e-2))))
            fig["relmse_vs_default"] = _median(diffs)
            fig["relmse_vs_default_all"] = diffs
    return fig


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--runtimes", nargs="+", default=["pocl_pip", "pocl_debian", "intel"])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        a = json.loads(args.child)
        print(json.dumps(child(a["pick"], a["marker"], a["spp"], a["image"])), flush=True)
        return

    found = runtimes()
    names = [n for n in args.runtimes if n in found]
    runs = {n: [] for n in names}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mltcl_bench_rt_") as tmp:
        for rnd in range(args.rounds):
            for n in names:
                rt = found[n]
                if "unavailable" in rt:
                    runs[n].append({"status": "unavailable", "reason": rt["unavailable"]})
                    continue
                log(f"round {rnd + 1}/{args.rounds}: {n} ...")
                res = run_child(n, rt, args.spp, tmp, rnd)
                log(f"  {n}: " + json.dumps({k: v for k, v in res.items() if k not in ("image", "error")})
                    + (f"\n{res['error']}" if "error" in res else ""))
                runs[n].append(res)
        # the reference of the ratios: pip's PoCL, else (a CPU it cannot build for) Debian's
        ref = next((n for n in ("pocl_pip", "pocl_debian")
                    if any(r.get("status") == "ok" for r in runs.get(n, []))), None)
        default = runs[ref] if ref else None
        figures = {n: summarize(n, runs[n], None if n == ref else default) for n in names}
    figures["scene"] = "scenes/cbox.xml"
    figures["default"] = ref
    figures["total_s"] = round(time.perf_counter() - t0, 1)
    dev = figures.get(ref, {}).get("device") if ref else "unavailable"
    emit("runtimes", figures, device=dev)


if __name__ == "__main__":
    main()
