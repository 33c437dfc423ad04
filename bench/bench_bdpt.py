"""BDPT benchmarks: samples/s, and equal-time convergence of bdpt against the path tracer
(relMSE against the references in tests/refs), all in one run, alternated.

    python bench/bench_bdpt.py [--time 60] [--scenes cbox cbox-spheres ajar slit]

Figures (one JSON object on stdout), per scene: path and bdpt rendered for the same wall
time T (kernel build excluded: each program is built by a short warm-up render first),
their samples/s, spp reached, relMSE and image-mean bias against the reference, and
ratio_path_over_bdpt = relMSE(path) / relMSE(bdpt) (> 1: BDPT wins at equal time)."""
from __future__ import annotations

import argparse
import os

from common import REPO, emit, log  # noqa: F401  (puts the repo on sys.path)

import numpy as np

import mltcl  # noqa: E402
from mltcl.imageio import read_image  # noqa: E402
from mltcl.device import select_device  # noqa: E402


def relmse(x, r):
    x = np.where(np.isfinite(x), x, 0.0)
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--time", type=float, default=60.0)
    ap.add_argument("--scenes", nargs="*", default=["cbox", "cbox-spheres", "ajar", "slit"])
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    dev = select_device()
    figures = {"time_s": a.time}
    for name in a.scenes:
        scene = mltcl.load_scene(os.path.join(REPO, "scenes", name + ".xml"))
        ref = np.asarray(read_image(os.path.join(REPO, "tests", "refs", name + ".exr")), np.float64)[..., :3]
        out = {}
        for integ in ("path", "bdpt"):
            mltcl.render(scene, integrator=integ, spp=1, seed=0, device=dev)      # build the program
            res = mltcl.render(scene, integrator=integ, time=a.time, seed=a.seed, device=dev, return_result=True)
            img = np.asarray(res.image, np.float64)
            out[integ] = {"spp": res.stats["spp"], "samples_per_s": res.stats["samples_per_s"],
                          "relmse": relmse(img, ref), "bias": float(img.mean() / ref.mean() - 1.0)}
            log(name, integ, out[integ])
        out["ratio_path_over_bdpt"] = out["path"]["relmse"] / max(out["bdpt"]["relmse"], 1e-30)
        figures[name] = out
    emit("bdpt", figures, device=dev.description)


if __name__ == "__main__":
    main()
