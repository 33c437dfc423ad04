"""``roughplastic`` (Mitsuba 3): a diffuse base under a rough dielectric coating;
kernels/scene/bsdf_roughplastic.h. The coating's transmittance table and internal
reflectance are made here as Mitsuba 3 makes them: T(mu) = the directional transmittance of
the rough interface at mu = max(1e-6, i / 63), i < 64, and R_int = 2 x the mean over the
same mu of mu times its reflectance seen from inside (IOR 1 / eta). The albedo is integrated
over the sampling domain of the microfacet normals (visible normals for GGX, D(m) cos for
Beckmann) by a midpoint rule on a GRID x GRID square."""
import numpy as np

from ..bsdf_plugin import bsdf_plugin, microfacet_props
from ..nodes import scene_error
from ..registry import builder
from ..types import Texture
from .plastic import PLASTIC_PROPS, pack_coating, plastic_props

TABLE = 64
GRID = 192


def _fresnel(c, eta):
    """Unpolarised dielectric Fresnel reflectance for cos c > 0 on the side of IOR ratio eta."""
    st2 = (1.0 - c * c) / (eta * eta)
    ct = np.sqrt(np.clip(1.0 - st2, 0.0, 1.0))
    rs = (c - eta * ct) / (c + eta * ct)
    rp = (eta * c - ct) / (eta * c + ct)
    return np.where(st2 >= 1.0, 1.0, 0.5 * (rs * rs + rp * rp))


def _g1(v, m, alpha, ggx):
    vz = v[..., 2]
    ok = (np.sum(v * m, -1) * vz) > 0
    ta2 = alpha * alpha * (v[..., 0] ** 2 + v[..., 1] ** 2) / np.maximum(vz * vz, 1e-30)
    if ggx:
        g = 2.0 / (1.0 + np.sqrt(1.0 + ta2))
    else:
        b = 1.0 / np.sqrt(np.maximum(ta2, 1e-30))
        g = np.where(b >= 1.6, 1.0, (3.535 * b + 2.181 * b * b) / (1.0 + 2.276 * b + 2.577 * b * b))
    return np.where(ok, g, 0.0)


def coating_albedo(mu, eta, alpha, ggx, transmit=False, grid=GRID):
    """Directional albedo of a rough dielectric interface's reflection (or, ``transmit``, of
    its transmission, in energy: without radiance's eta^2) at cos mu (array)."""
    u0, u1 = np.meshgrid((np.arange(grid) + 0.5) / grid, (np.arange(grid) + 0.5) / grid, indexing="ij")
    u0, u1 = u0.ravel(), u1.ravel()
    out = np.empty(len(mu))
    for k, c in enumerate(mu):
        wi = np.array([np.sqrt(max(1.0 - c * c, 0.0)), 0.0, c])
        if ggx:   # visible normals (Heitz 2018)
            vh = np.array([alpha * wi[0], alpha * wi[1], wi[2]])
            vh /= np.linalg.norm(vh)
            t1 = np.array([-vh[1], vh[0], 0.0]) if vh[0] ** 2 + vh[1] ** 2 > 0 else np.array([1.0, 0.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(vh, t1)
            r, phi = np.sqrt(u0), 2 * np.pi * u1
            p1, p2 = r * np.cos(phi), r * np.sin(phi)
            s = 0.5 * (1.0 + vh[2])
            p2 = (1.0 - s) * np.sqrt(np.maximum(1.0 - p1 * p1, 0.0)) + s * p2
            nh = p1[:, None] * t1 + p2[:, None] * t2 + np.sqrt(np.maximum(1.0 - p1 * p1 - p2 * p2, 0.0))[:, None] * vh
            m = np.stack([alpha * nh[:, 0], alpha * nh[:, 1], np.maximum(nh[:, 2], 1e-7)], -1)
        else:     # D(m) cos_m
            t2 = -alpha * alpha * np.log(1.0 - u0)
            cm = 1.0 / np.sqrt(1.0 + t2)
            sm = np.sqrt(np.maximum(1.0 - cm * cm, 0.0))
            m = np.stack([sm * np.cos(2 * np.pi * u1), sm * np.sin(2 * np.pi * u1), cm], -1)
        m /= np.linalg.norm(m, axis=-1, keepdims=True)
        wih = m @ wi
        F = _fresnel(np.clip(wih, 0.0, 1.0), eta)
        if transmit:
            ct2 = 1.0 - (1.0 - wih * wih) / (eta * eta)
            wo = m * (wih / eta - np.sqrt(np.maximum(ct2, 0.0)))[:, None] - wi / eta
            wo /= np.linalg.norm(wo, axis=-1, keepdims=True)
            w, ok = (1.0 - F) * _g1(wo, m, alpha, ggx), (wih > 0) & (ct2 > 0) & (wo[:, 2] < 0)
        else:
            wo = 2.0 * wih[:, None] * m - wi
            w, ok = F * _g1(wo, m, alpha, ggx), (wih > 0) & (wo[:, 2] > 0)
        if not ggx:
            w = w * _g1(np.broadcast_to(wi, m.shape), m, alpha, ggx) * wih / (c * m[:, 2])
        out[k] = np.mean(np.where(ok, w, 0.0))
    return out


def coating_tables(eta, alpha, ggx):
    """(T over the 64 mu, R_int) as Mitsuba 3's roughplastic precomputes them."""
    mu = np.maximum(1e-6, np.arange(TABLE) / (TABLE - 1))
    with np.errstate(divide="ignore", invalid="ignore"):   # grazing normals: masked out
        t = coating_albedo(mu, eta, alpha, ggx, transmit=True)
        r_int = 2.0 * float(np.mean(coating_albedo(mu, 1.0 / eta, alpha, ggx) * mu))
    return t, r_int


@builder("bsdf", "roughplastic", props=PLASTIC_PROPS + microfacet_props.PROPS)
def build(ld, node, p):
    b = plastic_props(ld, node, p)
    microfacet_props(ld, node, p, b)
    if isinstance(b.alpha, Texture):
        raise scene_error(p.node_of("alpha"), f"{node.what}: a textured alpha is not supported by roughplastic "
                                               "(as in Mitsuba 3: its coating tables are made for one alpha)")
    if b.alpha_v is not None and b.alpha_v != b.alpha:
        raise scene_error(p.node_of("alpha_v"), f"{node.what}: anisotropic roughness is not supported by "
                                                 "roughplastic (as in Mitsuba 3)")
    p.check()
    return b


@bsdf_plugin("roughplastic", code=7, header="scene/bsdf_roughplastic.h")
def pack(b, m, pool):
    pack_coating(b, m, pool)
    alpha = max(float(b.alpha), 1e-4)
    m["alpha"] = m["alpha_v"] = alpha
    m["distribution"] = pool.MICROFACET[b.distribution]
    t, r_int = coating_tables(float(m["ior"]), alpha, b.distribution == "ggx")
    m["fdr_int"] = r_int
    m["tex2"] = pool.add_raw(np.repeat(t[None, :, None], 3, axis=2))
