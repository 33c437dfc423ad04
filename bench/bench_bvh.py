"""BVH build benchmark: prints one JSON object

    {"bench": "bvh_build", "commit": ..., "device": "host", "figures": {"10k": {...}, ...}}

Per soup size (10k, 100k, 1M triangles scattered over a bumpy sphere): build_s (binned SAH,
best of 3 below 1M), mtris_per_s, sah_cost (binary: traversal 1 + intersection 1 per
primitive, relative to the root area), depth, nodes; then the 8-wide collapse and leaf
blocking: collapse_s, wide_nodes, sah_cost_wide8 (1 per wide node visit + 1 per 4-primitive
block), wide_stack_need.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from mltcl.accel import build_bvh, triangle_bounds  # noqa: E402
from mltcl.accel.wide import TRI_BLOCK, collapse_bvh, leaf_blocks, wide_sah_cost  # noqa: E402


def _commit():
    try:
        r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                           timeout=10, cwd=os.path.dirname(os.path.abspath(__file__)))
        return r.stdout.strip() or None if r.returncode == 0 else None
    except Exception:
        return None


def sphere_soup(n, seed=0):
    """n small triangles scattered over a bumpy unit sphere (surface-like distribution)."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    p *= (1.0 + 0.1 * np.sin(7 * p[:, :1]) * np.cos(5 * p[:, 1:2]) + 0.01 * rng.random((n, 1)))
    size = 2.0 / np.sqrt(n)
    v0 = p + rng.normal(size=(n, 3)) * size
    v1 = p + rng.normal(size=(n, 3)) * size
    v2 = p + rng.normal(size=(n, 3)) * size
    return triangle_bounds(v0, v1, v2)


def main():
    figures = {}
    for name, n in [("10k", 10_000), ("100k", 100_000), ("1M", 1_000_000)]:
        lo, hi = sphere_soup(n)
        reps = 3 if n <= 100_000 else 1
        best = np.inf
        for _ in range(reps):
            t = time.perf_counter()
            bvh = build_bvh(lo, hi)
            best = min(best, time.perf_counter() - t)
        t = time.perf_counter()
        wide = collapse_bvh(bvh, 8)
        leaf_blocks(bvh, wide, TRI_BLOCK)
        collapse_s = time.perf_counter() - t
        figures[name] = {"tris": n, "build_s": round(best, 4), "mtris_per_s": round(n / best / 1e6, 3),
                         "nodes": bvh.n_nodes, "sah_cost": round(bvh.sah_cost, 3), "depth": bvh.depth,
                         "collapse_s": round(collapse_s, 4), "wide_nodes": wide.n_nodes,
                         "sah_cost_wide8": round(wide_sah_cost(wide), 3), "wide_stack_need": wide.stack_need}
    print(json.dumps({"bench": "bvh_build", "commit": _commit(), "device": "host",
                      "figures": figures}))


if __name__ == "__main__":
    main()
