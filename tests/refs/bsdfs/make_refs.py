#!/usr/bin/env python3
"""Render the Mitsuba 3 references of the BSDF image tests (tests/image/test_bsdfs_vs_mitsuba.py):
tests/data/scenes/bsdfs/<name>.xml -> tests/refs/bsdfs/<name>.exr (llvm_ad_rgb, the scene's
path tracer, --spp samples) and <name>.json: Mitsuba's own relMSE and image-mean bias
against that reference at --noise-spp samples, averaged over --noise-runs independent
renders (the noise floor the test's relMSE bound is a multiple of).

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
        python tests/refs/bsdfs/make_refs.py [--spp 8192] [--noise-spp 64] [name ...]

The image tests do not need Mitsuba."""
import argparse
import glob
import json
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.join(HERE, "..", "..", "data", "scenes", "bsdfs")
SHARED = ("box",)   # included by the scenes, not scenes themselves


def relmse(x, r):
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=8192)
    ap.add_argument("--noise-spp", type=int, default=64)
    ap.add_argument("--noise-runs", type=int, default=4)
    ap.add_argument("names", nargs="*")
    a = ap.parse_args()
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    names = a.names or sorted(n for n in (os.path.splitext(os.path.basename(p))[0]
                                          for p in glob.glob(os.path.join(SCENES, "*.xml"))) if n not in SHARED)
    for name in names:
        scene = mi.load_file(os.path.join(SCENES, name + ".xml"))
        per = min(a.spp, 1024)
        runs = (a.spp + per - 1) // per
        ref = sum(np.array(mi.render(scene, spp=per, seed=1 + i), np.float64)[..., :3] for i in range(runs)) / runs
        mi.Bitmap(ref.astype(np.float32)).write(os.path.join(HERE, name + ".exr"))
        errs, biases = [], []
        for k in range(a.noise_runs):
            x = np.array(mi.render(scene, spp=a.noise_spp, seed=100003 + k), np.float64)[..., :3]
            errs.append(relmse(x, ref))
            biases.append(x.mean() / ref.mean() - 1.0)
        info = {"mitsuba": mi.__version__, "variant": "llvm_ad_rgb", "ref_spp": a.spp,
                "noise_spp": a.noise_spp, "noise_runs": a.noise_runs,
                "relmse": float(np.mean(errs)), "relmse_runs": [round(e, 6) for e in errs],
                "bias_runs": [round(b, 5) for b in biases]}
        with open(os.path.join(HERE, name + ".json"), "w") as fh:
            json.dump(info, fh, indent=1)
        print(f"{name}: mean {ref.mean():.5f}; Mitsuba {a.noise_spp} spp relMSE {info['relmse']:.5f} "
              f"(runs {info['relmse_runs']}), bias {info['bias_runs']}", flush=True)


if __name__ == "__main__":
    main()
