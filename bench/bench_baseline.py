"""Rates of this checkout against an older one, side by side in one run: path-tracer
samples/s and PSSMLT mutations/s (or any integrators' rates) on one scene, each render a
whole `python -m mltcl render --stats` process run from its own tree, the trees alternated
(old, new, old, new ...) over --rounds, medians reported.

    git worktree add /tmp/old 587e344
    python bench/bench_baseline.py --baseline /tmp/old [--scene ajar] [--integrators path pssmlt]
                                   [--spp 64] [--rounds 3]

Figures (one JSON object on stdout): per integrator, `baseline` and `current` medians of the
rate the render reports (samples_per_s for path and bdpt, mutations_per_s for the Metropolis
integrators: chain mutations only, bootstrap excluded), all rounds, and `ratio` = current /
baseline; `ratio_pssmlt_over_path` = pssmlt's ratio / path's (>= 1: PSSMLT's rate rose at
least as much as the path tracer's, issue 7's done-when). Each tree renders once at 1 spp
first, so that both programs are built before anything is timed.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

from common import REPO, emit, log  # noqa: F401  (puts the repo on sys.path)

import numpy as np

RATE_KEYS = ("samples_per_s", "mutations_per_s")


def render_rate(tree: str, scene: str, integrator: str, spp: int, out_dir: str) -> float:
    """The rate a render from `tree` reports in its statistics."""
    out = os.path.join(out_dir, f"{os.path.basename(tree.rstrip('/'))}-{integrator}.exr")
    env = dict(os.environ, PYTHONPATH=tree)
    env.pop("PYTHONSAFEPATH", None)
    env.pop("MLTCL_KERNELS_DIR", None)
    cmd = [sys.executable, "-m", "mltcl", "render", scene, "--integrator", integrator, "--spp", str(spp),
           "--seed", "1", "-o", out, "--stats", "-q"]
    subprocess.run(cmd, cwd=tree, env=env, check=True, stdout=subprocess.DEVNULL)
    with open(out + ".json") as f:
        st = json.load(f)
    for k in RATE_KEYS:
        if st.get(k):
            return float(st[k])
    raise RuntimeError(f"{tree}: no rate in the statistics of {integrator}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", required=True, help="an older checkout (e.g. a git worktree)")
    ap.add_argument("--scene", default="ajar")
    ap.add_argument("--integrators", nargs="*", default=["path", "pssmlt"])
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    trees = {"baseline": os.path.abspath(a.baseline), "current": REPO}
    scene_rel = os.path.join("scenes", a.scene + ".xml")
    rates = {i: {t: [] for t in trees} for i in a.integrators}
    with tempfile.TemporaryDirectory() as tmp:
        for integ in a.integrators:
            for name, tree in trees.items():         # build both programs first
                render_rate(tree, os.path.join(tree, scene_rel), integ, 1, tmp)
        for r in range(a.rounds):
            for integ in a.integrators:
                for name, tree in trees.items():
                    rates[integ][name].append(render_rate(tree, os.path.join(tree, scene_rel), integ, a.spp, tmp))
                log(r, integ, {k: round(v[-1]) for k, v in rates[integ].items()})
    figures = {"scene": a.scene, "spp": a.spp, "rounds": a.rounds, "baseline": trees["baseline"]}
    for integ, by in rates.items():
        med = {k: float(np.median(v)) for k, v in by.items()}
        figures[integ] = {"baseline": med["baseline"], "current": med["current"],
                          "all": by, "ratio": med["current"] / med["baseline"]}
    if "path" in rates and "pssmlt" in rates:
        figures["ratio_pssmlt_over_path"] = figures["pssmlt"]["ratio"] / figures["path"]["ratio"]
    emit("baseline", figures)


if __name__ == "__main__":
    main()
