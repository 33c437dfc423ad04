#!/usr/bin/env python3
"""Mitsuba 3's sunsky radiance at fixed directions, the reference of tests/unit/test_sunsky.py
(Mitsuba 3.9.1, scalar_rgb; the test does not need Mitsuba):

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 python tests/data/sunsky/make_ref.py

-> tests/data/sunsky/mitsuba_ref.npz: per configuration (turbidity, albedo, sun elevation
degrees), 64 sky directions (1 degree or more from the sun) with the sky's radiance
(sun_scale 0), and the sun's radiance at the disk's centre (sky_scale 0)."""
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIGS = [(3.0, 0.3, 45.0), (1.0, 0.0, 10.0), (6.0, 0.5, 70.0), (9.5, 1.0, 3.0), (2.5, 0.1, 88.0),
           (4.7, 0.8, 27.3)]


def sun_dir(elev_deg):
    el = np.radians(elev_deg)
    return np.array([np.cos(el) * 0.6, np.cos(el) * 0.8, np.sin(el)])


def main():
    import mitsuba as mi
    mi.set_variant("scalar_rgb")

    def ev(sun, turb, alb, d, sun_scale, sky_scale):
        e = mi.load_dict({"type": "sunsky", "sun_direction": mi.ScalarVector3f(*sun), "turbidity": turb,
                          "albedo": alb, "sun_scale": sun_scale, "sky_scale": sky_scale})
        out = []
        for v in d:
            si = mi.SurfaceInteraction3f()
            si.wi = mi.Vector3f(*(-v))
            out.append(np.array(e.eval(si)))
        return np.array(out)

    rng = np.random.default_rng(1)
    dirs, sky, sun = [], [], []
    for turb, alb, elev in CONFIGS:
        s = sun_dir(elev)
        d = rng.normal(size=(256, 3))
        d[:, 2] = np.abs(d[:, 2])
        d /= np.linalg.norm(d, axis=1)[:, None]
        d = d[np.arccos(np.clip(d @ s, -1, 1)) > np.radians(1.0)][:64]
        dirs.append(d)
        sky.append(ev(s, turb, alb, d, 0.0, 1.0))
        sun.append(ev(s, turb, alb, s[None], 1.0, 0.0)[0])
    np.savez_compressed(os.path.join(HERE, "mitsuba_ref.npz"), configs=np.array(CONFIGS),
                        dirs=np.array(dirs), sky=np.array(sky), sun=np.array(sun))


if __name__ == "__main__":
    main()
