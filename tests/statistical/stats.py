"""Chi-square goodness-of-fit helpers for direction samplers (after Mitsuba's chi2 test).

Directions are binned over the full sphere in (cos theta, phi) cells: cos theta in [-1, 1]
with an even count (so the horizon is a cell edge and no cell straddles the discontinuity
of one-sided BSDFs) and phi in [0, 2 pi) with an odd count (no cell edge on the phi = pi
mirror line of the incident direction). Expected counts are the pdf integrated per cell by
Gauss-Legendre quadrature (d omega = d cos theta d phi); the probability mass the pdf does
not cover (failed samples, delta lobes) forms one extra cell. Cells with expected < 5 are
pooled into one; a cell with zero expected but a non-zero count makes the test fail
(``mltcl.stats.chi2_test``, shared with the toys)."""
from __future__ import annotations

import math
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFS = os.path.join(ROOT, "tests", "refs")


def small_cbox(res=64, hide_emitters=False, max_depth=None):
    """scenes/cbox.xml at res x res (optionally hiding emitters, or with another max_depth)."""
    import mltcl
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "cbox.xml"))
    sc.camera.width = sc.camera.height = res
    sc.defaults.options["hide_emitters"] = hide_emitters
    if max_depth is not None:
        sc.defaults.options["max_depth"] = max_depth
    return sc


def sidak(alpha: float, n_tests: int) -> float:
    """Per-test significance giving family-wise level alpha over n_tests independent tests."""
    return 1.0 - (1.0 - alpha) ** (1.0 / n_tests)


def cell_index(dirs: np.ndarray, n_cos: int, n_phi: int) -> np.ndarray:
    d = np.asarray(dirs, np.float64)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    c = np.clip(d[:, 2], -1.0, 1.0)
    phi = np.arctan2(d[:, 1], d[:, 0]) % (2.0 * math.pi)
    ic = np.clip(((c + 1.0) * 0.5 * n_cos).astype(np.int64), 0, n_cos - 1)
    ip = np.clip((phi / (2.0 * math.pi) * n_phi).astype(np.int64), 0, n_phi - 1)
    return ic * n_phi + ip


def histogram(dirs: np.ndarray, n_cos: int, n_phi: int) -> np.ndarray:
    """Counts per (cos theta, phi) cell, shape (n_cos, n_phi)."""
    idx = cell_index(dirs, n_cos, n_phi)
    return np.bincount(idx, minlength=n_cos * n_phi).reshape(n_cos, n_phi).astype(np.float64)


def quadrature_dirs(n_cos: int, n_phi: int, n_gauss: int = 5):
    """Gauss-Legendre nodes in every cell: directions (n_cos*n_phi*n_gauss^2, 3) and the
    weights (same order, solid-angle measure) for integrating a density per cell."""
    x, w = np.polynomial.legendre.leggauss(n_gauss)
    x, w = 0.5 * (x + 1.0), 0.5 * w                 # on [0, 1]
    dc, dp = 2.0 / n_cos, 2.0 * math.pi / n_phi
    c = (-1.0 + dc * (np.arange(n_cos)[:, None] + x[None, :])).reshape(-1)      # n_cos*g
    p = (dp * (np.arange(n_phi)[:, None] + x[None, :])).reshape(-1)             # n_phi*g
    wc = np.tile(w, n_cos) * dc
    wp = np.tile(w, n_phi) * dp
    # order: (cos cell, cos node, phi cell, phi node)
    C, P = np.meshgrid(c, p, indexing="ij")
    WC, WP = np.meshgrid(wc, wp, indexing="ij")
    s = np.sqrt(np.clip(1.0 - C * C, 0.0, 1.0))
    dirs = np.stack([s * np.cos(P), s * np.sin(P), C], axis=-1).reshape(-1, 3)
    return dirs, (WC * WP).reshape(-1)


def integrate_pdf(pdf_values: np.ndarray, weights: np.ndarray, n_cos: int, n_phi: int,
                  n_gauss: int = 5) -> np.ndarray:
    """Per-cell integral of a density sampled at quadrature_dirs(), shape (n_cos, n_phi)."""
    v = (np.asarray(pdf_values, np.float64) * weights).reshape(n_cos, n_gauss, n_phi, n_gauss)
    return v.sum(axis=(1, 3))


def mean_with_se(x: np.ndarray):
    x = np.asarray(x, np.float64)
    return x.mean(axis=0), x.std(axis=0, ddof=1) / math.sqrt(x.shape[0])


def block_mean(img: np.ndarray, k: int) -> np.ndarray:
    """Means over k x k pixel blocks of an (H, W, C) image (for a box filter: the exact
    image at 1/k the resolution)."""
    h, w, c = img.shape
    return img.reshape(h // k, k, w // k, k, c).mean((1, 3))


def check_strategy_images(folder, image) -> list:
    """The EXR names in folder (bdpt's strategies setting); asserts that the MIS-weighted
    images add up to image (box filter) and that each unweighted image carries at least its
    weighted share everywhere."""
    import glob
    from mltcl.imageio import read_image
    names = sorted(os.path.basename(p) for p in glob.glob(os.path.join(str(folder), "*.exr")))
    read = lambda n: read_image(os.path.join(str(folder), n)).astype(np.float64)  # noqa: E731
    total = sum(read(n) for n in names if "unweighted" not in n)
    np.testing.assert_allclose(total, image, rtol=1e-4, atol=1e-6)
    for n in names:
        if "unweighted" in n:
            assert np.all(read(n) >= read(n.replace("_unweighted", "")) - 1e-6), n
    return names


def tile_t_vs_reference(imgs: np.ndarray, ref: np.ndarray, tile: int = 16, alpha: float = 0.01):
    """t of the replicate mean of each tile x tile block (R replicate images imgs against
    the reference), and the two-sided critical value at Sidak-corrected alpha over the
    tiles with R - 1 degrees of freedom: (t, t_crit)."""
    from scipy import stats
    R = len(imgs)
    tiles = np.array([block_mean(i, tile).mean(-1) for i in imgs])
    rt = block_mean(ref, tile).mean(-1)
    t = (tiles.mean(0) - rt) / (tiles.std(0, ddof=1) / np.sqrt(R))
    a = 1 - (1 - alpha) ** (1 / t.size)
    return t, float(stats.t.ppf(1 - a / 2, R - 1))
