#!/usr/bin/env python3
"""Generate tests/refs/materials.exr: Mitsuba 3 (llvm_ad_rgb, path tracer) render of
tests/data/scenes/materials.xml (rough gold GGX, rough copper Beckmann, red plastic in
the Cornell box, 128 x 128, max_depth 8). Run once; the image test does not need Mitsuba.

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
        python tests/refs/make_materials_ref.py [--spp 8192] [--noise-spp 64]

With --noise-spp N it also renders an independent N-spp Mitsuba image and prints its
relMSE against the reference (the noise floor the image test's relMSE bound is set from)."""
import argparse
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "data", "scenes", "materials.xml")
OUT = os.path.join(HERE, "materials.exr")


def relmse(x, r):
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=8192)
    ap.add_argument("--noise-spp", type=int, default=0)
    ap.add_argument("--out", default=OUT)
    a = ap.parse_args()
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    scene = mi.load_file(SCENE)
    passes, per = [], min(a.spp, 1024)
    for i in range((a.spp + per - 1) // per):
        passes.append(np.array(mi.render(scene, spp=per, seed=1 + i), np.float64))
    ref = np.mean(passes, axis=0)[..., :3].astype(np.float32)
    mi.Bitmap(ref).write(a.out)
    print(f"wrote {a.out}: {ref.shape}, mean {ref.mean():.5f}")
    if a.noise_spp:
        x = np.array(mi.render(scene, spp=a.noise_spp, seed=100003), np.float64)[..., :3]
        print(f"Mitsuba {a.noise_spp} spp: relMSE {relmse(x, ref):.5f}, bias {x.mean() / ref.mean() - 1:+.5f}")


if __name__ == "__main__":
    main()
