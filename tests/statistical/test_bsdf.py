"""Statistical tests of the BSDFs (kernels/scene/bsdf*.h) through kernels/tests/bsdf_test.cl:
chi-square fit of bsdf_sample against the pdf of bsdf_eval, weight == eval/pdf, energy
bounds, reciprocity, and point evaluations against Mitsuba 3 (scalar_rgb)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stats import (histogram, integrate_pdf, mean_with_se, quadrature_dirs,
                   sidak)
from mltcl.compile import BSDF_TYPES, MAT_NONLINEAR, blank_material, MICROFACET, NULL_INDEX, fresnel_diffuse_reflectance
from mltcl.device import layout as L
from mltcl.scene.bsdfs.roughplastic import coating_tables
from mltcl.device.kernel_args import BSDF_TEST_BIDIR, BSDF_TEST_EVAL, BSDF_TEST_SAMPLE
from mltcl.stats import chi2_test
from mltcl.device import select_device

ALPHA = 0.01                        # family-wise significance of all statistical sub-tests
N_SAMPLES = 400_000
N_COS, N_PHI, N_GAUSS = 128, 127, 7   # cos theta over [-1, 1] (even), phi (odd)

# Cu (mltcl/scene/mitsuba_xml.py table)
CU_ETA = (0.2004376970, 0.9240334304, 1.1022119527)
CU_K = (3.9129485033, 2.4528477015, 2.1421879552)


TEXELS = [0.0, 0.0, 0.0, 0.0]     # the roughplastic tables (bsdf_roughplastic.h)


def _material(kind, **kw):
    m = blank_material()[0]
    m["type"] = BSDF_TYPES[kind]
    m["c1"] = (1.0, 1.0, 1.0)
    if kind == "diffuse":
        m["c0"] = kw["reflectance"]
    elif kind == "roughdiffuse":
        m["c0"] = kw["reflectance"]
        m["alpha"] = kw["alpha"]
        m["distribution"] = 1 if kw.get("fast") else 0
    elif kind in ("phong", "ward"):
        d, sp = np.asarray(kw["diffuse"]), np.asarray(kw["specular"])
        m["c0"], m["c1"] = d, sp
        lum = np.array([0.212671, 0.715160, 0.072169])
        m["spec_weight"] = lum @ sp / (lum @ sp + lum @ d)
        m["alpha"] = kw["alpha"]
        m["alpha_v"] = kw.get("alpha_v", kw["alpha"])
        m["distribution"] = kw.get("variant", 0)
    elif kind == "roughconductor":
        m["eta"], m["k"] = kw.get("eta", CU_ETA), kw.get("k", CU_K)
        m["alpha"] = kw["alpha"]
        m["alpha_v"] = kw.get("alpha_v", kw["alpha"])
        m["distribution"] = MICROFACET[kw["distribution"]]
        m["c1"] = kw.get("specular", (1.0, 1.0, 1.0))
    elif kind == "roughdielectric":
        m["ior"] = kw.get("ior", 1.5)
        m["alpha"] = kw["alpha"]
        m["alpha_v"] = kw.get("alpha_v", kw["alpha"])
        m["distribution"] = MICROFACET[kw["distribution"]]
        m["c2"] = (1.0, 1.0, 1.0)
    elif kind == "roughplastic":
        eta = kw.get("ior", 1.5)
        d, s = np.asarray(kw["diffuse"]), np.asarray((1.0, 1.0, 1.0))
        m["ior"] = eta
        m["c0"], m["c1"] = d, s
        m["spec_weight"] = s.mean() / (d.mean() + s.mean())
        m["alpha"] = m["alpha_v"] = kw["alpha"]
        m["distribution"] = MICROFACET[kw["distribution"]]
        t, m["fdr_int"] = coating_tables(eta, kw["alpha"], kw["distribution"] == "ggx")
        m["tex2"] = len(TEXELS)
        TEXELS.extend(np.repeat(t.astype(np.float32), 3))
        if kw.get("nonlinear"):
            m["flags"] = MAT_NONLINEAR
    elif kind == "plastic":
        eta = kw.get("ior", 1.5)
        d, s = np.asarray(kw["diffuse"]), np.asarray(kw.get("specular", (1.0, 1.0, 1.0)))
        m["ior"] = eta
        m["c0"], m["c1"] = d, s
        m["spec_weight"] = s.mean() / (d.mean() + s.mean())
        m["fdr_int"] = fresnel_diffuse_reflectance(1.0 / eta)
        if kw.get("nonlinear"):
            m["flags"] = MAT_NONLINEAR
    return m


MATERIALS = {
    "diffuse": _material("diffuse", reflectance=(0.7, 0.5, 0.3)),
    # Mitsuba 0.6's Oren-Nayar, full model and fast approximation (no Mitsuba 3 form)
    "roughdiffuse": _material("roughdiffuse", reflectance=(0.9, 0.6, 0.3), alpha=0.6),
    "roughdiffuse-fast": _material("roughdiffuse", reflectance=(0.8, 0.5, 0.2), alpha=0.35, fast=True),
    # Mitsuba 0.6's modified Phong and Ward (variants 0 ward, 1 ward-duer, 2 balanced)
    "phong": _material("phong", diffuse=(0.5, 0.3, 0.2), specular=(0.4, 0.4, 0.4), alpha=20.0),
    "phong-sharp": _material("phong", diffuse=(0.1, 0.2, 0.3), specular=(0.6, 0.5, 0.4), alpha=300.0),
    "ward": _material("ward", diffuse=(0.4, 0.3, 0.2), specular=(0.3, 0.3, 0.3), alpha=0.2),
    "ward-duer": _material("ward", diffuse=(0.2, 0.3, 0.4), specular=(0.5, 0.5, 0.5), alpha=0.25, variant=1),
    "ward-balanced": _material("ward", diffuse=(0.3, 0.2, 0.1), specular=(0.6, 0.6, 0.6), alpha=0.1,
                               alpha_v=0.35, variant=2),
    "beckmann-0.1": _material("roughconductor", alpha=0.1, distribution="beckmann"),
    "beckmann-0.5": _material("roughconductor", alpha=0.5, distribution="beckmann"),
    "ggx-0.1": _material("roughconductor", alpha=0.1, distribution="ggx"),
    "ggx-0.5": _material("roughconductor", alpha=0.5, distribution="ggx"),
    "aniso-ggx": _material("roughconductor", alpha=0.1, alpha_v=0.4, distribution="ggx"),
    "aniso-beckmann": _material("roughconductor", alpha=0.4, alpha_v=0.15, distribution="beckmann"),
    # Mitsuba 0.6's Ashikhmin-Shirley (no Mitsuba 3 form: not compared with Mitsuba below)
    "ashikhmin-0.3": _material("roughconductor", alpha=0.3, distribution="as"),
    "ashikhmin-aniso": _material("roughconductor", alpha=0.15, alpha_v=0.5, distribution="as"),
    "glass-ggx-0.3": _material("roughdielectric", alpha=0.3, distribution="ggx"),
    "glass-beckmann-0.2": _material("roughdielectric", alpha=0.2, distribution="beckmann", ior=1.33),
    "glass-ggx-aniso": _material("roughdielectric", alpha=0.12, alpha_v=0.35, distribution="ggx"),
    "roughplastic-ggx": _material("roughplastic", diffuse=(0.6, 0.2, 0.1), alpha=0.2, distribution="ggx"),
    "roughplastic-beckmann": _material("roughplastic", diffuse=(0.3, 0.5, 0.7), alpha=0.4, distribution="beckmann",
                                       ior=1.33, nonlinear=True),
    "plastic": _material("plastic", diffuse=(0.6, 0.2, 0.1)),
    "plastic-nonlinear": _material("plastic", diffuse=(0.8, 0.5, 0.2), ior=1.33, nonlinear=True),
}
# blendbsdf: 0.7 x diffuse + 0.3 x ggx-0.5, its parts the records of those two cases
MATERIALS["blend"] = _material("diffuse", reflectance=(0.0, 0.0, 0.0))
MATERIALS["blend"]["type"] = BSDF_TYPES["blendbsdf"]
MATERIALS["blend"]["weight"] = 0.3
MATERIALS["blend"]["sub0"], MATERIALS["blend"]["sub1"] = list(MATERIALS).index("diffuse"), list(MATERIALS).index("ggx-0.5")
# coating (Mitsuba 0.6): a dielectric layer (ior 1.6, tau = thickness x sigmaA) over ggx-0.5
# and (ior 1.4, no absorption, ks 0.8) over diffuse
for _name, _sub, _ior, _tau, _ks in (("coating-ggx", "ggx-0.5", 1.6, (0.1, 0.3, 0.6), 1.0),
                                     ("coating-diffuse", "diffuse", 1.4, (0.0, 0.0, 0.0), 0.8)):
    MATERIALS[_name] = _material("diffuse", reflectance=(0.0, 0.0, 0.0))
    MATERIALS[_name]["type"] = BSDF_TYPES["coating"]
    MATERIALS[_name]["ior"] = _ior
    MATERIALS[_name]["c1"] = (_ks, _ks, _ks)
    MATERIALS[_name]["c2"] = _tau
    MATERIALS[_name]["spec_weight"] = 1.0 / (1.0 + np.mean(np.exp(-2.0 * np.asarray(_tau))))
    MATERIALS[_name]["sub0"] = list(MATERIALS).index(_sub)
NAMES = list(MATERIALS)
MAT_INDEX = {n: i for i, n in enumerate(NAMES)}
THETAS = (10.0, 50.0, 80.0)        # incident zenith angles, degrees
TRANSMISSIVE = [n for n in NAMES if n.startswith("glass")]
CASES = [(n, t) for n in NAMES for t in THETAS] + [(n, t) for n in TRANSMISSIVE for t in (120.0, 160.0)]
# sub-tests under the Sidak correction: one chi-square per case, plus one binomial test of
# the specular lobe probability per plastic case
N_SUBTESTS = len(CASES) + sum(1 for n, _ in CASES if n.startswith(("plastic", "coating")))
ALPHA_SUB = sidak(ALPHA, N_SUBTESTS)


def _wi(theta_deg, phi=0.3):
    t = math.radians(theta_deg)
    return np.array([math.sin(t) * math.cos(phi), math.sin(t) * math.sin(phi), math.cos(t)])


class Harness:
    def __init__(self, device=None):
        self.dev = device if device is not None else select_device()
        prg = self.dev.build(["tests/bsdf_test.cl"])
        import pyopencl as cl
        self.k_sample = (BSDF_TEST_SAMPLE, cl.Kernel(prg, BSDF_TEST_SAMPLE.name))
        self.k_eval = (BSDF_TEST_EVAL, cl.Kernel(prg, BSDF_TEST_EVAL.name))
        mats = np.concatenate([np.atleast_1d(MATERIALS[n]) for n in NAMES])
        self.mats = self.dev.buffer(mats)
        self.texs = self.dev.buffer(L.TEXTURE.zeros(1))
        self.texels = self.dev.buffer(np.asarray(TEXELS, np.float32))

    def _run(self, kernel, mat, a, b, width):
        import pyopencl as cl
        sig, knl = kernel
        n = a.shape[0]
        out = np.empty((n, width), np.float32)
        ob = self.dev.empty(out.nbytes)
        second = "u" if sig is BSDF_TEST_SAMPLE else "wo"
        self.dev.launch(knl, n, *sig.bind(mats=self.mats, texs=self.texs, texels=self.texels, mat=MAT_INDEX[mat],
                                          n=n, wi=self.dev.buffer(np.ascontiguousarray(a, np.float32)),
                                          out=ob, **{second: self.dev.buffer(np.ascontiguousarray(b, np.float32))}))
        cl.enqueue_copy(self.dev.queue, out, ob)
        self.dev.queue.finish()
        return out

    def sample(self, mat, wi, u):
        """wi (n,3), u (n,3) -> wo (n,3), weight (n,3), pdf (n,), delta (n,) bool"""
        wi = np.broadcast_to(wi, (u.shape[0], 3))
        o = self._run(self.k_sample, mat, wi, u, 8)
        return o[:, 0:3], o[:, 3:6], o[:, 6], o[:, 7] > 0.5

    def eval(self, mat, wi, wo):
        """-> f cos (n,3), pdf (n,)"""
        wi = np.broadcast_to(wi, wo.shape)
        o = self._run(self.k_eval, mat, wi, wo, 4)
        return o[:, 0:3], o[:, 3]


@pytest.fixture(scope="module")
def h(device):
    """``device``: tests/conftest.py (skips without an OpenCL device)."""
    return Harness(device)


@pytest.fixture(scope="module")
def quad():
    return quadrature_dirs(N_COS, N_PHI, N_GAUSS)


def _uniform(n, seed):
    return np.random.default_rng(seed).random((n, 3), dtype=np.float32)


def _fresnel_dielectric(c, eta):
    st2 = (1.0 - c * c) / (eta * eta)
    ct = np.sqrt(np.clip(1.0 - st2, 0.0, 1.0))
    rs = (c - eta * ct) / (c + eta * ct)
    rp = (eta * c - ct) / (eta * c + ct)
    return 0.5 * (rs * rs + rp * rp)


# --------------------------------------------------------------------- 1. chi-square
@pytest.mark.parametrize("name,theta", CASES)
def test_chi2_sample_matches_pdf(h, quad, name, theta):
    wi = _wi(theta)
    seed = 1000 * MAT_INDEX[name] + int(theta)
    wo, weight, pdf, delta = h.sample(name, wi, _uniform(N_SAMPLES, seed))
    valid = (pdf > 0.0) & ~delta & np.all(weight > 0.0, axis=1)
    obs = histogram(wo[valid], N_COS, N_PHI)
    qdirs, qw = quad
    _, qpdf = h.eval(name, wi, qdirs.astype(np.float32))
    exp = integrate_pdf(qpdf, qw, N_COS, N_PHI, N_GAUSS) * N_SAMPLES
    total = exp.sum() / N_SAMPLES
    assert total <= 1.0 + 1e-3, f"pdf integrates to {total}"
    # the mass not covered by the pdf: failed samples and (plastic) the specular delta lobe
    o_rest = N_SAMPLES - valid.sum()
    e_rest = max(N_SAMPLES - exp.sum(), 0.0)
    p, stat, dof, msg = chi2_test(np.append(obs.ravel(), o_rest), np.append(exp.ravel(), e_rest))
    assert p > ALPHA_SUB, f"{name} theta={theta}: {msg} (threshold {ALPHA_SUB:.2e})"


@pytest.mark.parametrize("name,theta", [c for c in CASES if c[0].startswith("plastic")])
def test_plastic_specular_lobe(h, name, theta):
    """Discrete probability of the delta lobe (binomial test) and its mirror direction."""
    from scipy.stats import binomtest
    m = MATERIALS[name]
    wi = _wi(theta)
    n = 200_000
    wo, weight, pdf, delta = h.sample(name, wi, _uniform(n, 77 + int(theta)))
    F = _fresnel_dielectric(wi[2], float(m["ior"]))
    sw = float(m["spec_weight"])
    ps = F * sw / (F * sw + (1 - F) * (1 - sw))
    k = int(delta.sum())
    assert binomtest(k, n, ps).pvalue > ALPHA_SUB, (k / n, ps)
    mirror = np.array([-wi[0], -wi[1], wi[2]])
    assert np.allclose(wo[delta], mirror, atol=1e-6)
    np.testing.assert_allclose(pdf[delta], ps, rtol=1e-4)
    np.testing.assert_allclose(weight[delta], np.broadcast_to(m["c1"] * F / ps, (k, 3)), rtol=1e-4)


# --------------------------------------------------------------------- 2. weight == eval / pdf
@pytest.mark.parametrize("name,theta", CASES)
def test_weight_is_eval_over_pdf(h, name, theta):
    wi = _wi(theta)
    wo, weight, pdf, delta = h.sample(name, wi, _uniform(50_000, 5 + int(theta)))
    ok = (pdf > 0.0) & ~delta
    # coating: a nested direction beyond the layer's critical angle is lost (0.6's model)
    assert ok.mean() > (0.1 if name.startswith("coating") else 0.3)
    f, epdf = h.eval(name, wi, wo[ok])
    np.testing.assert_allclose(epdf, pdf[ok], rtol=1e-3)
    np.testing.assert_allclose(weight[ok], f / epdf[:, None], rtol=1e-3, atol=1e-7)
    # failed samples carry no weight
    assert np.all(weight[pdf <= 0.0] == 0.0)


# --------------------------------------------------------------------- 3. energy, reciprocity
@pytest.mark.parametrize("name,theta", CASES)
def test_albedo_at_most_one(h, name, theta):
    n = 200_000
    _, weight, _, _ = h.sample(name, _wi(theta), _uniform(n, 31 + int(theta)))
    if theta > 90.0:    # leaving the denser side: radiance gains eta^2 = ior^2 at most
        weight = weight / float(MATERIALS[name]["ior"]) ** 2
    assert np.all(np.isfinite(weight)) and np.all(weight >= 0.0)
    mean, se = mean_with_se(weight)
    assert np.all(mean <= 1.0 + 3.0 * se + 1e-6), (mean, se)


def _upper_dirs(rng, n):
    """n random unit directions above the surface (z >= ~0.05 before normalising)."""
    d = rng.normal(size=(n, 3))
    d[:, 2] = np.abs(d[:, 2]) + 0.05
    return d / np.linalg.norm(d, axis=1, keepdims=True)


@pytest.mark.parametrize("name", NAMES)
def test_reciprocity(h, name):
    rng = np.random.default_rng(3)
    n = 20_000
    a, b = _upper_dirs(rng, n), _upper_dirs(rng, n)
    fab, _ = h.eval(name, a, b)
    fba, _ = h.eval(name, b, a)
    x = fab / b[:, 2:3]
    y = fba / a[:, 2:3]
    assert np.count_nonzero(x) > n // 2
    np.testing.assert_allclose(x, y, rtol=2e-4, atol=1e-6)


def _bidir(h, mats, mat, a, b, u_lobe, texs=None):
    """bsdf_test_bidir over the material buffer ``mats`` (and texture buffer ``texs``) ->
    (n, 2 modes, 8): f rgb, pdf_fwd, pdf_rev, weight rgb."""
    import pyopencl as cl
    prg = h.dev.build(["tests/bsdf_test.cl"])
    knl = cl.Kernel(prg, BSDF_TEST_BIDIR.name)
    n = a.shape[0]
    out = np.empty((n, 16), np.float32)
    ob = h.dev.empty(out.nbytes)
    h.dev.launch(knl, n, *BSDF_TEST_BIDIR.bind(
        mats=mats, texs=h.texs if texs is None else texs, texels=h.texels, mat=mat, n=n, u_lobe=u_lobe, out=ob,
        wi=h.dev.buffer(np.ascontiguousarray(a, np.float32)), wo=h.dev.buffer(np.ascontiguousarray(b, np.float32))))
    cl.enqueue_copy(h.dev.queue, out, ob)
    h.dev.queue.finish()
    return out.reshape(n, 2, 8).astype(np.float64)


@pytest.mark.parametrize("name", [n for n in NAMES if n not in TRANSMISSIVE])
def test_both_transport_modes(h, name):
    # bsdf_eval_bidir: the same f in radiance and importance mode (every non-delta lobe here
    # is reciprocal), f(wi, wo) = f(wo, wi), pdf_rev(wi, wo) = pdf_fwd(wo, wi), and f cos
    # equal to bsdf_eval's; bsdf_sample_mode: equal weights for reflection
    rng = np.random.default_rng(4)
    n = 20_000
    a, b = _upper_dirs(rng, n), _upper_dirs(rng, n)
    ab = _bidir(h, h.mats, MAT_INDEX[name], a, b, 0.3)
    ba = _bidir(h, h.mats, MAT_INDEX[name], b, a, 0.3)
    np.testing.assert_allclose(ab[:, 1, :5], ab[:, 0, :5], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(ab[:, 0, :3], ba[:, 0, :3], rtol=2e-4, atol=1e-6)
    np.testing.assert_allclose(ab[:, 0, 4], ba[:, 0, 3], rtol=2e-4, atol=1e-6)
    fcos, pdf = h.eval(name, a, b)
    np.testing.assert_allclose(ab[:, 0, :3] * b[:, 2:3], fcos, rtol=2e-5, atol=1e-7)
    np.testing.assert_allclose(ab[:, 0, 3], pdf, rtol=2e-5, atol=1e-7)
    np.testing.assert_allclose(ab[:, 1, 5:8], ab[:, 0, 5:8], rtol=1e-6)


def test_refraction_scales_radiance_not_importance(h):
    # smooth glass (ior 1.5) entered from outside (cos > 0) and left from inside: radiance is
    # scaled by eta_ti^2 (1/1.5^2 entering, 1.5^2 leaving), importance is not
    glass = blank_material()
    glass["type"] = BSDF_TYPES["dielectric"]
    glass["ior"] = 1.5
    glass["c1"] = glass["c2"] = (1.0, 1.0, 1.0)
    glass_buf = h.dev.buffer(glass)
    for cz, eta_ti in ((0.8, 1 / 1.5), (-0.95, 1.5)):
        wi = np.array([[math.sqrt(1 - cz * cz), 0.0, cz]])
        r = _bidir(h, glass_buf, 0, wi, wi, 0.999)           # u_lobe near 1: the refraction lobe
        rad, imp = r[0, 0, 5:8], r[0, 1, 5:8]
        np.testing.assert_allclose(rad, eta_ti ** 2 * np.ones(3), rtol=1e-5)
        np.testing.assert_allclose(imp, np.ones(3), rtol=1e-5)
        r = _bidir(h, glass_buf, 0, wi, wi, 0.0)             # u_lobe 0: reflection, the same in both
        np.testing.assert_allclose(r[0, 0, 5:8], r[0, 1, 5:8], rtol=1e-6)
        np.testing.assert_allclose(r[0, 0, :5], 0.0)      # a delta lobe evaluates to nothing


def test_one_sided(h):
    wi = np.tile(_wi(40.0), (100, 1))
    below = -wi.copy()
    for name in (n for n in NAMES if n not in TRANSMISSIVE):
        f, pdf = h.eval(name, wi, below)
        assert np.all(f == 0) and np.all(pdf == 0)
        f, pdf = h.eval(name, below, wi)
        assert np.all(f == 0) and np.all(pdf == 0)
        _, w, pdf, _ = h.sample(name, below, _uniform(100, 1))
        assert np.all(w == 0) and np.all(pdf == 0)


# --------------------------------------------------------------------- 4. against Mitsuba 3
def _mitsuba_bsdf(mi, name):
    m = MATERIALS[name]
    rgb = lambda v: {"type": "rgb", "value": [float(x) for x in v]}
    dist = "ggx" if m["distribution"] == MICROFACET["ggx"] else "beckmann"
    rough = {"distribution": dist, "alpha_u": float(m["alpha"]), "alpha_v": float(m["alpha_v"]),
             # mltcl's Beckmann samples D(m) cos; its pdf is Mitsuba's non-visible one
             "sample_visible": dist == "ggx"}
    if name.startswith("glass"):
        return mi.load_dict({"type": "roughdielectric", "int_ior": float(m["ior"]), "ext_ior": 1.0, **rough})
    if name.startswith("aniso"):
        return mi.load_dict({"type": "roughconductor", "eta": rgb(m["eta"]), "k": rgb(m["k"]), **rough})
    if name == "blend":
        return mi.load_dict({"type": "blendbsdf", "weight": 0.3, "a": _mitsuba_bsdf(mi, "diffuse"),
                             "b": _mitsuba_bsdf(mi, "ggx-0.5")})
    if name.startswith("roughplastic"):
        return mi.load_dict({"type": "roughplastic", "diffuse_reflectance": rgb(m["c0"]), "int_ior": float(m["ior"]),
                             "ext_ior": 1.0, "nonlinear": bool(m["flags"] & MAT_NONLINEAR), "distribution": dist,
                             "alpha": float(m["alpha"]), "sample_visible": dist == "ggx"})
    if name == "diffuse":
        return mi.load_dict({"type": "diffuse", "reflectance": rgb(m["c0"])})
    if name.startswith(("beckmann", "ggx")):
        return mi.load_dict({"type": "roughconductor", "distribution": name.split("-")[0],
                             "alpha": float(m["alpha"]), "eta": rgb(m["eta"]), "k": rgb(m["k"]),
                             # mltcl's Beckmann samples D(m) cos; its pdf is Mitsuba's non-visible one
                             "sample_visible": name.startswith("ggx")})
    return mi.load_dict({"type": "plastic", "diffuse_reflectance": rgb(m["c0"]),
                         "int_ior": float(m["ior"]), "ext_ior": 1.0,
                         "nonlinear": bool(m["flags"] & MAT_NONLINEAR)})


@pytest.mark.parametrize("name", NAMES)
def test_eval_matches_mitsuba(h, name):
    if name.startswith("ashikhmin"):
        pytest.skip("Mitsuba 3 has no Ashikhmin-Shirley distribution (Mitsuba 0.6's)")
    if name.startswith("coating"):
        pytest.skip("Mitsuba 3 has no coating BSDF (Mitsuba 0.6's: test_coating_lobes)")
    if name.startswith(("phong", "ward")):
        pytest.skip("Mitsuba 3 has no phong or ward BSDF (Mitsuba 0.6's: test_phong_ward_formula)")
    if name.startswith("roughdiffuse"):
        pytest.skip("Mitsuba 3 has no Oren-Nayar BSDF (Mitsuba 0.6's roughdiffuse: test_oren_nayar_formula)")
    mi = pytest.importorskip("mitsuba", reason="mitsuba 3 is not installed")
    mi.set_variant("scalar_rgb")
    bsdf = _mitsuba_bsdf(mi, name)
    rng = np.random.default_rng(11)
    n = 50
    wi = rng.normal(size=(n, 3)); wi[:, 2] = np.abs(wi[:, 2]) + 0.1
    wo = rng.normal(size=(n, 3)); wo[:, 2] = np.abs(wo[:, 2]) + 0.1
    if name in TRANSMISSIVE:   # both sides, transmission and reflection
        wi[::3, 2] *= -1.0
        wo[::2, 2] *= -1.0
    wi /= np.linalg.norm(wi, axis=1, keepdims=True)
    wo /= np.linalg.norm(wo, axis=1, keepdims=True)
    if name.startswith(("beckmann", "ggx")) and MATERIALS[name]["alpha"] < 0.2:
        # mostly near-specular pairs so that the narrow lobe is actually exercised
        wo[: n // 2] = np.array([-1, -1, 1]) * wi[: n // 2] + 0.1 * rng.normal(size=(n // 2, 3))
        wo[:, 2] = np.abs(wo[:, 2]) + 0.05
        wo /= np.linalg.norm(wo, axis=1, keepdims=True)
    f, pdf = h.eval(name, wi.astype(np.float32), wo.astype(np.float32))
    ctx = mi.BSDFContext()
    ref_f, ref_pdf = np.zeros((n, 3)), np.zeros(n)
    for i in range(n):
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*wi[i])
        si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
        ref_f[i] = np.array(bsdf.eval(ctx, si, mi.Vector3f(*wo[i])))
        ref_pdf[i] = float(bsdf.pdf(ctx, si, mi.Vector3f(*wo[i])))
    # tolerance: 1e-3 relative, except for plastic, where mltcl's fdr_int is a quadrature
    # of the Fresnel average and Mitsuba uses a fitted polynomial (differs by ~1e-3 in
    # 1 - fdr_int); absolute floor for values near zero
    # roughplastic: its coating tables are quadratures of the same integrals as Mitsuba's,
    # by other rules (Beckmann, nonlinear: up to 0.8% apart)
    rtol = 3e-3 if name.startswith("plastic") else 1e-2 if name.startswith("roughplastic") else 1e-3
    scale = max(ref_f.max(), 1e-6)
    np.testing.assert_allclose(f, ref_f, rtol=rtol, atol=1e-5 * scale)
    if not (name.startswith(("aniso", "glass")) and "beckmann" in name):
        # Mitsuba's non-visible Beckmann samples a widened distribution (alpha scaled by
        # 1.2 - 0.2 sqrt(cos)); mltcl's pdf is that of the distribution itself
        np.testing.assert_allclose(pdf, ref_pdf, rtol=rtol, atol=1e-5 * max(ref_pdf.max(), 1e-6))
    assert np.count_nonzero(ref_f[:, 0] > 1e-3 * scale) > (n // 10 if name in TRANSMISSIVE else n // 4)


# --------------------------------------------------------------------- 5. delta BSDFs
def _sample_on(h, mats, wi, u):
    """bsdf_test_sample on material 0 of the buffer ``mats``."""
    import pyopencl as cl
    n = u.shape[0]
    wi = np.ascontiguousarray(np.broadcast_to(wi, (n, 3)), np.float32)
    out = np.empty((n, 8), np.float32)
    ob = h.dev.empty(out.nbytes)
    sig, knl = h.k_sample
    h.dev.launch(knl, n, *sig.bind(mats=mats, texs=h.texs, texels=h.texels, mat=0, n=n,
                                   wi=h.dev.buffer(wi), u=h.dev.buffer(np.ascontiguousarray(u, np.float32)), out=ob))
    cl.enqueue_copy(h.dev.queue, out, ob)
    h.dev.queue.finish()
    return out[:, 0:3], out[:, 3:6], out[:, 6], out[:, 7] > 0.5


@pytest.mark.parametrize("cz", [0.9, 0.3, -0.6])
def test_thindielectric(h, cz):
    """Reflection with the sheet's probability R = F + (1 - F)^2 F / (1 - F^2) (binomial
    test), else straight through; weights the two tints, in both transport modes alike;
    both faces alike; nothing to evaluate."""
    from scipy.stats import binomtest
    m = blank_material()
    m["type"] = BSDF_TYPES["thindielectric"]
    m["ior"] = 1.5
    m["c1"] = (0.9, 0.8, 0.7)
    m["c2"] = (0.5, 0.6, 0.3)
    mats = h.dev.buffer(m)
    wi = np.array([math.sqrt(1 - cz * cz), 0.0, cz])
    F = _fresnel_dielectric(abs(cz), 1.5)
    R = F + (1 - F) ** 2 * F / (1 - F * F)
    n = 200_000
    wo, weight, pdf, delta = _sample_on(h, mats, wi, _uniform(n, 91 + int(10 * cz)))
    assert np.all(delta)
    refl = wo[:, 2] * cz > 0
    assert binomtest(int(refl.sum()), n, R).pvalue > 1e-3, (refl.mean(), R)
    np.testing.assert_allclose(wo[refl], np.broadcast_to([-wi[0], -wi[1], wi[2]], (int(refl.sum()), 3)), atol=1e-6)
    np.testing.assert_allclose(wo[~refl], np.broadcast_to(-wi, (int((~refl).sum()), 3)), atol=1e-6)
    np.testing.assert_allclose(pdf[refl], R, rtol=1e-4)
    np.testing.assert_allclose(pdf[~refl], 1 - R, rtol=1e-4)
    np.testing.assert_allclose(weight[refl], np.broadcast_to(m["c1"][0], (int(refl.sum()), 3)), rtol=1e-6)
    np.testing.assert_allclose(weight[~refl], np.broadcast_to(m["c2"][0], (int((~refl).sum()), 3)), rtol=1e-6)
    for u_lobe in (0.0, 0.999):
        r = _bidir(h, mats, 0, wi[None], -wi[None], u_lobe)
        np.testing.assert_allclose(r[0, 0, 5:8], r[0, 1, 5:8], rtol=1e-6)   # radiance == importance
        np.testing.assert_allclose(r[0, 0, :5], 0.0)                       # delta: no eval


@pytest.mark.parametrize("name", TRANSMISSIVE)
def test_rough_transmission_modes(h, name):
    """Across the interface (a above, b below and the reverse): importance is radiance
    times eta_i^2 (the IOR ratio seen from wi), the adjoint f_imp(b, a) = f_rad(a, b), the
    reverse density pdf_rev(a, b) = pdf_fwd(b, a), sample weights in the two modes differ
    by eta^2 on transmission."""
    rng = np.random.default_rng(8)
    n = 20_000
    a, b = _upper_dirs(rng, n), _upper_dirs(rng, n)
    b[:, 2] *= -1.0
    a[: n // 2, 2] *= -1.0          # half of the pairs from below
    b[: n // 2, 2] *= -1.0
    ior = float(MATERIALS[name]["ior"])
    eta_i = np.where(a[:, 2] > 0, ior, 1.0 / ior)[:, None]
    ab = _bidir(h, h.mats, MAT_INDEX[name], a, b, 0.999)
    ba = _bidir(h, h.mats, MAT_INDEX[name], b, a, 0.999)
    rad, imp = ab[:, 0, :3], ab[:, 1, :3]
    assert np.count_nonzero(rad[:, 0]) > n // 20
    np.testing.assert_allclose(imp, rad * eta_i ** 2, rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(ba[:, 1, :3], rad, rtol=2e-3, atol=1e-6 * rad.max())
    np.testing.assert_allclose(ab[:, 0, 4], ba[:, 0, 3], rtol=2e-3, atol=1e-6 * ab[:, 0, 3].max())
    wr, wimp = ab[:, 0, 5:8], ab[:, 1, 5:8]
    moved = wr[:, 0] > 0
    ratio = wimp[moved, 0] / wr[moved, 0]
    assert np.all(np.isclose(ratio, eta_i[moved, 0] ** 2, rtol=1e-5) | np.isclose(ratio, 1.0, rtol=1e-5))


@pytest.mark.parametrize("inner", ["diffuse", "dielectric"])
def test_mask(h, inner):
    """Mitsuba's mask (opacity a = 0.35) on a diffuse and on a delta BSDF: pass-through
    wo = -wi with probability 1 - a and weight 1 (binomial test), the BSDF's own lobes
    otherwise with their weights and densities times a, eval times a, the pass-through's
    delta lobe found with its densities."""
    from scipy.stats import binomtest
    a = 0.35
    m = blank_material(2)
    m["type"] = BSDF_TYPES[inner]
    m["c0"] = (0.6, 0.4, 0.2)
    m["c1"] = m["c2"] = (1.0, 1.0, 1.0)
    m["ior"] = 1.5
    m["opacity"] = (1.0, a)
    mats = h.dev.buffer(m)
    wi = _wi(40.0)
    n = 100_000
    u = _uniform(n, 123)
    wo, weight, pdf, delta = _sample_on(h, h.dev.buffer(m[1:]), wi, u)
    wo1, weight1, pdf1, delta1 = _sample_on(h, h.dev.buffer(m[:1]), wi, np.column_stack([u[:, 0] / a, u[:, 1:]]))
    through = np.all(np.isclose(wo, -wi, atol=1e-6), axis=1) & delta
    assert binomtest(int(through.sum()), n, 1 - a).pvalue > 1e-3
    np.testing.assert_array_equal(through, u[:, 0] >= a)
    np.testing.assert_allclose(weight[through], 1.0)
    np.testing.assert_allclose(pdf[through], 1 - a, rtol=1e-6)
    own = ~through & (pdf > 0)
    np.testing.assert_allclose(wo[own], wo1[own], atol=1e-6)
    np.testing.assert_allclose(weight[own], weight1[own], rtol=1e-5)
    np.testing.assert_allclose(pdf[own], a * pdf1[own], rtol=1e-5)
    b = _upper_dirs(np.random.default_rng(5), 100)
    r0 = _bidir(h, mats, 0, np.tile(wi, (100, 1)), b, 0.0)
    r1 = _bidir(h, mats, 1, np.tile(wi, (100, 1)), b, 0.0)
    np.testing.assert_allclose(r1[:, :, :5], a * r0[:, :, :5], rtol=1e-5, atol=1e-9)


@pytest.mark.parametrize("kind", ["roughconductor", "roughdielectric"])
def test_textured_alpha(h, kind):
    """alpha from a texture (Material.tex_alpha, its red channel) evaluates and samples as
    the same alpha given as a number."""
    from mltcl.compile import TEX_CHECKER
    tex = L.TEXTURE.zeros(1)
    tex["type"] = TEX_CHECKER
    tex["to_uv"] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    tex["color0"] = tex["color1"] = (0.3, 0.9, 0.9)
    m = np.concatenate([np.atleast_1d(_material(kind, alpha=0.3, distribution="ggx"))] * 2)
    m[1]["alpha"] = m[1]["alpha_v"] = 0.0
    m[1]["tex_alpha"] = 0
    mats = h.dev.buffer(m)
    rng = np.random.default_rng(21)
    a, b = _upper_dirs(rng, 2000), _upper_dirs(rng, 2000)
    if kind == "roughdielectric":
        b[::2, 2] *= -1.0
    r0 = _bidir(h, mats, 0, a, b, 0.4, texs=h.dev.buffer(tex))
    r1 = _bidir(h, mats, 1, a, b, 0.4, texs=h.dev.buffer(tex))
    assert np.count_nonzero(r0[:, 0, 0]) > 500
    np.testing.assert_array_equal(r1, r0)


# --------------------------------------------------------------------- 6. Mitsuba 0.6 BSDFs
def _oren_nayar(rho, alpha, wi, wo, fast):
    """Oren and Nayar 1994 (their eq. 30 with the interreflection term; fast: the qualitative
    model, their eq. 32) with 0.6's sigma = alpha / sqrt(2), written over the angles."""
    s2 = alpha * alpha / 2.0
    ti, to = np.arccos(wi[:, 2]), np.arccos(wo[:, 2])
    dphi = np.arctan2(wo[:, 1], wo[:, 0]) - np.arctan2(wi[:, 1], wi[:, 0])
    cd = np.cos(dphi)
    a, b = np.maximum(ti, to), np.minimum(ti, to)
    c1 = 1 - 0.5 * s2 / (s2 + 0.33)
    if fast:
        v = c1 + 0.45 * s2 / (s2 + 0.09) * np.maximum(cd, 0) * np.sin(a) * np.tan(b)
        return rho[None, :] * v[:, None] / np.pi
    c2 = np.where(cd >= 0, 0.45 * s2 / (s2 + 0.09) * np.sin(a),
                  0.45 * s2 / (s2 + 0.09) * (np.sin(a) - (2 * b / np.pi) ** 3))
    c3 = 0.125 * s2 / (s2 + 0.09) * (4 * a * b / np.pi ** 2) ** 2
    l1 = c1 + cd * c2 * np.tan(b) + (1 - np.abs(cd)) * c3 * np.tan((a + b) / 2)
    l2 = 0.17 * s2 / (s2 + 0.13) * (1 - cd * (2 * b / np.pi) ** 2)
    return (rho[None, :] * l1[:, None] + rho[None, :] ** 2 * l2[:, None]) / np.pi


