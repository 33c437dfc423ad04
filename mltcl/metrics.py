"""Image comparison: a test image against a reference (both linear, e.g. EXR).

The metrics are those of the project's shared ``compare.py`` (``tests/image`` uses the
same relMSE), over pixels and the three colour channels::

    relmse      mean of (x - r)^2 / (r^2 + 1e-2)
    mse         mean of (x - r)^2            (rmse = sqrt(mse))
    mae         mean of |x - r|
    bias        mean bias of the image: mean(x) / mean(r) - 1, channels pooled
    bias_rgb    the same per channel
    nonfinite   NaN/Inf values in the test image (set to 0 before the metrics)

:func:`compare` takes arrays or image paths (read through OpenImageIO) and can write a
false-colour map of the per-pixel relative squared error (channel mean), log10 scale from
1e-4 (black) to 1 (yellow-white), OpenImageIO's ``inferno`` colour map, with a colour bar
under it. ``mltcl compare TEST REF [-o ERR.png]`` is the command line.
"""
from __future__ import annotations

import json
import os
from typing import Optional, Sequence, Tuple

import numpy as np
import OpenImageIO as oiio

from mltcl.errors import ImageIOError, ParameterError
from mltcl.imageio import read_image, write_image

EPS = 1e-2                  # compare.py
ERROR_LOG10_RANGE = (-4.0, 0.0)
COLOUR_BAR_PX = 4


def _rgb(image, what: str) -> np.ndarray:
    """An (H, W, 3) float64 array from an array or an image path (extra channels, e.g.
    AOVs, dropped; one channel repeated)."""
    if isinstance(image, (str, os.PathLike)):
        image = read_image(image)
    a = np.asarray(image, dtype=np.float64)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] in (0, 2):
        raise ParameterError(f"{what}: expected an (H, W, 3) image, got shape {a.shape}")
    return np.repeat(a, 3, axis=2) if a.shape[2] == 1 else a[:, :, :3]


def _crop(a: np.ndarray, crop: Optional[Sequence[int]]) -> np.ndarray:
    if crop is None:
        return a
    x0, y0, x1, y1 = (int(v) for v in crop)
    h, w = a.shape[:2]
    if not (0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h):
        raise ParameterError(f"crop ({x0}, {y0}, {x1}, {y1}) is not inside the {w} x {h} image")
    return a[y0:y1, x0:x1]


def relative_squared_error(x: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Per pixel and channel: (x - r)^2 / (r^2 + 1e-2)."""
    d = x - r
    return d * d / (r * r + EPS)


def metrics(x: np.ndarray, r: np.ndarray) -> Tuple[dict, np.ndarray]:
    """(metrics dict, per-pixel relative squared error) of (H, W, 3) arrays."""
    if x.shape != r.shape:
        raise ParameterError(f"the images differ in size: test {x.shape[1]} x {x.shape[0]}, "
                             f"reference {r.shape[1]} x {r.shape[0]}")
    bad = ~np.isfinite(x)
    x = np.where(bad, 0.0, x)
    d = x - r
    rel = relative_squared_error(x, r)
    mt, mr = x.reshape(-1, 3).mean(0), r.reshape(-1, 3).mean(0)
    mse = float((d * d).mean())
    ref_mean = float(r.mean())
    out = {
        "relmse": float(rel.mean()),
        "mse": mse,
        "rmse": float(np.sqrt(mse)),
        "mae": float(np.abs(d).mean()),
        "mean_test": [float(v) for v in mt],
        "mean_ref": [float(v) for v in mr],
        "bias": float(x.mean() / ref_mean - 1.0) if ref_mean != 0 else float("nan"),
        "bias_rgb": [float(a / b - 1.0) if b != 0 else float("nan") for a, b in zip(mt, mr)],
        "nonfinite": int(bad.sum()),
    }
    return out, rel


def error_image(rel: np.ndarray) -> np.ndarray:
    """The false-colour map (linear RGB, for :func:`mltcl.write_image`) of a relative
    squared error array: channel mean, log10 from 1e-4 to 1, a colour bar underneath."""
    lo, hi = ERROR_LOG10_RANGE
    e = rel.mean(axis=2) if rel.ndim == 3 else rel
    t = np.clip((np.log10(np.maximum(e, 1e-12)) - lo) / (hi - lo), 0.0, 1.0)
    h, w = t.shape
    bar = np.tile(np.linspace(0.0, 1.0, w), (COLOUR_BAR_PX, 1))
    t = np.concatenate([t, np.full((1, w), np.nan), bar], axis=0)
    src = oiio.ImageBuf(np.ascontiguousarray(np.nan_to_num(t)[:, :, None], dtype=np.float32))
    rgb = oiio.ImageBufAlgo.color_map(src, 0, "inferno").get_pixels(oiio.FLOAT)
    rgb = np.asarray(rgb, np.float32).reshape(h + 1 + COLOUR_BAR_PX, w, 3)
    rgb[h] = 0.0                                   # the black line above the bar
    return rgb


def compare(test, ref, error_png=None, crop: Optional[Sequence[int]] = None) -> dict:
    """Metrics of ``test`` against ``ref`` (arrays or image paths), see the module doc.
    ``error_png``: also write the false-colour error image there (any format
    :func:`mltcl.write_image` writes). ``crop``: (x0, y0, x1, y1), pixels [x0, x1) x [y0, y1)."""
    x = _crop(_rgb(test, "test image"), crop)
    r = _crop(_rgb(ref, "reference image"), crop)
    m, rel = metrics(x, r)
    if error_png is not None:
        write_image(error_png, error_image(rel))
        m["error_png"] = os.fspath(error_png)
    return m


def format_metrics(m: dict) -> str:
    """The lines ``mltcl compare`` prints."""
    def pct(v):
        return f"{100 * v:+.3f}%"
    lines = [f"relMSE     {m['relmse']:.6g}",
             f"MSE        {m['mse']:.6g}   (RMSE {m['rmse']:.6g}, MAE {m['mae']:.6g})",
             f"mean bias  {pct(m['bias'])}   (R {pct(m['bias_rgb'][0])}, G {pct(m['bias_rgb'][1])}, "
             f"B {pct(m['bias_rgb'][2])})"]
    if m["nonfinite"]:
        lines.append(f"non-finite {m['nonfinite']} values in the test image (counted as 0)")
    if "error_png" in m:
        lines.append(f"error image -> {m['error_png']} (relative squared error, log10 1e-4 .. 1)")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- CLI
def register_cli(subparsers):
    p = subparsers.add_parser("compare", help="compare an image with a reference (relMSE, MSE, mean bias)",
                              description="compare an image with a reference (relMSE, MSE, mean bias)")
    p.add_argument("test", metavar="TEST", help="the image to judge (linear: .exr, .hdr, .pfm)")
    p.add_argument("ref", metavar="REF", help="the reference image")
    p.add_argument("-o", "--error-image", metavar="ERR.png", default=None,
                   help="write a false-colour map of the relative squared error")
    p.add_argument("--crop", type=int, nargs=4, metavar=("X0", "Y0", "X1", "Y1"), default=None,
                   help="only pixels [X0, X1) x [Y0, Y1)")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.set_defaults(func=_cli_compare)
    return p


def _cli_compare(args) -> int:
    for path in (args.test, args.ref):
        if not os.path.isfile(path):
            raise ImageIOError(f"cannot read image {path!r}: no such file")
    m = compare(args.test, args.ref, error_png=args.error_image, crop=args.crop)
    print(json.dumps(m) if args.json else format_metrics(m))
    return 0
