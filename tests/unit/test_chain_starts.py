"""mlt's chain starts (mltcl/integrators/mlt.py stratified_starts): chains drawn from the
bootstrap in proportion to its weights along the film's Z-order, each path length's weights
first scaled to BDPT's share of b. Deterministic: fixed weights and u."""
import numpy as np
import pytest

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


def test_camera_pool_weights_are_scaled_to_the_mmlt_samples_count_per_length():
    # draw_bootstrap's camera pool (boot_camera): a camera-pool sample estimates its length's
    # s = 0 part with its own count, so its weight is scaled by the length's MMLT count over
    # its camera count; b_per_length's bootstrap b_k (a length BDPT saw no light on) is then
    # the MMLT samples' mean plus the camera samples' own mean, whatever the two counts.
    from types import SimpleNamespace
    from mltcl.integrators.mlt import BOOT_CAMERA, PathBootstrap, b_per_length, camera_scaled
    depths = [2, 3]
    mmlt = np.arange(6, dtype=np.uint32)                                  # lengths 2, 3, 2, 3, 2, 3
    cam = (BOOT_CAMERA | np.arange(2, dtype=np.int64)).astype(np.uint32)  # (2^31 + i) % 2: 2, 3
    w = np.array([1, 2, 1, 2, 1, 2, 6, 9], np.float32)
    raw = PathBootstrap(0, w, np.zeros((8, 2), np.float32), 0.0, np.concatenate([mmlt, cam]))
    assert np.array_equal(raw.lengths(depths), [2, 3, 2, 3, 2, 3, 2, 3])
    assert np.array_equal(raw.camera_pool(), [False] * 6 + [True] * 2)
    scaled = camera_scaled(raw, len(depths))
    assert np.array_equal(scaled.weights, [1, 2, 1, 2, 1, 2, 18, 27])        # 3 MMLT samples per length, 1 camera
    bd = SimpleNamespace(mean=np.zeros(3), var=np.zeros(3), var_total=0.0)   # BDPT saw no light (index k - 1)
    b, se, _ = b_per_length(scaled, depths, bd)
    assert b == {2: 1.0 + 6.0, 3: 2.0 + 9.0}
    # without a camera pool nothing moves
    plain = PathBootstrap(0, w[:6], np.zeros((6, 2), np.float32), 0.0)
    assert camera_scaled(plain, 2) is plain and np.array_equal(plain.indices(), mmlt)


class _Chains:
    """PathSpaceChains' check and init for Restarts, on the host: sample i's weight 1, strategy
    i mod 3, film point from i; init records the indices the chains start from."""

    def __init__(self, n_chains, epoch, iteration):
        self.n_chains, self.epoch, self.iteration = n_chains, epoch, iteration
        self.checked, self.started = [], []

    def check(self, key, first, count):
        from mltcl.device.constants import PATH_SPACE_CHECK_RECORD as CHECK
        i = first + np.arange(count, dtype=np.int64)
        rows = np.zeros((count, CHECK.floats), np.float32)
        rows[:, CHECK["weight"]] = 1.0
        rows[:, CHECK["strategy"]] = i % 3
        rows[:, CHECK["film_x"]], rows[:, CHECK["film_y"]] = i % 32, (i // 32) % 32
        self.checked.append((first, count))
        return rows

    def init(self, key, idx):
        self.started.append(np.asarray(idx))
        return 0


@pytest.mark.parametrize("camera", [0.0, 0.5])
def test_restarts_keep_every_epochs_indices_below_the_camera_bit(camera):
    # Restarts draws epoch e's bootstrap from index e n_boot on; past 2^31 an MMLT index would
    # carry BOOT_CAMERA (read as a camera-pool sample's: s = 0 alone, scaled as one) and past
    # 2^32 it is no uint. An epoch whose range crosses 2^31 (here the 2^31 / 2^12-th, with the
    # camera share or none) draws from indices below it, each pool's sample count as asked.
    from mltcl.integrators.mlt import BOOT_CAMERA, Restarts
    n_boot, every = 1 << 12, 10
    for epoch in (BOOT_CAMERA // n_boot - 1, 3 * BOOT_CAMERA // n_boot - 1):
        c = _Chains(256, epoch, (epoch + 1) * every)
        Restarts(c, 7, n_boot, every, 1, depths=[2, 3, 4], b_len=np.ones(3), camera=camera)()
        assert c.epoch == epoch + 1 and len(c.started) == 1 and len(c.started[0]) == 256
        mmlt = [(f, m) for f, m in c.checked if not f & BOOT_CAMERA]
        cam = [(f & ~BOOT_CAMERA, m) for f, m in c.checked if f & BOOT_CAMERA]
        n_cam = round(camera * n_boot)
        assert sum(m for _, m in mmlt) == n_boot - n_cam and sum(m for _, m in cam) == n_cam
        assert all(0 <= f and f + m <= BOOT_CAMERA for f, m in mmlt + cam), c.checked
        started_cam = (c.started[0] & np.uint32(BOOT_CAMERA)) != 0
        assert started_cam.any() == (camera > 0)
