"""One case of the Oclgrind tier (tests/oclgrind/test_oclgrind.py), run in its own process
on the Oclgrind device, with the environment the test sets (Oclgrind's checks on, its
messages to a log file). Prints one JSON line: what the case measured.

    python worker.py CASE        CASE: render:SCENE:INTEGRATOR, bvh or aov

Sizes are an interpreter's: 4 x 4 pixels, 1 sample (or mutation) per pixel, 16 chains, a
few dozen bootstrap and normalisation samples (the normalisation passes' own floors are
lowered here: NORM_SAMPLES and the candidate pools' minimums, see SMALL)."""
from __future__ import annotations

import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENES = {"cbox-spheres": os.path.join(ROOT, "scenes", "cbox-spheres.xml"),
          "glass-ball": os.path.join(ROOT, "scenes", "glass-ball.xml"),
          "glass-lamp": os.path.join(ROOT, "scenes", "glass-lamp.xml"),
          "metals": os.path.join(ROOT, "tests", "data", "scenes", "features", "metals.xml")}
SIZE = 4
#: module constants set lower for an interpreter: (module, name, value)
SMALL = (("mltcl.integrators.normalisation", "NORM_SAMPLES", 32),
         ("mltcl.integrators.mmlt", "NORM_SAMPLES", 32), ("mltcl.integrators.mlt", "NORM_SAMPLES", 32),
         )
#: integrator options per integrator: few chains and samples; mmlt in two rounds (the chains
#: restart from a second pool: PrimarySampleChains.restart_chains), mlt restarting after 2 mutations;
#: mlt-manifold: mlt with the manifold walk (on glass-lamp, whose lit paths pass the glass: E D S+ L)
OPTIONS = {"path": {}, "bdpt": {}, "path-manifold": dict(manifold_nee=True),
           "bdpt-manifold": dict(manifold_nee=True),
           "pssmlt": dict(chains=16, bootstrap=64),
           "mmlt": dict(chains=16, bootstrap=64, rounds=2),
           "mlt": dict(chains=16, bootstrap=64, restart=2, direct_spp=1)}
OPTIONS["mlt-manifold"] = dict(OPTIONS["mlt"], manifold_walk=True, p_lens=0.2, p_manifold=0.6)


def _small():
    import importlib
    for mod, name, value in SMALL:
        m = importlib.import_module(mod)
        if not hasattr(m, name):
            raise SystemExit(f"tests/oclgrind/worker.py: {mod}.{name} is gone; update SMALL")
        setattr(m, name, value)


def _device():
    from mltcl.device import select_device
    return select_device("oclgrind")


def render(scene: str, integrator: str) -> dict:
    import mltcl
    _small()
    sc = mltcl.load_scene(SCENES[scene])
    sc.camera.width = sc.camera.height = SIZE
    r = mltcl.render(sc, integrator=integrator.split("-")[0], spp=1, seed=1, device=_device(), return_result=True,
                     **OPTIONS[integrator])
    keys = ("accepted_small", "accepted_large", "rounds", "restarts", "acceptance", "mutations", "mutation_kinds")
    return {"mean": float(np.mean(r.image)), "finite": bool(np.all(np.isfinite(r.image))),
            **{k: r.stats[k] for k in keys if k in r.stats}}


def bvh() -> dict:
    from mltcl.accel import build_bvh, triangle_bounds
    from mltcl.accel.bvh_device import build_bvh_device
    rng = np.random.default_rng(300)
    v = rng.uniform(-1, 1, (3, 300, 3)).astype(np.float32)
    v[1:] = v[0] + 0.1 * (v[1:] - v[0])
    lo, hi = triangle_bounds(v[0], v[1], v[2])
    dev, host = build_bvh_device(_device(), lo, hi), build_bvh(lo, hi)

    def leaves(b):
        return sorted(tuple(sorted(b.prim_index[f:f + c].tolist()))
                      for f, c in zip(b.left_first.astype(int), b.count.astype(int)) if c > 0)
    return {"same_leaves": leaves(dev) == leaves(host), "sah_device": float(dev.sah_cost),
            "sah_host": float(host.sah_cost)}


def aov() -> dict:
    import mltcl
    sc = mltcl.load_scene(SCENES["metals"])
    sc.camera.width = sc.camera.height = SIZE
    a = mltcl.render_aovs(sc, "albedo,normal,depth", spp=1, device=_device())
    return {"channels": sorted(a), "finite": bool(all(np.all(np.isfinite(x)) for x in a.values()))}


def main(case: str) -> None:
    kind, *rest = case.split(":")
    out = render(*rest) if kind == "render" else bvh() if kind == "bvh" else aov()
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
