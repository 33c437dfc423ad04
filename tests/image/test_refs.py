"""Image tier: path-traced renders of the scenes in scenes/ against the references in
tests/refs/ (Mitsuba 3 / Tungsten, see tests/refs/README.md), at a reduced sample count.

Bounds (derived, not tuned):
* bias of the image mean, mean(x)/mean(ref) - 1: pixels are independent, so the standard
  error of the image mean is SE = sqrt(mean_pixels((x - ref)^2)) / sqrt(n_pixels) (divided by
  mean(ref)), measured on the render itself (the reference's own noise is negligible for cbox
  and cbox-spheres). We require |bias| < 4 SE, pooled and per channel. At 16 spp this is
  about 0.45% (cbox) and 0.8% (cbox-spheres), so a 5% energy error fails by a wide margin;
  the test also asserts that 4 SE stays below 5%.
* relMSE (compare.py's metric) <= 1.3 x Mitsuba's own path tracer at the same spp, scaled
  from its 64-spp figure as 1/spp (cbox 0.00428, cbox-spheres 0.0454 at 64 spp).
* ajar, slit and glass-enclosed are much noisier (Mitsuba relMSE at 64 spp: 1.26, 62 and 0.487). At 8 spp they are
  checked for finite output and an image mean within 4 SE (SE as above, measured from the
  render; about 7% for ajar and 30-40% for slit): a loose bound that still catches a missing
  or doubled light transport path (e.g. no light through the door/slit), not a 5% error.
  relMSE <= 1.3 x Mitsuba at 8 spp for ajar, 2 x for slit (firefly-dominated).
"""
from __future__ import annotations

import os

import numpy as np
import pytest

import mltcl
from mltcl.imageio import read_image

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
REFS = os.path.join(REPO, "tests", "refs")
SCENES = os.path.join(REPO, "scenes")
EPS = 1e-2   # compare.py

# glass-enclosed: four Mitsuba renders at 64 spp against its 16384-spp reference, 0.482 .. 0.490
MITSUBA_RELMSE_64 = {"cbox": 0.00428, "cbox-spheres": 0.0454, "ajar": 1.26, "slit": 62.0, "glass-enclosed": 0.487}


def metrics(x, r):
    """compare.py's relmse and bias, plus the standard error of the relative image mean."""
    x = np.asarray(x, np.float64)[..., :3]
    r = np.asarray(r, np.float64)[..., :3]
    assert x.shape == r.shape, (x.shape, r.shape)
    d = x - r
    npix = d.shape[0] * d.shape[1]
    out = {
        "relmse": float((d * d / (r * r + EPS)).mean()),
        "bias": float(x.mean() / r.mean() - 1.0),
        "se": float(np.sqrt((d.mean(2) ** 2).mean() / npix) / r.mean()),
        "bias_rgb": x.reshape(-1, 3).mean(0) / r.reshape(-1, 3).mean(0) - 1.0,
        "se_rgb": np.sqrt((d.reshape(-1, 3) ** 2).mean(0) / npix) / r.reshape(-1, 3).mean(0),
    }
    return out


def render(name, spp, seed, **options):
    res = mltcl.render(os.path.join(SCENES, f"{name}.xml"), integrator="path", spp=spp, seed=seed,
                       return_result=True, **options)
    ref = read_image(os.path.join(REFS, f"{name}.exr"))
    img = np.asarray(res.image, np.float64)
    assert img.shape[:2] == ref.shape[:2] == (256, 256)
    assert np.isfinite(img).all(), f"{name}: {np.count_nonzero(~np.isfinite(img))} non-finite pixel values"
    assert (img >= 0).all(), f"{name}: negative pixel values"
    return img, ref, res.stats


@pytest.mark.parametrize("name,spp,seed", [("cbox", 16, 1), ("cbox-spheres", 16, 2)])
def test_reference_scene(device, name, spp, seed):
    img, ref, st = render(name, spp, seed)
    m = metrics(img, ref)
    info = (f"{name} @ {spp} spp: bias {m['bias']:+.4f} (SE {m['se']:.4f}), per channel "
            f"{np.round(m['bias_rgb'], 4)} (SE {np.round(m['se_rgb'], 4)}), relMSE {m['relmse']:.4g}")
    assert 4 * m["se"] < 0.05 and (4 * m["se_rgb"] < 0.05).all(), info + ": too noisy to catch a 5% bias"
    assert abs(m["bias"]) < 4 * m["se"], info
    assert (np.abs(m["bias_rgb"]) < 4 * m["se_rgb"]).all(), info
    bound = 1.3 * MITSUBA_RELMSE_64[name] * 64 / spp
    assert m["relmse"] <= bound, info + f" > {bound:.4g} (1.3 x Mitsuba at {spp} spp)"
    assert st.get("nonfinite_samples", 0) <= 1e-5 * 256 * 256 * spp, info + f": {st['nonfinite_samples']} non-finite samples"


