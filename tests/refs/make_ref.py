#!/usr/bin/env python3
"""Render a reference image of a scene with Mitsuba 3 (llvm_ad_rgb path tracer, or the
integrator --integrator names, e.g. ptracer, with the scene's max_depth) and estimate its own
relMSE from two independent halves. Run once; tests do not need Mitsuba.

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \\
        python tests/refs/make_ref.py scenes/glass-ball.xml tests/refs/glass-ball.exr [--spp 16384]

The own relMSE of the average is about a quarter of the halves' relMSE against each other
(relMSE of a difference of two independent halves = 2 x each half's = 4 x the average's).

To refine a reference, render more samples with seeds the first render did not use
(--seed-base) and average them with it in proportion to the sample counts (--add REF.exr:SPP);
--passes DIR keeps every pass of up to 1024 spp there as it finishes, and a rerun with the
same DIR, scene and seeds takes the passes already done from it."""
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
    ap.add_argument("--seed-base", type=int, default=1, help="pass i of half h uses seed SEED_BASE + 1000 h + i")
    ap.add_argument("--passes", default=None, help="a folder keeping each finished pass (a rerun resumes)")
    ap.add_argument("--add", default=None, help="REF.exr:SPP, an earlier reference averaged in by sample count")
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
    if a.passes:
        os.makedirs(a.passes, exist_ok=True)

    def one_pass(seed):
        path = os.path.join(a.passes, f"{os.path.basename(a.scene)}-{a.integrator or 'scene'}-{per}-{seed}.npy") \
            if a.passes else None
        if path and os.path.exists(path):
            return np.load(path)
        img = np.array(mi.render(scene, integrator=integrator, spp=per, seed=seed), np.float64)[..., :3]
        if path:
            np.save(path + ".part.npy", img)
            os.replace(path + ".part.npy", path)
        return img

    halves = []
    for h in range(2):
        passes = [one_pass(a.seed_base + 1000 * h + i) for i in range(max(1, a.spp // (2 * per)))]
        halves.append(np.mean(passes, axis=0))
    ref = 0.5 * (halves[0] + halves[1])
    own = relmse(halves[0], halves[1]) / 4
    spp = 2 * per * max(1, a.spp // (2 * per))
    if a.add:
        old_path, _, old_spp = a.add.rpartition(":")
        old = np.array(mi.Bitmap(old_path), np.float64)[..., :3]
        ref = (ref * spp + old * int(old_spp)) / (spp + int(old_spp))
        own *= spp / (spp + int(old_spp))      # the same estimator: its variance falls as 1 / spp
        spp += int(old_spp)
    mi.Bitmap(ref.astype(np.float32)).write(a.out)
    print(f"wrote {a.out}: {ref.shape}, {spp} spp, mean {ref.mean((0, 1))}, estimated own relMSE {own:.3g}")


if __name__ == "__main__":
    main()
