"""The chains' target for path-space MLT (mltcl/integrators/mlt.py): I(x) = g(pixel of x) Y(f(x))
with g fixed per pixel before the chains start (kernels/integrators/path_space.cl path_space_log_target).

Any fixed, positive g keeps the image unbiased: a state's splat carries b f / I, where b is the
integral of I (BDPT's passes weight each contribution by g at its pixel,
mltcl/integrators/normalisation.py length_means), and the chains start from bootstrap samples resampled in proportion to g Y / p
(Hoberock and Hart 2010, "Arbitrary importance functions for Metropolis light transport").

``luminance``: g = 1, Veach's target: a pixel gets mutations in proportion to its brightness, so
its relative variance goes as 1 / brightness and the dark pixels carry the error.

``relative``: g = 1 / sqrt(Y_B^2 + REL_EPS), Y_B the luminance of a BDPT pilot image averaged over
BLOCK x BLOCK pixels. For a pixel of value r the error measure relMSE weighs a squared error by
1 / (r^2 + REL_EPS); with mutations landing in proportion to r g, the sum over pixels of
variance / (r^2 + REL_EPS) is smallest for g = 1 / sqrt(r^2 + REL_EPS) (Cauchy-Schwarz). From the
references (tests/refs), that lowers the relMSE of independent samples by 2.0x (ajar) to 2.3x
(cbox) against g = 1. Blocks smooth the pilot's noise; g only shifts effort, so a noisy block
costs precision there, never correctness."""
from __future__ import annotations

from typing import Optional

import numpy as np

from mltcl.integrators.passes import BdptPass, BdptSettings, side_image

#: relMSE's constant: (x - r)^2 / (r^2 + REL_EPS) (../shared/tools/compare.py)
REL_EPS = 0.01
#: pilot block size (pixels) and BDPT samples per pixel
BLOCK = 8
PILOT_SPP = 2
#: the pilot's seed: the render's seed plus this (its samples must be independent of b's passes)
PILOT_SEED_OFFSET = 0x51107


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Y of linear RGB (kernels/common/math.h luminance)."""
    return rgb[..., 0] * 0.212671 + rgb[..., 1] * 0.715160 + rgb[..., 2] * 0.072169


def block_means(y: np.ndarray, block: int = BLOCK) -> np.ndarray:
    """Each pixel's value replaced by the mean over its block x block tile (partial tiles at
    the right and bottom edges average what they hold)."""
    h, w = y.shape
    rows, cols = np.arange(0, h, block), np.arange(0, w, block)
    sums = np.add.reduceat(np.add.reduceat(y.astype(np.float64), rows, axis=0), cols, axis=1)
    counts = np.outer(np.diff(np.append(rows, h)), np.diff(np.append(cols, w)))
    means = sums / counts
    return np.repeat(np.repeat(means, block, axis=0)[:h], block, axis=1)[:, :w]


def relative_importance(pilot: np.ndarray, block: int = BLOCK) -> np.ndarray:
    """g = 1 / sqrt(Y_B^2 + REL_EPS) per pixel (H x W float32) from a pilot image (H x W x 3);
    non-finite or negative pilot values count as 0."""
    y = luminance(np.nan_to_num(np.asarray(pilot, np.float64)[..., :3], nan=0.0, posinf=0.0, neginf=0.0))
    yb = block_means(np.maximum(y, 0.0), block)
    return (1.0 / np.sqrt(yb * yb + REL_EPS)).astype(np.float32)


def pilot_image(ctx, job, cap: int, seed: int, rr_depth: int, spp: int = PILOT_SPP) -> np.ndarray:
    """A BDPT image of all path lengths up to cap at spp samples per pixel, with a seed of its
    own, on the render's devices (the checkpoint keeps the importance made from it)."""
    settings = BdptSettings(spp=spp, seed=(seed + PILOT_SEED_OFFSET) & 0xFFFFFFFF, max_depth=cap, rr_depth=rr_depth)
    return side_image(ctx, job, BdptPass, settings)


def importance(ctx, job, target: str, cap: int, seed: int, rr_depth: int) -> Optional[np.ndarray]:
    """g per pixel (H x W float32) for the target, None for ``luminance`` (g = 1)."""
    if target == "luminance":
        return None
    return relative_importance(pilot_image(ctx, job, cap, seed, rr_depth))
