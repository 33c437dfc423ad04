"""Spectra and colours -> linear RGB, as Mitsuba 3's RGB variants convert them.

A ``<spectrum>`` of ``wavelength:value`` pairs is a piecewise linear function of the
wavelength (nm), zero outside the wavelengths given. It is integrated against the CIE 1931
colour matching functions, by Mitsuba 3's rule (``spectrum_list_to_srgb``): 1000 evenly
spaced wavelengths over 360..830 nm, each weighted by 470/1000 nm, then XYZ -> linear
Rec. 709 RGB. The context decides two things, as in Mitsuba 3:

* a reflectance (a bsdf's or texture's colour, also ``eta``/``k``) is seen under the D65
  illuminant, so a flat spectrum of 1 is white (1, 1, 1); an illuminant (an emitter's
  ``radiance``/``intensity``/``irradiance``) is integrated alone, so a flat spectrum of 1
  is the RGB of the equal-energy white, about (1.205, 0.948, 0.909);
* a reflectance is clamped to [0, 1]; ``eta``/``k`` and illuminants only to >= 0.

A uniform ``<spectrum value="x"/>`` is x times the RGB of a flat spectrum of 1 in its
context (x grey for a reflectance). A blackbody is Planck's law in W/(m^2 sr nm),
converted as an illuminant. Colours written as sRGB (``<srgb>``, Mitsuba 0.6) are decoded
with the sRGB transfer function; ``#rrggbb`` is each byte / 255 (in ``<srgb>`` then decoded
too, as Mitsuba 0.6 reads it).
"""
from __future__ import annotations

import numpy as np

from ..tonemap import srgb_to_linear
from .nodes import scene_error
from .values import parse_float, parse_floats, required_attr

#: the wavelength range of the tables and of the integration (nm)
CIE_MIN, CIE_MAX = 360.0, 830.0
#: integration steps over [CIE_MIN, CIE_MAX] (Mitsuba 3's spectrum_list_to_srgb)
INTEGRATION_STEPS = 1000
#: the integral of CIE_Y over 360..830 nm as Mitsuba 3 states it: the CMFs are divided by it
#: so that a flat spectrum of 1 has luminance 1
CIE_Y_INTEGRAL = 106.7502593994140625
#: the integral of CIE_Y / CIE_Y_INTEGRAL * D65 over 360..830 nm (Mitsuba 3's normalisation
#: of D65 to luminance 1)
D65_INTEGRAL = 98.99741751876255

