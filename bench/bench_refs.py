"""Path tracer against the shipped references (tests/refs/*.exr) at fixed spp, next to
Mitsuba 3's own relMSE at the same spp (from ../shared/refs/README.md, copied below).

    python bench/bench_refs.py [--scenes cbox cbox-spheres ajar slit] [--spp 1024 1024 256 256]

Figures: per scene, spp, relMSE, bias of the image mean, the relMSE ratio to Mitsuba's at
that spp (issue 2 asks for <= 1.3 on cbox/cbox-spheres and <= 1.5 on ajar/slit), seconds.
"""
from __future__ import annotations

import argparse
import os
import time

from common import REPO, emit, log

import numpy as np

import mltcl
from mltcl.imageio import read_image

# Mitsuba 3 llvm_ad_rgb path tracer, relMSE against the reference (../shared/refs/README.md)
MITSUBA_RELMSE = {
    "cbox": {64: 0.00428, 256: 0.0011, 1024: 0.000286},
    "cbox-spheres": {64: 0.0454, 256: 0.011, 1024: 0.00285},
    "ajar": {64: 1.26, 256: 0.319, 1024: 0.0809},
    "slit": {64: 62.0, 256: 12.4, 1024: 3.08},
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", nargs="+", default=["cbox", "cbox-spheres", "ajar", "slit"])
    ap.add_argument("--spp", nargs="+", type=int, default=[1024, 1024, 256, 256])
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    from mltcl.device import select_device
    dev = select_device()
    figures = {}
    for name, spp in zip(args.scenes, args.spp):
        ref = read_image(os.path.join(REPO, "tests", "refs", f"{name}.exr"))
        t = time.perf_counter()
        res = mltcl.render(os.path.join(REPO, "scenes", f"{name}.xml"), integrator="path", spp=spp,
                           seed=args.seed, device=dev, return_result=True)
        secs = time.perf_counter() - t
        x = res.image.astype(np.float64)
        rel = float(np.mean((x - ref) ** 2 / (ref.astype(np.float64) ** 2 + 1e-2)))
        fig = {"spp": spp, "relmse": rel, "bias": float(x.mean() / ref.mean() - 1), "seconds": round(secs, 1),
               "samples_per_s": res.stats.get("samples_per_s"), "nonfinite": res.stats.get("nonfinite_samples")}
        m = MITSUBA_RELMSE.get(name, {}).get(spp)
        if m:
            fig["mitsuba_relmse"] = m
            fig["ratio_to_mitsuba"] = rel / m
        figures[name] = fig
        log(f"{name}: {fig}")
    emit("refs", figures, device=dev.description)


if __name__ == "__main__":
    main()
