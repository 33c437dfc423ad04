"""Denoising through Intel Open Image Denoise (OIDN), via its maintained PyPI binding
``pyoidn`` (the optional extra ``[denoise]``; without it a MissingDependencyError names
the extra).

:func:`denoise` runs OIDN's ``RT`` filter on a linear HDR image, guided by the first-hit
albedo and shading normal AOVs (mltcl/aov.py) when given: they let the filter keep
texture and geometric edges the noise would otherwise hide.
"""
from __future__ import annotations

from typing import Dict, Optional

import numpy as np

from mltcl.errors import ParameterError, require

QUALITIES = ("high", "balanced", "fast")
ALBEDO = ("albedo.R", "albedo.G", "albedo.B")
NORMAL = ("nn.X", "nn.Y", "nn.Z")


def _rgb(a, what: str, shape) -> np.ndarray:
    a = np.asarray(a, dtype=np.float32)
    if a.shape != shape:
        raise ParameterError(f"denoise: {what} has shape {a.shape}, the image {shape}")
    return np.ascontiguousarray(np.nan_to_num(a, nan=0.0, posinf=0.0, neginf=0.0))


def _planes(aovs: Dict[str, np.ndarray], names) -> Optional[np.ndarray]:
    if not all(n in aovs for n in names):
        return None
    return np.stack([aovs[n] for n in names], axis=2)


def denoiser_name() -> str:
    oidn = require("pyoidn", "denoising", "denoise")
    return f"Intel Open Image Denoise (pyoidn {getattr(oidn, '__version__', '') or _version()})"


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("pyoidn")
    except Exception:
        return "?"


def denoise(image, aovs: Optional[Dict[str, np.ndarray]] = None, *, albedo=None, normal=None,
            quality: str = "high") -> np.ndarray:
    """The denoised (H, W, 3) float32 image. Guides: ``aovs`` as :func:`mltcl.render_aovs`
    returns them (``albedo.R/G/B``, ``nn.X/Y/Z``), or ``albedo`` / ``normal`` arrays of
    the image's shape. The normal guide needs the albedo guide (OIDN's rule)."""
    oidn = require("pyoidn", "denoising", "denoise")
    if quality not in QUALITIES:
        raise ParameterError(f"denoise: quality must be one of {', '.join(QUALITIES)}, got {quality!r}")
    color = np.asarray(image, np.float32)
    if color.ndim != 3 or color.shape[2] < 3:
        raise ParameterError(f"denoise: expected an (H, W, 3) image, got shape {color.shape}")
    color = np.maximum(_rgb(color[:, :, :3], "image", color[:, :, :3].shape), 0.0)
    if aovs:
        albedo = _planes(aovs, ALBEDO) if albedo is None else albedo
        normal = _planes(aovs, NORMAL) if normal is None else normal
    if normal is not None and albedo is None:
        raise ParameterError("denoise: a normal guide needs an albedo guide too")
    alb = None if albedo is None else np.clip(_rgb(albedo, "albedo", color.shape), 0.0, 1.0)
    nrm = None if normal is None else np.clip(_rgb(normal, "normal", color.shape), -1.0, 1.0)
    try:
        out = oidn.denoise(color, alb, nrm, hdr=True, quality=quality)
    except (RuntimeError, ValueError, TypeError) as e:
        raise ParameterError(f"denoise: Open Image Denoise failed: {e}") from e
    return np.asarray(out, np.float32)