# relMSE slack over Mitsuba at the same spp: 1.3 x as for cbox; slit is firefly-dominated
# (relMSE of a single render varies by about +-25% between seeds at 8 spp), so 2 x there.
# glass-enclosed (lit only through glass: emitters reached by BSDF sampling alone) as ajar.
@pytest.mark.parametrize("name,spp,seed,slack", [("ajar", 8, 3, 1.3), ("slit", 8, 4, 2.0), ("glass-enclosed", 8, 5, 1.3)])
def test_hard_scene_sanity(device, name, spp, seed, slack):
    check_mean_and_relmse(name, spp, seed, 0.5, slack)


def check_mean_and_relmse(name, spp, seed, max_4se, slack, **options):
    """Image mean within 4 SE (4 SE itself below max_4se) and relMSE <= slack x Mitsuba's at spp."""
    img, ref, st = render(name, spp, seed, **options)
    m = metrics(img, ref)
    info = (f"{name} @ {spp} spp {options}: bias {m['bias']:+.4f} (SE {m['se']:.4f}), per channel "
            f"{np.round(m['bias_rgb'], 4)} (SE {np.round(m['se_rgb'], 4)}), relMSE {m['relmse']:.4g}")
    assert 4 * m["se"] < max_4se, info + ": SE estimate too large for a meaningful check"
    assert abs(m["bias"]) < 4 * m["se"], info
    assert (np.abs(m["bias_rgb"]) < 4 * m["se_rgb"]).all(), info
    bound = slack * MITSUBA_RELMSE_64[name] * 64 / spp
    assert m["relmse"] <= bound, info + f" > {bound:.4g} ({slack} x Mitsuba at {spp} spp)"


# path with manifold next-event estimation (kernels/integrators/manifold.h): unbiased (image
# mean within 4 SE, as above) where it solves chains through one glass ball (glass-enclosed,
# behind a window too) and a glass sphere next to a mirror one (cbox-spheres); and it must
# pay: relMSE at most `gain` x Mitsuba's path tracer at the same spp (measured at 64 spp:
# glass-enclosed 0.070 against Mitsuba's 0.487, 0.14 x; cbox-spheres 0.038 against 0.0454).
@pytest.mark.parametrize("name,spp,seed,gain", [("glass-enclosed", 8, 6, 0.3), ("cbox-spheres", 16, 7, 1.0)])
def test_manifold_nee(device, name, spp, seed, gain):
    check_mean_and_relmse(name, spp, seed, 0.05, gain, manifold_nee=True)


def test_glass_lamp_needs_manifold_nee(device):
    """scenes/glass-lamp.xml (128 x 128): a lamp of under 1% of cbox's light area inside a glass
    ball, reference by Mitsuba's light tracer (tests/refs/README.md). At 32 spp, seed 8: with
    manifold NEE the image mean is within 4 SE of the reference (4 SE ~3%) and relMSE below
    1.2 (measured 0.45 at 64 spp, ~1/spp); plain path tracing fails (relMSE 19.5 at 64 spp)
    and must stay over 10 x worse at the same spp."""
    ref = read_image(os.path.join(REFS, "glass-lamp.exr"))
    scene = os.path.join(SCENES, "glass-lamp.xml")
    img = np.asarray(mltcl.render(scene, integrator="path", spp=32, seed=8, manifold_nee=True), np.float64)
    plain = np.asarray(mltcl.render(scene, integrator="path", spp=32, seed=8), np.float64)
    assert img.shape[:2] == ref.shape[:2] == (128, 128) and np.isfinite(img).all()
    m, mp = metrics(img, ref), metrics(plain, ref)
    info = f"glass-lamp @ 32 spp: manifold_nee bias {m['bias']:+.4f} (SE {m['se']:.4f}), relMSE {m['relmse']:.4g}; " \
           f"plain relMSE {mp['relmse']:.4g}"
    assert 4 * m["se"] < 0.05, info
    assert abs(m["bias"]) < 4 * m["se"] and (np.abs(m["bias_rgb"]) < 4 * m["se_rgb"]).all(), info
    assert m["relmse"] < 1.2, info
    assert mp["relmse"] > 10 * m["relmse"], info
