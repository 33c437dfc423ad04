"""Embree 4 (the ``embreex`` binding, a bench-only dependency) tracing the ray sets of
bench_traverse.py through the same triangles: closest hit (``INTERSECT``) or any hit
(``OCCLUDED``), rays given as (origin, direction, tmax) with tmin 0, as the mltcl test
kernel takes them.

embreex's ``run`` loops over the rays holding the GIL, so threads do not run it in
parallel: ``EmbreeWorkers`` forks one process per core (the OpenCL device's compute units),
each with its own Embree scene of the triangles and a slice of every ray set; a trace
starts all of them together (a barrier) and takes the wall time from the first start to
the last finish. The rays reach the workers by fork, not by pickling."""
from __future__ import annotations

import multiprocessing as mp
import time

import numpy as np

_SHARED = {}          # set before the fork: triangles and ray sets


def available():
    """None when embreex imports, else the reason it does not."""
    try:
        import embreex.rtcore_scene  # noqa: F401
        import embreex.mesh_construction  # noqa: F401
        return None
    except Exception as e:  # noqa: BLE001 - any import failure means "not measured"
        return f"embreex not importable ({e}); pip install embreex"


def _worker(i, n_workers, barrier, conn):
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, _SHARED["tris"])
    parts = {}
    for kind, (rays, any_hit) in _SHARED["kinds"].items():
        lo, hi = len(rays) * i // n_workers, len(rays) * (i + 1) // n_workers
        r = rays[lo:hi]
        parts[kind] = (np.ascontiguousarray(r[:, :3]), np.ascontiguousarray(r[:, 3:6]),
                       np.ascontiguousarray(r[:, 6]), "OCCLUDED" if any_hit else "INTERSECT")
    conn.send("ready")
    while True:
        kind = conn.recv()
        if kind is None:
            break
        o, d, tmax, query = parts[kind]
        dists = tmax.copy()           # Embree writes the hit distance back into tfar
        barrier.wait()
        t0 = time.perf_counter()
        res = scene.run(o, d, dists=dists, query=query)
        t1 = time.perf_counter()
        conn.send((t0, t1, int((np.asarray(res) != -1).sum())))


class EmbreeWorkers:
    """``n_workers`` processes tracing slices of ``kinds`` ({kind: (rays (n, 8) float32 as
    bench_traverse lays them out, any_hit)}) through the triangles ``tris`` ((m, 3, 3) float32)."""

    def __init__(self, tris, kinds, n_workers):
        _SHARED["tris"] = np.ascontiguousarray(tris, np.float32)
        _SHARED["kinds"] = kinds
        ctx = mp.get_context("fork")
        self.n = max(1, int(n_workers))
        barrier = ctx.Barrier(self.n)
        self.conns, self.procs = [], []
        for i in range(self.n):
            a, b = ctx.Pipe()
            p = ctx.Process(target=_worker, args=(i, self.n, barrier, b), daemon=True)
            p.start()
            self.conns.append(a)
            self.procs.append(p)
        for c in self.conns:
            c.recv()
        _SHARED.clear()

    def trace(self, kind):
        """(wall seconds, number of rays that hit) of one trace of ray set ``kind``."""
        for c in self.conns:
            c.send(kind)
        res = [c.recv() for c in self.conns]
        return max(r[1] for r in res) - min(r[0] for r in res), sum(r[2] for r in res)

    def close(self):
        for c in self.conns:
            c.send(None)
        for p in self.procs:
            p.join(timeout=30)