@pytest.mark.parametrize("name", ["roughdiffuse", "roughdiffuse-fast"])
def test_oren_nayar_formula(h, name):
    """roughdiffuse evaluates to Oren-Nayar's published model (0.6's alpha -> sigma), its
    density the cosine-weighted one, and is diffuse again as alpha -> 0."""
    m = MATERIALS[name]
    rng = np.random.default_rng(17)
    n = 5000
    a, b = _upper_dirs(rng, n), _upper_dirs(rng, n)
    f, pdf = h.eval(name, a.astype(np.float32), b.astype(np.float32))
    ref = _oren_nayar(np.asarray(m["c0"], float), float(m["alpha"]), a, b, name.endswith("fast"))
    np.testing.assert_allclose(f, ref * b[:, 2:3], rtol=2e-4, atol=1e-7)
    np.testing.assert_allclose(pdf, b[:, 2] / np.pi, rtol=1e-5)
    # the roughness changes the image: away from Lambert by more than 5% somewhere
    assert np.max(np.abs(f / (np.asarray(m["c0"]) / np.pi * b[:, 2:3]) - 1.0)) > 0.05
    smooth = m.copy()
    smooth["alpha"] = 0.0
    r = _bidir(h, h.dev.buffer(smooth), 0, a, b, 0.3)
    np.testing.assert_allclose(r[:, 0, :3], np.asarray(m["c0"])[None, :] / np.pi * np.ones((n, 1)), rtol=1e-5)


