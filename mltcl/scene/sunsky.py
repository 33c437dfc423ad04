"""The Hosek-Wilkie 2012 RGB sky model and a sun disk, baked on the host into a lat-long
radiance image in Mitsuba 3's envmap convention (mltcl's envmap then lights, samples and
importance-samples it in every integrator).

Sky: L(theta, gamma) = (1 + A exp(B / (cos theta + 0.01)))
                       * (C + D exp(E gamma) + F cos^2 gamma + G chi(H, gamma) + I sqrt(cos theta)) * L_M
with chi(H, gamma) = (1 + cos^2 gamma) / (1 + H^2 - 2 H cos gamma)^1.5, theta the angle to the
zenith, gamma the angle to the sun; the nine parameters and L_M are quintic Bezier curves in
x = (solar elevation / (pi/2))^(1/3) (6 control points), linear in turbidity (1..10) and in
ground albedo (0..1) per channel (data/hosek_rgb.npz, see data/README.md), and the result is
multiplied by Mitsuba 3's RGB normalisation 1/106.75026 (MI_CIE_Y_NORMALIZATION), as Mitsuba
3's sunsky does. Below the horizon the sky is black; the image's horizon row holds half the
horizon's radiance (bilinear lookups between it and the black row below then integrate to
Mitsuba's sharp cut).

Sun: a disk of half-angle sun_aperture/2 around the sun direction, of uniform radiance: Mitsuba
3's RGB sun (its default, complex_sun false) tabulated over turbidity and solar elevation
(data/README.md), linear in both; a wider or narrower aperture keeps the disk's power, as in
Mitsuba 3. Its power (radiance x the disk's solid angle) is
deposited into the texels the disk covers (by 16 x 16 supersampling of each texel near the
sun), so the baked sun carries the disk's power whatever the resolution.
"""
from __future__ import annotations

import functools
import math
import os

import numpy as np

#: Mitsuba 3's normalisation of the model's RGB output (MI_CIE_Y_NORMALIZATION)
RGB_NORMALIZATION = 1.0 / 106.7502593994140625
#: Mitsuba 3's default sun aperture, degrees (the full angle of the disk; the tabulated sun's)
SUN_APERTURE = 0.5358
#: Mitsuba 3's default place and time (Tokyo, 10 July 2010, 15:00 local time)
DEFAULT_WHEN = dict(latitude=35.6894, longitude=139.6917, timezone=9.0, year=2010, month=7, day=10,
                    hour=15.0, minute=0.0, second=0.0)
_DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "hosek_rgb.npz")


@functools.lru_cache(maxsize=1)
def _tables():
    with np.load(_DATA) as f:
        return f["params"], f["radiance"], f["sun_radiance"], f["sun_elevation_deg"]


def sun_radiance(turbidity: float, elevation: float) -> np.ndarray:
    """RGB radiance of the sun disk at the default aperture (0 below the horizon)."""
    _, _, sun, grid = _tables()
    if elevation < 0.0:
        return np.zeros(3)
    t = min(max(turbidity, 1.0), 10.0) - 1.0
    t0 = min(int(t), 8)
    per_t = np.stack([[np.interp(math.degrees(elevation), grid, sun[k, :, c]) for c in range(3)]
                      for k in (t0, t0 + 1)])
    return (1.0 - (t - t0)) * per_t[0] + (t - t0) * per_t[1]


def _bezier(ctrl: np.ndarray, x: float) -> np.ndarray:
    """Quintic Bezier in x over the control points on axis -2 (params) or -1 (radiance)."""
    w = np.array([math.comb(5, k) * x ** k * (1.0 - x) ** (5 - k) for k in range(6)])
    return np.tensordot(w, ctrl, axes=([0], [0]))


