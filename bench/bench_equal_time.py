"""Equal-time convergence of the integrators against the references in tests/refs, all in
one run: each integrator renders each scene for the same wall time T (its program built by
a short warm-up render first; Metropolis bootstraps count in T).

    python bench/bench_equal_time.py [--time 60] [--scenes cbox cbox-spheres ajar slit glass-enclosed]
                                     [--integrators path bdpt pssmlt mmlt mlt] [--seed 1]

Figures (one JSON object on stdout), per scene and integrator: spp (mutations per pixel for
the Metropolis ones), relMSE (compare.py's: mean of (x - r)^2 / (r^2 + 1e-2)) and image-mean
bias against the reference (mlt: mutations/s and, per mutation kind, its acceptance and its share of
the proposed and of the accepted moves); per scene, ratio_<a>_over_<b> = relMSE(a) / relMSE(b) for every
pair (> 1: b wins at equal time). An integrator name may carry settings after '+': a name
alone is a boolean set to true (`path+manifold_nee`, `bdpt+manifold_nee`: with manifold
next-event estimation), `name=value` a number (`mlt+manifold_walk+p_manifold=0.4`)."""
from __future__ import annotations

import argparse
import itertools
import os

from common import REPO, emit, log  # noqa: F401  (puts the repo on sys.path)

import numpy as np

import mltcl  # noqa: E402
from mltcl.imageio import read_image  # noqa: E402
from mltcl.device import select_device  # noqa: E402


def relmse(x, r):
    x = np.where(np.isfinite(x), x, 0.0)
    return float(np.mean((x - r) ** 2 / (r * r + 1e-2)))


def setting(flag: str):
    """(name, value) of one '+' flag of a contestant: `name` is true, `name=value` a number."""
    name, eq, value = flag.partition("=")
    if not eq:
        return name, True
    return name, float(value) if any(c in value for c in ".eE") else int(value)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--time", type=float, default=60.0)
    ap.add_argument("--scenes", nargs="*", default=["cbox", "cbox-spheres", "ajar", "slit", "glass-enclosed"])
    ap.add_argument("--integrators", nargs="*", default=["path", "bdpt", "pssmlt", "mmlt", "mlt"])
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    dev = select_device()
    figures = {"time_s": a.time}
    for name in a.scenes:
        scene = mltcl.load_scene(os.path.join(REPO, "scenes", name + ".xml"))
        ref = np.asarray(read_image(os.path.join(REPO, "tests", "refs", name + ".exr")), np.float64)[..., :3]
        out = {}
        for integ in a.integrators:
            name_, *flags = integ.split("+")
            kw = dict(setting(f) for f in flags)
            mltcl.render(scene, integrator=name_, spp=1, seed=0, device=dev, **kw)      # build the program
            res = mltcl.render(scene, integrator=name_, time=a.time, seed=a.seed, device=dev, return_result=True,
                               **kw)
            img = np.asarray(res.image, np.float64)
            out[integ] = {"spp": res.stats["spp"], "seconds": res.stats["seconds"],
                          "relmse": relmse(img, ref), "bias": float(img.mean() / ref.mean() - 1.0)}
            if "mutation_kinds" in res.stats:         # mlt: mutations/s and acceptance per kind
                out[integ]["mutations_per_s"] = res.stats["mutations_per_s"]
                out[integ]["acceptance"] = {k: v["acceptance"] for k, v in res.stats["mutation_kinds"].items()}
                acc = sum(v["accepted"] for v in res.stats["mutation_kinds"].values())
                out[integ]["share_of_accepted"] = {k: v["accepted"] / max(acc, 1)
                                                   for k, v in res.stats["mutation_kinds"].items()}
                out[integ]["share_of_proposed"] = {k: v["proposed"] / max(res.stats["mutations"], 1)
                                                   for k, v in res.stats["mutation_kinds"].items()}
            log(name, integ, out[integ])
        for x, y in itertools.permutations(a.integrators, 2):
            out[f"ratio_{x}_over_{y}"] = out[x]["relmse"] / max(out[y]["relmse"], 1e-30)
        figures[name] = out
    emit("equal_time", figures, device=dev.description)


if __name__ == "__main__":
    main()