def test_roughdiffuse_textured_alpha(h):
    """A textured alpha reads the mean of the texture's RGB (0.6's Texture::eval().average())."""
    from mltcl.compile import TEX_CHECKER
    tex = L.TEXTURE.zeros(1)
    tex["type"] = TEX_CHECKER
    tex["to_uv"] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    tex["color0"] = tex["color1"] = (0.2, 0.5, 0.8)
    m = np.concatenate([np.atleast_1d(MATERIALS["roughdiffuse"])] * 2)
    m[0]["alpha"] = 0.5
    m[1]["alpha"] = 0.0
    m[1]["tex_alpha"] = 0
    mats = h.dev.buffer(m)
    rng = np.random.default_rng(22)
    a, b = _upper_dirs(rng, 2000), _upper_dirs(rng, 2000)
    r0 = _bidir(h, mats, 0, a, b, 0.4, texs=h.dev.buffer(tex))
    r1 = _bidir(h, mats, 1, a, b, 0.4, texs=h.dev.buffer(tex))
    np.testing.assert_allclose(r1, r0, rtol=1e-6, atol=1e-9)


def _phong_ward(name, wi, wo):
    """f of Mitsuba 0.6's phong and ward, written over the angles: phong's lobe over the angle
    to the mirror direction, ward's over the half vector's zenith and azimuth."""
    m = MATERIALS[name]
    kd, ks = np.asarray(m["c0"], float), np.asarray(m["c1"], float)
    ci, co = wi[:, 2], wo[:, 2]
    if name.startswith("phong"):
        n = float(m["alpha"])
        ang = np.arccos(np.clip(np.sum(wo * (wi * [-1, -1, 1]), 1), -1, 1))
        spec = np.where(ang < np.pi / 2, (n + 2) / (2 * np.pi) * np.cos(ang) ** n, 0.0)
    else:
        au, av = float(m["alpha"]), float(m["alpha_v"])
        H = wi + wo
        th = np.arccos(H[:, 2] / np.linalg.norm(H, axis=1))
        ph = np.arctan2(H[:, 1], H[:, 0])
        e = np.exp(-np.tan(th) ** 2 * (np.cos(ph) ** 2 / au ** 2 + np.sin(ph) ** 2 / av ** 2))
        g = {0: 1 / (4 * np.pi * au * av * np.sqrt(ci * co)), 1: 1 / (4 * np.pi * au * av * ci * co),
             2: 1 / (np.pi * au * av * np.cos(th) ** 4 * np.sum(H * H, 1))}[int(m["distribution"])]
        spec = g * e
    return kd[None, :] / np.pi + ks[None, :] * spec[:, None]