# CIE 1931 2-degree standard observer colour matching functions and the CIE D65 illuminant
# (relative spectral power, 100 at 560 nm), 360..830 nm in 5 nm steps: the standard tables.
CIE_X = np.array([
    0.0001299, 0.0002321, 0.0004149, 0.0007416, 0.001368, 0.002236, 0.004243, 0.00765,
    0.01431, 0.02319, 0.04351, 0.07763, 0.13438, 0.21477, 0.2839, 0.3285,
    0.34828, 0.34806, 0.3362, 0.3187, 0.2908, 0.2511, 0.19536, 0.1421,
    0.09564, 0.05795001, 0.03201, 0.0147, 0.0049, 0.0024, 0.0093, 0.0291,
    0.06327, 0.1096, 0.1655, 0.2257499, 0.2904, 0.3597, 0.4334499, 0.5120501,
    0.5945, 0.6784, 0.7621, 0.8425, 0.9163, 0.9786, 1.0263, 1.0567,
    1.0622, 1.0456, 1.0026, 0.9384, 0.8544499, 0.7514, 0.6424, 0.5419,
    0.4479, 0.3608, 0.2835, 0.2187, 0.1649, 0.1212, 0.0874, 0.0636,
    0.04677, 0.0329, 0.0227, 0.01584, 0.01135916, 0.008110916, 0.005790346, 0.004109457,
    0.002899327, 0.00204919, 0.001439971, 0.0009999493, 0.0006900786, 0.0004760213, 0.0003323011, 0.0002348261,
    0.0001661505, 0.000117413, 8.307527e-05, 5.870652e-05, 4.150994e-05, 2.935326e-05, 2.067383e-05, 1.455977e-05,
    1.025398e-05, 7.221456e-06, 5.085868e-06, 3.581652e-06, 2.522525e-06, 1.776509e-06, 1.251141e-06,
])
CIE_Y = np.array([
    3.917e-06, 6.965e-06, 1.239e-05, 2.202e-05, 3.9e-05, 6.4e-05, 0.00012, 0.000217,
    0.000396, 0.00064, 0.00121, 0.00218, 0.004, 0.0073, 0.0116, 0.01684,
    0.023, 0.0298, 0.038, 0.048, 0.06, 0.0739, 0.09098, 0.1126,
    0.13902, 0.1693, 0.20802, 0.2586, 0.323, 0.4073, 0.503, 0.6082,
    0.71, 0.7932, 0.862, 0.9148501, 0.954, 0.9803, 0.9949501, 1,
    0.995, 0.9786, 0.952, 0.9154, 0.87, 0.8163, 0.757, 0.6949,
    0.631, 0.5668, 0.503, 0.4412, 0.381, 0.321, 0.265, 0.217,
    0.175, 0.1382, 0.107, 0.0816, 0.061, 0.04458, 0.032, 0.0232,
    0.017, 0.01192, 0.00821, 0.005723, 0.004102, 0.002929, 0.002091, 0.001484,
    0.001047, 0.00074, 0.00052, 0.0003611, 0.0002492, 0.0001719, 0.00012, 8.48e-05,
    6e-05, 4.24e-05, 3e-05, 2.12e-05, 1.499e-05, 1.06e-05, 7.4657e-06, 5.2578e-06,
    3.7029e-06, 2.6078e-06, 1.8366e-06, 1.2934e-06, 9.1093e-07, 6.4153e-07, 4.5181e-07,
])
CIE_Z = np.array([
    0.0006061, 0.001086, 0.001946, 0.003486, 0.006450001, 0.01054999, 0.02005001, 0.03621,
    0.06785001, 0.1102, 0.2074, 0.3713, 0.6456, 1.03905, 1.3856, 1.62296,
    1.74706, 1.7826, 1.77211, 1.7441, 1.6692, 1.5281, 1.28764, 1.0419,
    0.8129501, 0.6162, 0.46518, 0.3533, 0.272, 0.2123, 0.1582, 0.1117,
    0.07824999, 0.05725001, 0.04216, 0.02984, 0.0203, 0.0134, 0.008749999, 0.005749999,
    0.0039, 0.002749999, 0.0021, 0.0018, 0.001650001, 0.0014, 0.0011, 0.001,
    0.0008, 0.0006, 0.00034, 0.00024, 0.00019, 0.0001, 4.999999e-05, 3e-05,
    2e-05, 1e-05, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0,
])
D65 = np.array([
    46.6383, 49.3637, 52.0891, 51.0323, 49.9755, 52.3118, 54.6482, 68.7015,
    82.7549, 87.1204, 91.486, 92.4589, 93.4318, 90.057, 86.6823, 95.7736,
    104.865, 110.936, 117.008, 117.41, 117.812, 116.336, 114.861, 115.392,
    115.923, 112.367, 108.811, 109.082, 109.354, 108.578, 107.802, 106.296,
    104.79, 106.239, 107.689, 106.047, 104.405, 104.225, 104.046, 102.023,
    100, 98.1671, 96.3342, 96.0611, 95.788, 92.2368, 88.6856, 89.3459,
    90.0062, 89.8026, 89.5991, 88.6489, 87.6987, 85.4936, 83.2886, 83.4939,
    83.6992, 81.863, 80.0268, 80.1207, 80.2146, 81.2462, 82.2778, 80.281,
    78.2842, 74.0027, 69.7213, 70.6652, 71.6091, 72.979, 74.349, 67.9765,
    61.604, 65.7448, 69.8856, 72.4863, 75.087, 69.3398, 63.5927, 55.0054,
    46.4182, 56.6118, 66.8054, 65.0941, 63.3828, 63.8434, 64.304, 61.8779,
    59.4519, 55.7054, 51.959, 54.6998, 57.4406, 58.8765, 60.3125,
])
CIE_WAVELENGTHS = np.linspace(CIE_MIN, CIE_MAX, len(CIE_Y))

#: XYZ -> linear Rec. 709 (sRGB primaries, D65 white) RGB
XYZ_TO_RGB = np.array([[3.240479, -1.537150, -0.498535],
                       [-0.969256, 1.875991, 0.041556],
                       [0.055648, -0.204043, 1.057311]])

#: what a colour stands for: a reflectance, an unbounded bsdf parameter (eta, k) or light
REFLECTANCE, UNBOUNDED, ILLUMINANT = "reflectance", "unbounded", "illuminant"


def _cmf(w: np.ndarray) -> np.ndarray:
    """(N, 3) CIE XYZ matching functions at wavelengths ``w`` (linear between the table's
    5 nm steps), divided by CIE_Y_INTEGRAL."""
    return np.stack([np.interp(w, CIE_WAVELENGTHS, c) for c in (CIE_X, CIE_Y, CIE_Z)], 1) / CIE_Y_INTEGRAL


