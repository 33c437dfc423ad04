"""Whole-process render time, mltcl's path tracer against Mitsuba 3, alternated in one run:
prints one JSON object

    {"bench": "vs_mitsuba", "commit": ..., "device": ..., "figures": {...}}

After one untimed warm-up render per contestant and scene (so compiled kernels and Python
bytecode are in the caches, as for any second render), each round runs every contestant once, one after the
other, as a fresh process rendering the same scene file at the same spp to a temporary EXR
(so import, scene load, BVH build, kernel cache load, JIT and image write all count):

  mltcl        python -m mltcl render SCENE --spp N (this checkout; BVH width by device)
  mltcl_w2     the same with MLTCL_BVH_WIDTH=2 (the binary BVH)
  mltcl_mega   (--megakernel) the same with --wavefront off: the path megakernel where
               mltcl's default picks the wavefront path tracer (mltcl/integrators/wavefront.py)
  baseline     the same from another checkout given with --baseline DIR (e.g. an exported
               older commit: git archive 587e344 | tar -x -C /tmp/base)
  mitsuba      mi.load_file + mi.render + write, variant llvm_ad_rgb when DRJIT_LIBLLVM_PATH
               is set (this script sets it if Debian's libLLVM 19 is there), else scalar_rgb

figures[scene]: per contestant the median seconds over the rounds and all rounds' times;
``speed_ratio_<name>`` = Mitsuba seconds / <name> seconds (>= 1: as fast as Mitsuba or faster);
``cpu_ratio_<name>`` the same in CPU seconds (user + system, all threads; both renderers
use every core), which a shared machine's load moves much less than wall seconds.
With ``--pssmlt SCENE SPP``: ``figures["pssmlt_<scene>"]``, the mltcl contestants rendering
with ``--integrator pssmlt`` (alternated likewise): whole-process seconds and mutations/s
per pixel (mutations per pixel / the integrator's own seconds, bootstrap included, from
``--stats``).

    python bench/bench_vs_mitsuba.py [--scenes cbox ajar] [--spp 1024 256] [--rounds 3]
                                     [--baseline DIR] [--no-w2] [--megakernel]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

from common import REPO, device_name, emit, log, run_timed, run_timed_cpu

import numpy as np

_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"

MITSUBA_SNIPPET = """
import sys, mitsuba as mi
variant = sys.argv[4]
mi.set_variant(variant)
scene = mi.load_file(sys.argv[1])
img = mi.render(scene, spp=int(sys.argv[2]))
mi.util.write_bitmap(sys.argv[3], img)
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", nargs="+", default=["cbox", "ajar"])
    ap.add_argument("--spp", nargs="+", type=int, default=[1024, 256])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--baseline", default=None, help="another mltcl checkout to time as 'baseline'")
    ap.add_argument("--no-w2", action="store_true", help="skip the binary-BVH contestant")
    ap.add_argument("--megakernel", action="store_true", help="also time mltcl with --wavefront off")
    ap.add_argument("--pssmlt", nargs=2, metavar=("SCENE", "SPP"), default=None,
                    help="also time PSSMLT renders of SCENE at SPP mutations per pixel")
    args = ap.parse_args()
    env = dict(os.environ)
    # the warm-up writes the checkouts' bytecode caches, as an installed package has them
    # (with PYTHONDONTWRITEBYTECODE set, every mltcl process compiled its ~300 modules: ~1 s)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if "DRJIT_LIBLLVM_PATH" not in env and os.path.exists(_LLVM):
        env["DRJIT_LIBLLVM_PATH"] = _LLVM
    variant = env.get("BENCH_MITSUBA_VARIANT") or ("llvm_ad_rgb" if env.get("DRJIT_LIBLLVM_PATH") else "scalar_rgb")
    py = sys.executable
    try:
        subprocess.run([py, "-c", "import mitsuba"], env=env, check=True, capture_output=True)
        have_mi = True
    except subprocess.CalledProcessError:
        have_mi = False
    figures = {"rounds": args.rounds, "mitsuba_variant": variant if have_mi else None}
    with tempfile.TemporaryDirectory(prefix="mltcl_vs_mi_") as tmp:
        out = os.path.join(tmp, "out.exr")
        # name: (checkout, environment, path-render flags)
        contestants = {"mltcl": (REPO, {}, [])}
        if not args.no_w2:
            contestants["mltcl_w2"] = (REPO, {"MLTCL_BVH_WIDTH": "2"}, [])
        if args.megakernel:
            contestants["mltcl_mega"] = (REPO, {}, ["--wavefront", "off"])
        if args.baseline:
            contestants["baseline"] = (os.path.abspath(args.baseline), {}, [])
        # warm-up, not timed: kernel binaries / PoCL work-group functions / Dr.Jit kernels cached
        for name in args.scenes + ([args.pssmlt[0]] if args.pssmlt else []):
            path = os.path.join(REPO, "scenes", f"{name}.xml")
            for k, (root, extra, flags) in contestants.items():
                e = dict(env, **extra)
                e["PYTHONPATH"] = root + os.pathsep + e.get("PYTHONPATH", "")
                run_timed([py, "-m", "mltcl", "render", path, "--spp", "1", "-q", "-o", out, *flags], e)
                if args.pssmlt and name == args.pssmlt[0]:
                    run_timed([py, "-m", "mltcl", "render", path, "--integrator", "pssmlt", "--spp", "1", "-q",
                          "-o", out], e)
            if have_mi:
                run_timed([py, "-c", MITSUBA_SNIPPET, path, "1", out, variant], env)
        for name, spp in zip(args.scenes, args.spp):
            path = os.path.join(REPO, "scenes", f"{name}.xml")
            times = {k: [] for k in contestants}
            cpu = {k: [] for k in contestants}
            if have_mi:
                times["mitsuba"], cpu["mitsuba"] = [], []
            for _ in range(args.rounds):
                for k, (root, extra, flags) in contestants.items():
                    e = dict(env, **extra)
                    e["PYTHONPATH"] = root + os.pathsep + e.get("PYTHONPATH", "")
                    w, c = run_timed_cpu([py, "-m", "mltcl", "render", path, "--spp", str(spp), "-q", "-o", out,
                                          *flags], e)
                    times[k].append(w)
                    cpu[k].append(c)
                if have_mi:
                    w, c = run_timed_cpu([py, "-c", MITSUBA_SNIPPET, path, str(spp), out, variant], env)
                    times["mitsuba"].append(w)
                    cpu["mitsuba"].append(c)
                log(name, {k: round(v[-1], 2) for k, v in times.items()}, "cpu", {k: round(v[-1], 2) for k, v in cpu.items()})
            f = {"spp": spp}
            for k, v in times.items():
                f[k] = {"median_s": round(float(np.median(v)), 3), "all_s": [round(x, 3) for x in v],
                        "cpu_median_s": round(float(np.median(cpu[k])), 3), "cpu_all_s": [round(x, 3) for x in cpu[k]]}
            if have_mi:
                for k in contestants:
                    f[f"speed_ratio_{k}"] = round(f["mitsuba"]["median_s"] / f[k]["median_s"], 3)
                    f[f"cpu_ratio_{k}"] = round(f["mitsuba"]["cpu_median_s"] / f[k]["cpu_median_s"], 3)
            figures[name] = f
        if args.pssmlt:
            name, spp = args.pssmlt[0], int(args.pssmlt[1])
            path = os.path.join(REPO, "scenes", f"{name}.xml")
            secs = {k: [] for k in contestants}
            rates = {k: [] for k in contestants}
            for _ in range(args.rounds):
                for k, (root, extra, _flags) in contestants.items():
                    e = dict(env, **extra)
                    e["PYTHONPATH"] = root + os.pathsep + e.get("PYTHONPATH", "")
                    secs[k].append(run_timed([py, "-m", "mltcl", "render", path, "--integrator", "pssmlt",
                                         "--spp", str(spp), "-q", "--stats", "-o", out], e))
                    with open(out + ".json") as fh:
                        st = json.load(fh)
                    rates[k].append(st["mutations_per_pixel"] / st["seconds"])
                log("pssmlt", name, {k: round(v[-1], 2) for k, v in secs.items()})
            f = {"spp": spp}
            for k in contestants:
                f[k] = {"median_s": round(float(np.median(secs[k])), 3), "all_s": [round(x, 3) for x in secs[k]],
                        "mutations_per_s_per_pixel": round(float(np.median(rates[k])), 3)}
            figures[f"pssmlt_{name}"] = f
    emit("vs_mitsuba", figures, device=device_name())


if __name__ == "__main__":
    main()
