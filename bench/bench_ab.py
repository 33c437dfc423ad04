"""A/B two kernel trees in one process (for measuring one hot-path change at a time):
prints one JSON object

    {"bench": "ab", "commit": ..., "device": ..., "figures": {...}}

    python bench/bench_ab.py A_KERNELS_DIR [B_KERNELS_DIR] [--scene cbox] [--spp 16] [--rounds 5]
                             [--integrator path|bdpt]

A and B are kernels/ folders (B defaults to this checkout's; export an older one with
``git archive HEAD kernels | tar -x -C /tmp/a``). The scene is compiled once per tree (same
host code), both programs are built, then path-tracer launches alternate A, B, A, B ... for
``rounds`` rounds (``--integrator bdpt``: BDPT launches instead); figures: median samples/s of each, the ratio B / A, and whether the two
images are bitwise equal at the same seed (a pure speed change must keep them equal).
``ratio_cpu_a_over_b``: the same comparison in CPU seconds per sample (the process's, all
threads), which a shared machine's load moves much less than wall time (on a CPU device).
"""
from __future__ import annotations

import argparse
import os
import resource
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import REPO, device_name, emit, log  # noqa: E402

import numpy as np  # noqa: E402

from mltcl.device import select_device  # noqa: E402
from mltcl.integrators import bdpt, path as path_integrator  # noqa: E402
from mltcl.render import RenderContext  # noqa: E402
from mltcl.scene import load_scene  # noqa: E402


def _cpu_s() -> float:
    """CPU seconds of this process so far (all threads: the OpenCL runtime's workers)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a")
    ap.add_argument("b", nargs="?", default=os.path.join(REPO, "kernels"))
    ap.add_argument("--scene", default="cbox")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--max-depth", type=int, default=None)
    ap.add_argument("--integrator", choices=("path", "bdpt"), default="path")
    args = ap.parse_args()
    dev = select_device()
    path = args.scene if os.path.exists(args.scene) else os.path.join(REPO, "scenes", f"{args.scene}.xml")
    scene = load_scene(path)
    md = scene.defaults.max_depth if args.max_depth is None else args.max_depth
    integ = bdpt if args.integrator == "bdpt" else path_integrator
    settings = bdpt.BdptSettings if args.integrator == "bdpt" else path_integrator.PathSettings
    run = bdpt.run_bdpt if args.integrator == "bdpt" else path_integrator.run_path
    ctxs = {}
    for name, kdir in (("a", args.a), ("b", args.b)):
        os.environ["MLTCL_KERNELS_DIR"] = os.path.abspath(kdir)
        ctx = RenderContext(scene, dev)
        ctx.program(integ.ENTRY)                # build now, from this tree
        ctxs[name] = ctx
    os.environ.pop("MLTCL_KERNELS_DIR", None)
    rates = {"a": [], "b": []}
    cpu = {"a": [], "b": []}
    images = {}
    for r in range(args.rounds + 1):
        for name, ctx in ctxs.items():
            c0 = _cpu_s()
            res = run(ctx, settings(spp=args.spp if r else 1, seed=7, max_depth=md, rr_depth=5))
            if r:   # round 0 is the warm-up
                rates[name].append(res.stats["samples_per_s"])
                cpu[name].append((_cpu_s() - c0) / (res.stats["samples_per_s"] * res.stats["seconds"]) * 1e6)
                images[name] = res.image
        if r:
            log(r, {k: round(v[-1]) for k, v in rates.items()})
    fa, fb = float(np.median(rates["a"])), float(np.median(rates["b"]))
    figures = {"integrator": args.integrator, "scene": args.scene, "spp": args.spp, "max_depth": md, "rounds": args.rounds,
               "a": os.path.abspath(args.a), "b": os.path.abspath(args.b),
               "a_samples_per_s": round(fa, 1), "b_samples_per_s": round(fb, 1),
               "ratio_b_over_a": round(fb / fa, 4),
               "a_cpu_us_per_sample": round(float(np.median(cpu["a"])), 4),
               "b_cpu_us_per_sample": round(float(np.median(cpu["b"])), 4),
               "ratio_cpu_a_over_b": round(float(np.median(cpu["a"]) / np.median(cpu["b"])), 4),
               "images_equal": bool(np.array_equal(images["a"], images["b"])),
               "max_abs_diff": float(np.max(np.abs(images["a"] - images["b"])))}
    emit("ab", figures, device=device_name(dev))


if __name__ == "__main__":
    main()