@pytest.mark.parametrize("name", ["phong", "phong-sharp", "ward", "ward-duer", "ward-balanced"])
def test_phong_ward_formula(h, name):
    """phong and ward evaluate to 0.6's formulas; near the mirror direction too."""
    rng = np.random.default_rng(19)
    n = 5000
    a, b = _upper_dirs(rng, n), _upper_dirs(rng, n)
    b[: n // 2] = a[: n // 2] * [-1, -1, 1] + 0.15 * rng.normal(size=(n // 2, 3))
    b[:, 2] = np.abs(b[:, 2]) + 0.05
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    f, _ = h.eval(name, a.astype(np.float32), b.astype(np.float32))
    ref = _phong_ward(name, a, b) * b[:, 2:3]
    np.testing.assert_allclose(f, ref, rtol=2e-3, atol=1e-6 * ref.max())
    spec = ref - np.asarray(MATERIALS[name]["c0"])[None, :] / np.pi * b[:, 2:3]
    assert np.count_nonzero(spec[:, 0] > 0.5 * ref[:, 0]) > n // 20   # the glossy lobe is exercised


@pytest.mark.parametrize("name,theta", [c for c in CASES if c[0].startswith("coating")])
def test_coating_lobes(h, name, theta):
    """coating: the specular lobe's discrete probability (binomial test), mirror direction and
    weight ks F_i / P_s; the nested lobe's f cos against 0.6's formula evaluated through the
    nested material itself at the refracted directions."""
    from scipy.stats import binomtest
    m = MATERIALS[name]
    eta, s = float(m["ior"]), float(m["spec_weight"])
    wi = _wi(theta)
    n = 200_000
    wo, weight, pdf, delta = h.sample(name, wi, _uniform(n, 57 + int(theta)))
    F = _fresnel_dielectric(wi[2], eta)
    ps = F * s / (F * s + (1 - F) * (1 - s))
    k = int(delta.sum())
    assert binomtest(k, n, ps).pvalue > ALPHA_SUB, (k / n, ps)
    assert np.allclose(wo[delta], [-wi[0], -wi[1], wi[2]], atol=1e-6)
    np.testing.assert_allclose(pdf[delta], ps, rtol=1e-4)
    np.testing.assert_allclose(weight[delta], np.broadcast_to(np.asarray(m["c1"]) * F / ps, (k, 3)), rtol=1e-4)
    # the nested lobe
    rng = np.random.default_rng(23)
    a, b = np.tile(wi, (4000, 1)), _upper_dirs(rng, 4000)
    f, p = h.eval(name, a.astype(np.float32), b.astype(np.float32))
    def refr(w):
        st2 = (1 - w[:, 2] ** 2) / eta ** 2
        return np.column_stack([w[:, 0] / eta, w[:, 1] / eta, np.sqrt(1 - st2)])
    ai, bi = refr(a), refr(b)
    sub = NAMES[int(m["sub0"])]
    fn, pn = h.eval(sub, ai.astype(np.float32), bi.astype(np.float32))
    Fi, Fo = _fresnel_dielectric(a[:, 2], eta), _fresnel_dielectric(b[:, 2], eta)
    att = np.exp(-np.asarray(m["c2"])[None, :] * (1 / ai[:, 2:3] + 1 / bi[:, 2:3]))
    comp = b[:, 2:3] / (eta ** 2 * bi[:, 2:3])
    ref = fn * att * ((1 - Fi) * (1 - Fo))[:, None] * comp
    np.testing.assert_allclose(f, ref, rtol=2e-4, atol=1e-6 * ref.max())
    np.testing.assert_allclose(p, pn * comp[:, 0] * (1 - ps), rtol=2e-4, atol=1e-6 * p.max())
    assert np.count_nonzero(ref[:, 0] > 1e-3 * ref.max()) > 1000