def sky_coefficients(turbidity: float, albedo, elevation: float):
    """The nine parameters (3, 9) and L_M (3,) per RGB channel for a sun ``elevation``
    radians above the horizon (clamped to [0, pi/2])."""
    params, rad = _tables()[:2]
    x = (min(max(elevation, 0.0), 0.5 * math.pi) / (0.5 * math.pi)) ** (1.0 / 3.0)
    t0 = int(math.floor(turbidity))
    t0 = min(max(t0, 1), 10)
    ft = turbidity - t0
    t1 = min(t0 + 1, 10)
    albedo = np.broadcast_to(np.asarray(albedo, float), (3,))
    P, R = np.zeros((3, 9)), np.zeros(3)
    for c in range(3):
        for a, wa in ((0, 1.0 - albedo[c]), (1, albedo[c])):
            for t, wt in ((t0, 1.0 - ft), (t1, ft)):
                if wa * wt == 0.0:
                    continue
                P[c] += wa * wt * _bezier(params[c, a, t - 1], x)
                R[c] += wa * wt * _bezier(rad[c, a, t - 1], x)
    return P, R


def sky_radiance(d: np.ndarray, sun: np.ndarray, P: np.ndarray, R: np.ndarray) -> np.ndarray:
    """RGB sky radiance (N, 3) towards unit directions ``d`` (N, 3) in the sky's frame (+z up),
    sun direction ``sun`` (3,); 0 below the horizon."""
    cos_t = d[:, 2]
    up = cos_t >= 0.0
    ct = np.clip(cos_t, 0.0, 1.0)[:, None]
    cos_g = np.clip(d @ sun, -1.0, 1.0)[:, None]
    g = np.arccos(cos_g)
    A, B, C, D, E, F, G, I, H = (P[:, k][None, :] for k in range(9))
    chi = (1.0 + cos_g ** 2) / (1.0 + H ** 2 - 2.0 * H * cos_g) ** 1.5
    L = (1.0 + A * np.exp(B / (ct + 0.01))) * (C + D * np.exp(E * g) + F * cos_g ** 2 + G * chi
                                               + I * np.sqrt(ct)) * R[None, :]
    return np.where(up[:, None], np.maximum(L, 0.0), 0.0) * RGB_NORMALIZATION


def sun_position(when: dict, legacy: bool = False) -> np.ndarray:
    """The unit direction to the sun in the sky frame (+z up) for a place and time
    (Blanco-Muriel et al. 2001, "Computing the solar vector"): Mitsuba 3's sunsky's
    direction, or with ``legacy`` Mitsuba 0.6's (its +y-up (sin az sin zen, cos zen,
    -cos az sin zen), mapped by ENV_TO_SKY into the +z-up frame)."""
    dec_hours = when["hour"] - when["timezone"] + (when["minute"] + when["second"] / 60.0) / 60.0
    y, m, day = int(when["year"]), int(when["month"]), int(when["day"])

    def cdiv(a, b):                                        # C integer division (towards 0)
        return int(a / b)
    aux1 = cdiv(m - 14, 12)
    aux2 = (cdiv(1461 * (y + 4800 + aux1), 4) + cdiv(367 * (m - 2 - 12 * aux1), 12)
            - cdiv(3 * cdiv(y + 4900 + aux1, 100), 4) + day - 32075)
    n = aux2 - 0.5 + dec_hours / 24.0 - 2451545.0
    omega = 2.1429 - 0.0010394594 * n
    mean_lon = 4.8950630 + 0.017202791698 * n
    anomaly = 6.2400600 + 0.0172019699 * n
    ecl_lon = (mean_lon + 0.03341607 * math.sin(anomaly) + 0.00034894 * math.sin(2 * anomaly)
               - 0.0001134 - 0.0000203 * math.sin(omega))
    ecl_obl = 0.4090928 - 6.2140e-9 * n + 0.0000396 * math.cos(omega)
    ra = math.atan2(math.cos(ecl_obl) * math.sin(ecl_lon), math.cos(ecl_lon)) % (2 * math.pi)
    decl = math.asin(math.sin(ecl_obl) * math.sin(ecl_lon))
    gmst = 6.6974243242 + 0.0657098283 * n + dec_hours
    lmst = math.radians(gmst * 15.0 + when["longitude"])
    lat = math.radians(when["latitude"])
    ha = lmst - ra
    zenith = math.acos(math.cos(lat) * math.cos(ha) * math.cos(decl) + math.sin(decl) * math.sin(lat))
    azimuth = math.atan2(-math.sin(ha), math.tan(decl) * math.cos(lat) - math.sin(lat) * math.cos(ha))
    azimuth %= 2 * math.pi
    zenith += 6371.01 / 149597890.0 * math.sin(zenith)
    if legacy:
        return ENV_TO_SKY @ np.array([math.sin(azimuth) * math.sin(zenith), math.cos(zenith),
                                      -math.cos(azimuth) * math.sin(zenith)])
    phi = azimuth - math.pi
    return np.array([math.sin(zenith) * math.cos(phi), math.sin(zenith) * math.sin(phi), math.cos(zenith)])


