#!/usr/bin/env python3
"""Render a reference image of a scene with Mitsuba 3 (llvm_ad_rgb path tracer, or the
integrator --integrator names, e.g. ptracer, with the scene's max_depth) and estimate its own
relMSE from two independent halves. Run once; tests do not need Mitsuba.

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \\
        python tests/refs/make_ref.py scenes/glass-ball.xml tests/refs/glass-ball.exr [--spp 16384]

The own relMSE of the average is about a quarter of the halves' relMSE against each other
(relMSE of a difference of two independent halves = 2 x each half's = 4 x the average's)."""
import argparse
import os

import numpy as np


def relmse(x, r):
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("out")
    ap.add_argument("--spp", type=int, default=16384)
    ap.add_argument("--integrator", default=None, help="a Mitsuba integrator type instead of the scene's")
    a = ap.parse_args()
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    scene = mi.load_file(a.scene)
    integrator = scene.integrator()
    if a.integrator:
        props = {"type": a.integrator}
        import xml.etree.ElementTree as ET
        for e in ET.parse(a.scene).getroot().iter("integrator"):
            for p in e.iter("integer"):
                props[p.get("name")] = int(p.get("value"))
        integrator = mi.load_dict(props)
    per = min(a.spp // 2, 1024)
    halves = []
    for h in range(2):
        passes = [np.array(mi.render(scene, integrator=integrator, spp=per, seed=1 + 1000 * h + i), np.float64)[..., :3]
                  for i in range(max(1, a.spp // (2 * per)))]
        halves.append(np.mean(passes, axis=0))
    ref = (0.5 * (halves[0] + halves[1])).astype(np.float32)
    mi.Bitmap(ref).write(a.out)
    own = relmse(halves[0], halves[1]) / 4
    print(f"wrote {a.out}: {ref.shape}, mean {ref.mean((0, 1))}, estimated own relMSE {own:.3g}")


if __name__ == "__main__":
    main()
