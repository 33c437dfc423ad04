"""Metropolis benchmarks: mutations/s of the device engine, and equal-time convergence of
pssmlt against the path tracer (relMSE against tests/refs/*.exr), all in one run.

    python bench/bench_mlt.py [--time 60] [--scenes cbox ajar] [--no-mitsuba]

Figures (one JSON object on stdout):
  mutations      PSSMLT mutations/s on cbox (4 launches after a warm-up), acceptance
  <scene>        for each scene: path and pssmlt rendered for the same wall time T
                 (bootstrap included in pssmlt's time), their relMSE and image-mean bias
                 against the reference, and ratio_path_over_pssmlt = relMSE(path) /
                 relMSE(pssmlt) (> 1: MLT wins)
  mitsuba_<scene> when mitsuba imports: Mitsuba 3's path tracer for about the same time
                 (its samples/s measured first, then one render at the spp that fits in T),
                 its relMSE and ratio_mitsuba_over_pssmlt
"""
from __future__ import annotations

import argparse
import os
import time

from common import REPO, emit, log  # noqa: F401  (puts the repo on sys.path)

import numpy as np

LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
if os.path.exists(LLVM):
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", LLVM)

import mltcl  # noqa: E402
from mltcl.imageio import read_image  # noqa: E402
from mltcl.render import RenderContext  # noqa: E402


def relmse(x, r):
    x = np.where(np.isfinite(x), x, 0.0)
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def bias(x, r):
    return float(np.mean(x) / np.mean(r) - 1.0)


def bench_mutations(dev):
    from mltcl.device.kernel_args import PSSMLT_TARGET
    from mltcl.integrators.spec import RR_DEPTH
    from mltcl.integrators import primary_sample
    from mltcl.integrators.chain_setup import pss_steps
    from mltcl.integrators.pssmlt import SPEC, PssmltSettings, pss_dims
    scene = mltcl.load_scene(os.path.join(REPO, "scenes", "cbox.xml"))
    ctx = RenderContext(scene, dev)
    prg = ctx.program("integrators/pssmlt.cl")
    n_dims = pss_dims(8)
    chains = SPEC.choose(PssmltSettings(), dev).chains
    target = PSSMLT_TARGET.bind(scene=ctx.scene_args, max_depth=8, rr_depth=RR_DEPTH.default)
    eng = primary_sample.PrimarySampleChains(dev, prg, target, n_dims, pss_steps(PssmltSettings(), n_dims, 256, 256),
                               chains, seed=0)
    eng.bootstrap(1 << 17)
    eng.init_chains()
    eng.run(8, 0.3)
    eng.stats.mutations, eng.stats.seconds = 0, 0.0
    for _ in range(4):
        eng.run(32, 0.3)
    eng.counters()
    st = eng.stats.as_dict()
    return {"scene": "cbox", "chains": chains, "mutations_per_s": round(st["mutations_per_s"], 1),
            "acceptance": round(st["acceptance"], 4), "zero_fraction": round(st["zero_fraction"], 4),
            "note": "includes reading the splat records back to the host"}


def bench_equal_time(dev, name, seconds, seed=0):
    path = os.path.join(REPO, "scenes", f"{name}.xml")
    ref = read_image(os.path.join(REPO, "tests", "refs", f"{name}.exr"))
    scene = mltcl.load_scene(path)
    out = {"seconds": seconds}
    mltcl.render(scene, integrator="path", spp=1, device=dev)            # warm the kernels
    mltcl.render(scene, integrator="pssmlt", spp=1, device=dev, chains=256, bootstrap=4096)
    for integ in ("path", "pssmlt"):
        t = time.perf_counter()
        res = mltcl.render(scene, integrator=integ, time=seconds, seed=seed, device=dev, return_result=True)
        wall = time.perf_counter() - t
        st = res.stats
        out[integ] = {"relmse": relmse(res.image, ref), "bias": bias(res.image, ref), "wall_s": round(wall, 2),
                      "spp": st.get("spp")}
        if integ == "pssmlt":
            out[integ].update({k: st.get(k) for k in ("mutations_per_s", "acceptance", "acceptance_small",
                                                        "acceptance_large", "zero_fraction", "b", "b_bootstrap_se",
                                                        "chains")})
        else:
            out[integ]["samples_per_s"] = st.get("samples_per_s")
        log(f"{name} {integ}: relMSE {out[integ]['relmse']:.4g}, bias {out[integ]['bias']:+.4f}")
    out["ratio_path_over_pssmlt"] = out["path"]["relmse"] / out["pssmlt"]["relmse"]
    return out, ref


def bench_mitsuba(name, seconds, ref):
    try:
        import mitsuba as mi
    except Exception as e:
        return {"skipped": f"mitsuba not importable: {e}"}
    try:
        mi.set_variant("llvm_ad_rgb" if os.environ.get("DRJIT_LIBLLVM_PATH") else "scalar_rgb")
    except Exception:
        mi.set_variant("scalar_rgb")
    scene = mi.load_file(os.path.join(REPO, "scenes", f"{name}.xml"))
    w, h = scene.sensors()[0].film().crop_size()
    np.asarray(mi.render(scene, spp=4, seed=0))                              # JIT warm-up
    t = time.perf_counter()
    np.asarray(mi.render(scene, spp=16, seed=1))
    rate = w * h * 16 / (time.perf_counter() - t)
    spp = max(1, int(rate * seconds / (w * h)))
    t = time.perf_counter()
    img = np.asarray(mi.render(scene, spp=spp, seed=2))[:, :, :3]
    secs = time.perf_counter() - t
    return {"variant": mi.variant(), "spp": spp, "seconds": round(secs, 2),
            "samples_per_s": round(w * h * spp / secs, 1), "relmse": relmse(img, ref), "bias": bias(img, ref)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--time", type=float, default=60.0, help="seconds per integrator per scene")
    ap.add_argument("--scenes", nargs="+", default=["cbox", "ajar"])
    ap.add_argument("--no-mitsuba", action="store_true")
    ap.add_argument("--device", default=None)
    args = ap.parse_args()
    from mltcl.device import select_device
    dev = select_device(args.device)
    figures = {}
    log("mutations/s ...")
    figures["mutations"] = bench_mutations(dev)
    for name in args.scenes:
        log(f"equal time {args.time:g} s: {name} ...")
        figures[name], ref = bench_equal_time(dev, name, args.time)
        if not args.no_mitsuba:
            m = bench_mitsuba(name, args.time, ref)
            if "relmse" in m:
                m["ratio_mitsuba_over_pssmlt"] = m["relmse"] / figures[name]["pssmlt"]["relmse"]
            figures[f"mitsuba_{name}"] = m
    emit("mlt", figures, device=dev.description)


if __name__ == "__main__":
    main()
