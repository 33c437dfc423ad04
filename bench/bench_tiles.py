"""Tile means of independent seeded runs against the references in tests/refs: the check
the Metropolis issues ask for on the shared scenes ("tile means within stated bounds
across independent runs"), too slow for the test suite on ajar and slit.

    python bench/bench_tiles.py [--integrator mmlt] [--scenes ajar slit cbox-spheres]
                                [--runs 4] [--time 20] [--tile 32] [--alpha 0.01]

Per scene: R runs (seeds 1 .. R, each its own bootstrap) of --time seconds. Per tile x
tile block, t = (mean over the runs - reference) / (SD over the runs / sqrt R); the bound
is the two-sided Student-t critical value with R - 1 degrees of freedom at Sidak-corrected
alpha over the tiles. Figures: max |t|, the bound, the tiles past it, each run's image-mean
bias and relMSE, and the largest relative deviation of a tile's replicate mean."""
from __future__ import annotations

import argparse
import os

from common import REPO, emit, log

import numpy as np
from scipy import stats

import mltcl
from mltcl.device import select_device
from mltcl.imageio import read_image


def tile_means(img: np.ndarray, tile: int) -> np.ndarray:
    """Mean over each tile x tile block and the channels (the film cropped to whole tiles)."""
    h, w = (img.shape[0] // tile) * tile, (img.shape[1] // tile) * tile
    a = np.asarray(img[:h, :w, :3], np.float64)
    return a.reshape(h // tile, tile, w // tile, tile, 3).mean((1, 3, 4))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--integrator", default="mmlt")
    ap.add_argument("--scenes", nargs="+", default=["ajar", "slit", "cbox-spheres"])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--time", type=float, default=20.0)
    ap.add_argument("--tile", type=int, default=32)
    ap.add_argument("--alpha", type=float, default=0.01)
    a = ap.parse_args()
    dev = select_device()
    figures = {"integrator": a.integrator, "runs": a.runs, "time_s": a.time, "tile": a.tile, "alpha": a.alpha}
    for name in a.scenes:
        scene = mltcl.load_scene(os.path.join(REPO, "scenes", name + ".xml"))
        ref = np.asarray(read_image(os.path.join(REPO, "tests", "refs", name + ".exr")), np.float64)[..., :3]
        mltcl.render(scene, integrator=a.integrator, spp=1, seed=0, device=dev)       # build the program
        imgs = [np.asarray(mltcl.render(scene, integrator=a.integrator, time=a.time, seed=1 + r, device=dev),
                           np.float64)[..., :3] for r in range(a.runs)]
        tiles = np.array([tile_means(i, a.tile) for i in imgs])
        rt = tile_means(ref, a.tile)
        t = (tiles.mean(0) - rt) / (tiles.std(0, ddof=1) / np.sqrt(a.runs))
        sidak = 1 - (1 - a.alpha) ** (1 / t.size)
        bound = float(stats.t.ppf(1 - sidak / 2, a.runs - 1))
        out = {"tiles": int(t.size), "max_abs_t": float(np.abs(t).max()), "bound": bound,
               "tiles_past_bound": int(np.count_nonzero(np.abs(t) > bound)),
               "max_tile_rel_dev": float(np.abs(tiles.mean(0) / np.maximum(rt, 1e-12) - 1).max()),
               "bias": [float(i.mean() / ref.mean() - 1) for i in imgs],
               "relmse": [float(np.mean((i - ref) ** 2 / (ref * ref + 1e-2))) for i in imgs]}
        log(name, out)
        figures[name] = out
    emit("tiles", figures, device=dev.description)


if __name__ == "__main__":
    main()
