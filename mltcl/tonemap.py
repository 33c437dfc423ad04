"""Linear radiance -> display values in [0, 1] (sRGB-encoded) for PNG/JPEG, notebooks
and plots.

``display(image, exposure=0.0, tonemap="clamp")``:

1. exposure: the image times 2^exposure (stops);
2. the tone curve: ``clamp`` clips to [0, 1] (what an sRGB image of the radiance is);
   ``filmic`` is the ACES fit of Narkowicz (2015), x (2.51 x + 0.03) / (x (2.43 x + 0.59)
   + 0.14), which rolls highlights off towards 1 instead of clipping them (1 is reached
   at x ~ 7.2; 1.0 -> 0.80) and lifts the shadows and mid-tones (0.18 -> 0.27);
3. the sRGB encoding curve (IEC 61966-2-1).

NaN and infinite values become 0, negative values 0.

``linear_to_srgb`` / ``srgb_to_linear``: the exact sRGB curves (the second decodes 8-bit
textures, mltcl/scene/images.py).
"""
from __future__ import annotations

import numpy as np

from mltcl.errors import ParameterError

TONEMAPS = ("clamp", "filmic")

# Narkowicz, "ACES Filmic Tone Mapping Curve" (2015)
_ACES_A, _ACES_B, _ACES_C, _ACES_D, _ACES_E = 2.51, 0.03, 2.43, 0.59, 0.14


def _as_float(x):
    a = np.asarray(x)
    return a if np.issubdtype(a.dtype, np.floating) else a.astype(np.float64)


def srgb_to_linear(x):
    """Exact piecewise sRGB decoding (IEC 61966-2-1), vectorised; keeps float dtypes."""
    a = _as_float(x)
    xf = a.astype(np.float64)
    out = np.where(xf <= 0.04045, xf / 12.92,
                   np.power((np.maximum(xf, 0.04045) + 0.055) / 1.055, 2.4))
    return out.astype(a.dtype)


def linear_to_srgb(x):
    """Exact piecewise sRGB encoding (IEC 61966-2-1), vectorised; keeps float dtypes."""
    a = _as_float(x)
    xf = a.astype(np.float64)
    out = np.where(xf <= 0.0031308, xf * 12.92,
                   1.055 * np.power(np.maximum(xf, 0.0031308), 1.0 / 2.4) - 0.055)
    return out.astype(a.dtype)


def check_display(exposure, tonemap) -> float:
    """The exposure as a float; a ParameterError naming the bad argument."""
    if tonemap not in TONEMAPS:
        raise ParameterError(f"tonemap must be one of {', '.join(TONEMAPS)}, got {tonemap!r}")
    try:
        ev = float(exposure)
    except (TypeError, ValueError):
        raise ParameterError(f"exposure must be a number of stops, got {exposure!r}")
    if not np.isfinite(ev) or abs(ev) > 64:
        raise ParameterError(f"exposure must be a number of stops in [-64, 64], got {exposure!r}")
    return ev


def aces_filmic(x: np.ndarray) -> np.ndarray:
    """Narkowicz's ACES fit on linear values >= 0, clipped to [0, 1]."""
    y = (x * (_ACES_A * x + _ACES_B)) / (x * (_ACES_C * x + _ACES_D) + _ACES_E)
    return np.clip(y, 0.0, 1.0)


def display(image, exposure: float = 0.0, tonemap: str = "clamp") -> np.ndarray:
    """(H, W, 3) linear float -> float64 display values in [0, 1] (sRGB-encoded)."""
    ev = check_display(exposure, tonemap)
    x = np.nan_to_num(np.asarray(image, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
    x = np.maximum(x * (2.0 ** ev), 0.0)
    x = np.clip(x, 0.0, 1.0) if tonemap == "clamp" else aces_filmic(x)
    return np.clip(linear_to_srgb(x), 0.0, 1.0)
