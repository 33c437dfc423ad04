"""Rates of this checkout against an older one, side by side in one run: path-tracer
samples/s and PSSMLT mutations/s (or any integrators' rates) on one scene, each render a
whole `python -m mltcl render --stats` process run from its own tree, the trees alternated
(old, new, old, new ...) over --rounds, medians reported.

    git worktree add /tmp/old 587e344
    python bench/bench_baseline.py --baseline /tmp/old [--scene ajar] [--integrators path pssmlt]
                                   [--spp 64] [--rounds 3] [--concurrent]

--concurrent runs each round's two renders at the same time instead (for a machine shared
with other work: both see the same load).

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


def start_render(tree: str, scene: str, integrator: str, spp: int, out_dir: str):
    """(the render process from `tree`, its output image path)."""
    out = os.path.join(out_dir, f"{os.path.basename(tree.rstrip('/'))}-{integrator}.exr")
    env = dict(os.environ, PYTHONPATH=tree)
    env.pop("PYTHONSAFEPATH", None)
    env.pop("MLTCL_KERNELS_DIR", None)
    cmd = [sys.executable, "-m", "mltcl", "render", scene, "--integrator", integrator, "--spp", str(spp),
           "--seed", "1", "-o", out, "--stats", "-q"]
    return subprocess.Popen(cmd, cwd=tree, env=env, stdout=subprocess.DEVNULL), out


def finish_render(proc, out: str) -> float:
    """The rate the render of `proc` reports in its statistics."""
    if proc.wait() != 0:
        raise RuntimeError(f"{proc.args}: exit status {proc.returncode}")
    with open(out + ".json") as f:
        st = json.load(f)
    for k in RATE_KEYS:
        if st.get(k):
            return float(st[k])
    raise RuntimeError(f"{out}: no rate in the statistics")


def render_rates(trees: dict, scene_rel: str, integrator: str, spp: int, out_dir: str, concurrent: bool) -> dict:
    """{tree name: rate} of one render from each tree, one after the other or all at once."""
    if not concurrent:
        return {n: finish_render(*start_render(t, os.path.join(t, scene_rel), integrator, spp, out_dir))
                for n, t in trees.items()}
    procs = {n: start_render(t, os.path.join(t, scene_rel), integrator, spp, out_dir) for n, t in trees.items()}
    return {n: finish_render(*p) for n, p in procs.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", required=True, help="an older checkout (e.g. a git worktree)")
    ap.add_argument("--scene", default="ajar")
    ap.add_argument("--integrators", nargs="*", default=["path", "pssmlt"])
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--concurrent", action="store_true",
                    help="run each round's renders of the two trees at the same time (on a machine shared "
                         "with other work both then see the same load; each has half of the machine)")
    a = ap.parse_args()
    trees = {"baseline": os.path.abspath(a.baseline), "current": REPO}
    scene_rel = os.path.join("scenes", a.scene + ".xml")
    rates = {i: {t: [] for t in trees} for i in a.integrators}
    with tempfile.TemporaryDirectory() as tmp:
        for integ in a.integrators:                  # build both programs first
            render_rates(trees, scene_rel, integ, 1, tmp, concurrent=False)
        for r in range(a.rounds):
            for integ in a.integrators:
                for name, rate in render_rates(trees, scene_rel, integ, a.spp, tmp, a.concurrent).items():
                    rates[integ][name].append(rate)
                log(r, integ, {k: round(v[-1]) for k, v in rates[integ].items()})
    figures = {"scene": a.scene, "spp": a.spp, "rounds": a.rounds, "concurrent": a.concurrent,
               "baseline": trees["baseline"]}
    for integ, by in rates.items():
        med = {k: float(np.median(v)) for k, v in by.items()}
        figures[integ] = {"baseline": med["baseline"], "current": med["current"],
                          "all": by, "ratio": med["current"] / med["baseline"]}
    if "path" in rates and "pssmlt" in rates:
        figures["ratio_pssmlt_over_path"] = figures["pssmlt"]["ratio"] / figures["path"]["ratio"]
    emit("baseline", figures)


if __name__ == "__main__":
    main()