def _integration_wavelengths() -> np.ndarray:
    return CIE_MIN + np.arange(INTEGRATION_STEPS) / (INTEGRATION_STEPS - 1) * (CIE_MAX - CIE_MIN)


def _clamp(rgb: np.ndarray, kind: str) -> np.ndarray:
    rgb = np.maximum(rgb, 0.0)
    return np.minimum(rgb, 1.0) if kind == REFLECTANCE else rgb


def spectrum_to_rgb(wavelengths, values, kind: str = REFLECTANCE) -> np.ndarray:
    """Linear RGB of the piecewise linear spectrum through (wavelengths[i], values[i])
    (increasing wavelengths in nm; zero outside them), in context ``kind``."""
    wl = np.asarray(wavelengths, np.float64)
    v = np.asarray(values, np.float64)
    w = _integration_wavelengths()
    inside = (w >= wl[0]) & (w <= wl[-1])
    f = np.where(inside, np.interp(w, wl, v), 0.0)
    if kind != ILLUMINANT:
        f = f * np.interp(w, CIE_WAVELENGTHS, D65) / D65_INTEGRAL
    xyz = (_cmf(w) * f[:, None]).sum(0) * ((CIE_MAX - CIE_MIN) / INTEGRATION_STEPS)
    return _clamp(XYZ_TO_RGB @ xyz, kind)


def uniform_to_rgb(value: float, kind: str = REFLECTANCE) -> np.ndarray:
    """Linear RGB of a flat spectrum of ``value``: grey for a reflectance; for light,
    ``value`` times the RGB of the equal-energy white."""
    if kind != ILLUMINANT:
        return np.full(3, float(value))
    return float(value) * spectrum_to_rgb([CIE_MIN, CIE_MAX], [1.0, 1.0], ILLUMINANT)


def planck(wavelength_nm, temperature: float) -> np.ndarray:
    """Black body spectral radiance in W / (m^2 sr nm) at ``wavelength_nm`` (Planck's law)."""
    lam = np.asarray(wavelength_nm, np.float64) * 1e-9
    from scipy import constants     # imported on use: scipy.constants takes ~0.2 s to import
    h, c, k = constants.h, constants.c, constants.k
    return 1e-9 * 2.0 * h * c * c / (lam ** 5 * np.expm1(h * c / (lam * k * temperature)))


def blackbody_to_rgb(temperature: float) -> np.ndarray:
    """Linear RGB of a black body at ``temperature`` kelvin (an illuminant, W/(m^2 sr nm))."""
    w = _integration_wavelengths()
    return spectrum_to_rgb(w, planck(w, temperature), ILLUMINANT)


def hex_color(s: str):
    """``#rrggbb`` -> its three bytes / 255, or None when ``s`` is not of that form."""
    s = s.strip()
    if len(s) != 7 or s[0] != "#":
        return None
    try:
        n = int(s[1:], 16)
    except ValueError:
        return None
    return np.array([(n >> 16) & 255, (n >> 8) & 255, n & 255], np.float64) / 255.0


def srgb_decode(rgb) -> np.ndarray:
    """sRGB-encoded values -> linear RGB (the sRGB transfer function)."""
    return np.asarray(srgb_to_linear(np.asarray(rgb, np.float64)), np.float64)


# ----------------------------------------------------------------------------- scene elements
#: the elements that give a colour property its value
COLOR_TAGS = ("rgb", "srgb", "float", "spectrum", "blackbody")


def color_element(c, kind: str, what: str) -> np.ndarray:
    """The linear RGB of colour element ``c`` (one of COLOR_TAGS) in context ``kind``;
    errors name ``what`` (the property) and the element's file:line."""
    if c.tag in ("rgb", "srgb"):
        s = required_attr(c, "value", what)
        rgb = hex_color(s)
        if rgb is None and s.strip().startswith("#"):
            raise scene_error(c, f'{what}: "{s}" is not a colour "#rrggbb" (six hexadecimal digits)')
        if rgb is None:
            rgb = _numbers(c, s, what, (1, 3))
        return srgb_decode(rgb) if c.tag == "srgb" else rgb
    if c.tag == "float":
        return _numbers(c, required_attr(c, "value", what), what, (1, 3))
    if c.tag == "blackbody":
        return blackbody_to_rgb(_temperature(c, c.attrs.get("temperature"), what)) * \
            parse_float(c, c.attrs.get("scale", "1"), f"{what}: scale")
    if "type" in c.attrs:
        return _spectrum_plugin(c, kind, what)
    if "filename" in c.attrs:
        if "value" in c.attrs:
            raise scene_error(c, f'{what}: <spectrum> takes "value" or "filename", not both')
        wl, v = _spd_file(c, c.path_of(c.attrs["filename"]), what)
        return spectrum_to_rgb(wl, v, kind)
    s = required_attr(c, "value", what)
    if ":" in s:
        wl, v = _pairs(c, s, what)
        return spectrum_to_rgb(wl, v, kind)
    if len(parse_floats(c, s, what)) == 1:
        return uniform_to_rgb(parse_float(c, s, what), kind)
    return _numbers(c, s, what, (3,))      # three values: RGB (Mitsuba 0.6's RGB build)