#: envmap frame (+y up, Mitsuba 3's envmap) -> sky frame (+z up): x -> x, y -> z, z -> -y
ENV_TO_SKY = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def texel_dirs(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Envmap-frame unit directions at lat-long coordinates (u, v) (Mitsuba 3: u = atan2(x, -z)
    / 2pi, v = acos(y) / pi), mapped into the sky frame."""
    phi, theta = 2.0 * math.pi * u, math.pi * v
    s = np.sin(theta)
    d_env = np.stack([s * np.sin(phi), np.cos(theta), -s * np.cos(phi)], axis=-1)
    return d_env @ ENV_TO_SKY.T


def bake(turbidity: float, albedo, sun: np.ndarray, sky_scale: float, sun_scale: float,
         sun_aperture: float, width: int) -> np.ndarray:
    """The lat-long image (width/2 + 1 rows, width columns, RGB float32) of the sky and the sun
    disk for a unit sun direction ``sun`` in the sky frame; texels as mltcl's envmap reads
    them (columns at u = (i + 0.5) / w, rows at v = j / (h - 1), the poles on the first and
    last rows)."""
    h, w = width // 2 + 1, width
    u = (np.arange(w) + 0.5) / w
    v = np.arange(h) / (h - 1)
    uu, vv = np.meshgrid(u, v)
    sp, cp = np.sin(2.0 * math.pi * u)[None, :], np.cos(2.0 * math.pi * u)[None, :]
    st, ct = np.sin(math.pi * v)[:, None], np.cos(math.pi * v)[:, None]
    d_env = np.stack(np.broadcast_arrays(st * sp, ct, -st * cp), axis=-1).reshape(-1, 3)
    d = d_env @ ENV_TO_SKY.T                         # as texel_dirs, separably
    elevation = 0.5 * math.pi - math.acos(min(max(sun[2], -1.0), 1.0))
    P, R = sky_coefficients(turbidity, albedo, elevation)
    img = np.zeros((h * w, 3))
    if sky_scale > 0.0:
        img += sky_scale * sky_radiance(d, sun, P, R)
        # the horizon row (v = 1/2) at half its radiance: the bilinear image then carries the
        # sky's power across the two cells it joins (Mitsuba: full above, none below)
        horizon = np.nonzero(np.isclose(np.abs(d[:, 2]), 0.0, atol=1e-9))[0]
        img[horizon] *= 0.5
    if sun_scale > 0.0 and sun[2] >= 0.0:
        half = math.radians(0.5 * sun_aperture)
        power = (sun_scale * sun_radiance(turbidity, elevation)
                 * 2.0 * math.pi * (1.0 - math.cos(math.radians(0.5 * SUN_APERTURE))))
        near = np.nonzero(d @ sun >= math.cos(half + 2.5 * math.pi / (h - 1)))[0]
        k = 16
        o = (np.arange(k) + 0.5) / k - 0.5
        ou, ov = (a.ravel() for a in np.meshgrid(o / w, o / (h - 1)))
        su = uu.ravel()[near][:, None] + ou[None, :]
        sv = np.clip(vv.ravel()[near][:, None] + ov[None, :], 0.0, 1.0)
        cover = np.mean(texel_dirs(su, sv) @ sun >= math.cos(half), axis=1)
        # each texel's cell: solid angle sin(theta) du dv (2 pi^2), the poles' half cells
        cell = np.maximum(np.sin(math.pi * vv.ravel()[near]), 1e-8) * (2.0 * math.pi / w) * (math.pi / (h - 1))
        weight = cover * cell
        if weight.sum() > 0.0:
            img[near] += (cover / weight.sum())[:, None] * power[None, :]
    return img.reshape(h, w, 3).astype(np.float32)
