"""Goodness-of-fit statistics shared by the toys (mltcl/toy.py) and the statistical tests
(tests/statistical/stats.py): Pearson's chi-square with pooling of low-expectation cells,
its tail probability from scipy.stats."""
from __future__ import annotations

import math

import numpy as np


def chi2_test(observed: np.ndarray, expected: np.ndarray, min_expected: float = 5.0):
    """Pearson chi-square with pooling of low-expectation cells.
    Returns (p_value, statistic, dof, message); p = 0 for an impossible count."""
    obs = np.asarray(observed, np.float64).reshape(-1)
    exp = np.asarray(expected, np.float64).reshape(-1)
    impossible = (exp <= 0.0) & (obs > 0.0)
    if impossible.any():
        return 0.0, math.inf, 0, f"{int(obs[impossible].sum())} samples in {int(impossible.sum())} cells with zero expected count"
    low = exp < min_expected
    o = list(obs[~low])
    e = list(exp[~low])
    po, pe = obs[low].sum(), exp[low].sum()
    if pe > 0.0:
        if pe < min_expected and e:
            # too small to stand alone: merge into the smallest regular cell
            j = int(np.argmin(e))
            o[j] += po
            e[j] += pe
        else:
            o.append(po)
            e.append(pe)
    o, e = np.array(o), np.array(e)
    dof = len(o) - 1
    if dof < 1:
        return 1.0, 0.0, 0, "fewer than two cells"
    stat = float(np.sum((o - e) ** 2 / e))
    from scipy import stats     # imported on use: scipy.stats takes ~1 s to import, and every CLI start imports this module (mltcl.toy)
    p = float(stats.chi2.sf(stat, dof))
    return p, stat, dof, f"chi2 = {stat:.1f}, dof = {dof}, p = {p:.3g}"