def _numbers(c, s, what, counts):
    vals = parse_floats(c, s, what)
    if len(vals) not in counts:
        want = " or ".join(str(n) for n in counts)
        raise scene_error(c, f'{what}: <{c.tag}> needs {want} values'
                             + (' or wavelength:value pairs' if c.tag == "spectrum" else "") + f', got "{s}"')
    return np.array(vals * 3 if len(vals) == 1 else vals, np.float64)


def _check_wavelengths(c, wl, v, what, where):
    if len(wl) < 2:
        raise scene_error(c, f"{what}: a spectrum needs at least two wavelength:value pairs{where}")
    if np.any(np.diff(wl) <= 0):
        raise scene_error(c, f"{what}: the wavelengths of a spectrum must increase{where}")
    return np.array(wl, np.float64), np.array(v, np.float64)


def _pairs(c, s, what):
    wl, v = [], []
    for tok in s.replace(",", " ").split():
        a, sep, b = tok.partition(":")
        try:
            if not sep:
                raise ValueError
            wl.append(float(a))
            v.append(float(b))
        except ValueError:
            raise scene_error(c, f'{what}: "{tok}" is not a wavelength:value pair (e.g. "550:0.5")')
        if not (np.isfinite(wl[-1]) and np.isfinite(v[-1])):
            raise scene_error(c, f'{what}: "{tok}" is not finite')
    return _check_wavelengths(c, wl, v, what, "")


def _spd_file(c, path, what):
    """A spectrum file: one "wavelength value" pair per line, ``#`` starts a comment."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            lines = fh.read().splitlines()
    except OSError as e:
        raise scene_error(c, f'{what}: cannot read spectrum file "{path}": {e.strerror or e}')
    wl, v = [], []
    for i, line in enumerate(lines, 1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        try:
            if len(parts) != 2:
                raise ValueError
            wl.append(float(parts[0]))
            v.append(float(parts[1]))
        except ValueError:
            raise scene_error(c, f'{what}: {path}:{i}: expected "wavelength value", got "{line.strip()}"')
    return _check_wavelengths(c, wl, v, what, f' (file "{path}")')


def _temperature(c, s, what):
    if s is None:
        raise scene_error(c, f'{what}: <{c.tag}> needs a "temperature" (kelvin)')
    s = s.strip()
    t = parse_float(c, s[:-1] if s[-1:] in ("K", "k") else s, f"{what}: temperature")
    if not t > 0:
        raise scene_error(c, f"{what}: the temperature must be > 0 K, got {s}")
    return t


def _spectrum_plugin(c, kind, what):
    """Mitsuba 3's spectrum plugins written as ``<spectrum type=... name=...>`` with
    nested properties: blackbody (temperature) and uniform (value)."""
    t = c.attrs["type"]
    props = {}
    for ch in c.children:
        if ch.tag != "float" or "name" not in ch.attrs:
            raise scene_error(ch, f'{what}: <spectrum type="{t}"> takes <float name=... value=...> only')
        props[ch.attrs["name"]] = ch
    known = {"blackbody": ("temperature",), "uniform": ("value",)}
    if t not in known:
        raise scene_error(c, f'{what}: unsupported spectrum type "{t}"; supported: blackbody, uniform '
                             '(or <spectrum value="wavelength:value, ..."/>)')
    for n, ch in props.items():
        if n not in known[t]:
            raise scene_error(ch, f'{what}: <spectrum type="{t}">: unknown property "{n}"; known: '
                                  + ", ".join(known[t]))
    name = known[t][0]
    if name not in props:
        raise scene_error(c, f'{what}: <spectrum type="{t}"> needs <float name="{name}">')
    if t == "blackbody":
        return blackbody_to_rgb(_temperature(props[name], required_attr(props[name], "value", what), what))
    return uniform_to_rgb(parse_float(props[name], required_attr(props[name], "value", what), what), kind)
