"""BVH build benchmark: prints one JSON object (see the task brief for the schema)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from mltcl.accel import build_bvh, triangle_bounds  # noqa: E402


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
        figures[name] = {"tris": n, "build_s": round(best, 4), "nodes": bvh.n_nodes,
                         "sah_cost": round(bvh.sah_cost, 3), "depth": bvh.depth}
    print(json.dumps({"bench": "bvh_build", "commit": _commit(), "device": "host",
                      "figures": figures}))


if __name__ == "__main__":
    main()
