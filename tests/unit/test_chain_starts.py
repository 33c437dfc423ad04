"""mlt's chain starts (mltcl/integrators/mlt.py stratified_starts): chains drawn from the
bootstrap in proportion to its weights along the film's Z-order, each path length's weights
first scaled to BDPT's share of b. Deterministic: fixed weights and u."""
import numpy as np

from mltcl.integrators.mlt import stratified_starts


def _boot(n=4000, seed=5):
    rng = np.random.default_rng(seed)
    film = rng.uniform(0, 32, size=(n, 2))
    lengths = rng.integers(0, 3, size=n)
    w = rng.exponential(1.0, size=n)
    return w, film, lengths


def test_a_region_draws_chains_in_proportion_to_its_weight_to_within_one():
    w, film, _ = _boot()
    n = 1000
    idx = stratified_starts(w, film, n, 0.5)
    left = film[:, 0] < 16                             # one run of the Z-order: half the film
    assert abs(np.sum(left[idx]) - n * w[left].sum() / w.sum()) <= 1.0


def test_each_length_draws_chains_by_bdpts_share_and_a_heavy_sample_only_its_share():
    # one sample of length 2 carries 40% of the bootstrap's weight, which BDPT puts at 10%
    # of b for that length: with b per length, length 2 draws 10% of the chains, within it
    # in proportion to the weights; lengths are not runs of the Z-order, so their counts
    # meet the shares in expectation only: within 3 binomial standard deviations (measured
    # 0.21 at most; without b per length, the heavy sample alone takes 400 of 1000 chains)
    w, film, lengths = _boot()
    heavy = np.flatnonzero(lengths == 2)[0]
    w[heavy] = 0.4 / 0.6 * w[np.arange(len(w)) != heavy].sum()
    n = 1000
    plain = stratified_starts(w, film, n, 0.5)
    assert abs(np.sum(plain == heavy) - 400) <= 1
    b_len = np.array([0.5, 0.4, 0.1])
    idx = stratified_starts(w, film, n, 0.5, lengths, b_len)
    sd = np.sqrt(n * b_len * (1 - b_len))
    z = (np.bincount(lengths[idx], minlength=3) - n * b_len) / sd
    assert np.all(np.abs(z) < 3), z
    in2 = lengths == 2
    assert abs(np.sum(idx == heavy) - n * 0.1 * w[heavy] / w[in2].sum()) <= 1.0
    # a length without bootstrap weight draws nothing; the others share its part
    w0 = np.where(lengths == 0, 0.0, w)
    idx0 = stratified_starts(w0, film, n, 0.5, lengths, b_len)
    assert not np.any(lengths[idx0] == 0) and len(idx0) == n
