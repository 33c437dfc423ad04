#!/usr/bin/env python3
"""Render the Mitsuba 3 references tests/refs/features/<scene>.exr of the feature scenes
tests/data/scenes/features/*.xml (llvm_ad_rgb, path tracer as set in each scene).

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
        python tests/refs/features/make_refs.py [--spp 16384] [--noise-spp 256] [scene ...]

--noise-spp N also renders an independent N-spp Mitsuba image per scene and prints its
relMSE against the reference (the noise floor the image test's relMSE bound is set from).
The image test does not need Mitsuba."""
import argparse
import glob
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.join(HERE, "..", "..", "data", "scenes", "features")


def relmse(x, r):
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=16384)
    ap.add_argument("--noise-spp", type=int, default=0)
    ap.add_argument("scenes", nargs="*")
    a = ap.parse_args()
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    names = a.scenes or sorted(os.path.splitext(os.path.basename(p))[0]
                               for p in glob.glob(os.path.join(SCENES, "*.xml")))
    for name in names:
        scene = mi.load_file(os.path.join(SCENES, name + ".xml"))
        per = min(a.spp, 2048)
        acc = None
        for i in range((a.spp + per - 1) // per):
            img = np.array(mi.render(scene, spp=per, seed=1 + i), np.float64)[..., :3]
            acc = img if acc is None else acc + img
        ref = (acc / ((a.spp + per - 1) // per)).astype(np.float32)
        out = os.path.join(HERE, name + ".exr")
        mi.Bitmap(ref).write(out)
        msg = f"{name}: {ref.shape[1]}x{ref.shape[0]}, {a.spp} spp, mean {ref.mean():.5f}"
        if a.noise_spp:
            x = np.array(mi.render(scene, spp=a.noise_spp, seed=100003), np.float64)[..., :3]
            msg += f"; Mitsuba {a.noise_spp} spp: relMSE {relmse(x, ref):.5f}, bias {x.mean() / ref.mean() - 1:+.5f}"
        print(msg, flush=True)


if __name__ == "__main__":
    main()
