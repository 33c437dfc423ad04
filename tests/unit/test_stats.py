"""mltcl.stats: the one chi-square test of the toys and the statistical tests."""
import numpy as np
import pytest
from scipy import stats

from mltcl.stats import chi2_test


def test_chi2_test_is_scipys_pearson_test():
    obs = np.array([18.0, 25, 31, 26])
    exp = np.array([25.0, 25, 25, 25])
    p, stat, dof, _ = chi2_test(obs, exp)
    ref = stats.chisquare(obs, exp)
    assert (stat, dof) == (pytest.approx(ref.statistic), 3) and p == pytest.approx(ref.pvalue)
    # cells expecting < 5 are pooled (2 + 1 -> one cell of 3, merged into the smallest regular one)
    p2, stat2, dof2, _ = chi2_test(np.array([10.0, 10, 3, 0]), np.array([10.0, 10, 2, 1]))
    assert (stat2, dof2) == (0.0, 1)
    assert chi2_test(np.array([1.0, 5]), np.array([0.0, 6]))[0] == 0.0     # impossible count
