import numpy as np
import pytest

from mltcl.errors import ParameterError
from mltcl.film import Film

W, H = 13, 9


def _samples(n, seed=0, w=W, h=H):
    rng = np.random.default_rng(seed)
    xy = (rng.random((n, 2)) * [w, h]).astype(np.float32)
    xy = np.minimum(xy, np.array([np.nextafter(np.float32(w), 0),
                                  np.nextafter(np.float32(h), 0)], np.float32))
    rgb = rng.random((n, 3)).astype(np.float32)
    return xy, rgb


def test_box_add_samples_equals_per_pixel_mean():
    xy, rgb = _samples(5000)
    f = Film(W, H, "box")
    f.add_samples(xy[:2000], rgb[:2000])
    f.add_samples(xy[2000:], rgb[2000:])
    img = f.develop()
    assert img.dtype == np.float32 and img.shape == (H, W, 3)
    ix, iy = np.floor(xy[:, 0]).astype(int), np.floor(xy[:, 1]).astype(int)
    ref = np.zeros((H, W, 3))
    for j in range(H):
        for i in range(W):
            m = (ix == i) & (iy == j)
            if m.any():
                ref[j, i] = rgb[m].astype(np.float64).mean(axis=0)
    np.testing.assert_allclose(img, ref, rtol=1e-6)
    assert f.n_samples == 5000


def test_row_zero_is_top_and_last_row_col():
    f = Film(W, H, "box")
    eps = np.nextafter(np.float32(W), 0)
    xy = np.array([[0.2, 0.3], [eps, 0.1], [0.5, np.nextafter(np.float32(H), 0)],
                   [W - 0.5, H - 0.5]], np.float32)
    rgb = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], np.float32)
    f.add_samples(xy, rgb)
    img = f.develop()
    assert img[0, 0].tolist() == [1, 0, 0]        # top-left
    assert img[0, W - 1].tolist() == [0, 1, 0]    # top row, last column
    assert img[H - 1, 0].tolist() == [0, 0, 1]    # bottom row
    assert img[H - 1, W - 1].tolist() == [1, 1, 1]
    assert np.count_nonzero(img.sum(axis=2)) == 4


def test_outside_samples_dropped():
    for filt in ("box", "tent", "gaussian"):
        f = Film(W, H, filt)
        xy = np.array([[-0.01, 1], [W, 1], [1, H], [1, -1e-3], [np.nan, 2]], np.float32)
        f.add_samples(xy, np.ones((5, 3), np.float32))
        f.add_splats(xy, np.ones((5, 3), np.float32))
        assert f.develop().sum() == 0 and f.develop_splat(1.0).sum() == 0
        assert f.n_samples == 5 and f.n_records == 5 and f.n_dropped == 10


@pytest.mark.parametrize("filt", ["tent", "gaussian"])
def test_filter_weights_symmetric_and_shape(filt):
    f = Film(W, H, filt)
    d = np.linspace(0, f.radius * 1.2, 200)
    w = f.filter_eval(d)
    np.testing.assert_array_equal(w, f.filter_eval(-d))
    assert w[0] == pytest.approx(1.0 if filt == "tent" else 1.0 - np.exp(-8.0))
    assert (np.diff(w) <= 1e-15).all()                 # non-increasing
    assert (w[d >= f.radius] == 0).all() and (w[d < f.radius * 0.99] > 0).all()
    if filt == "gaussian":
        assert f.radius == 2.0
        s = 0.5
        np.testing.assert_allclose(w, np.maximum(0, np.exp(-d**2 / (2 * s * s)) - np.exp(-8.0)))
    else:
        assert f.radius == 1.0


@pytest.mark.parametrize("filt", ["tent", "gaussian"])
def test_single_sample_footprint_symmetry_and_weight_sum(filt):
    f = Film(W, H, filt)
    # A sample exactly at the centre of pixel (6, 4): symmetric footprint.
    f.add_samples(np.array([[6.5, 4.5]], np.float32), np.ones((1, 3), np.float32))
    ws = f.weight_sum()
    np.testing.assert_allclose(ws, ws[::-1, ::-1], atol=1e-15)
    np.testing.assert_allclose(ws, ws.T[::-1, ::-1].T, atol=1e-15)
    # Separable: total weight = (sum of 1-D weights)^2 over the pixel centre offsets.
    k = np.arange(-5, 6)
    w1 = f.filter_eval(k.astype(float))
    assert ws.sum() == pytest.approx(w1.sum() ** 2)
    assert ws[4, 6] == ws.max() == pytest.approx(w1.max() ** 2)
    # Off-centre sample: weights match the direct formula.
    f.reset()
    x, y = 5.3, 3.9
    f.add_samples(np.array([[x, y]], np.float32), np.ones((1, 3), np.float32))
    xs, ys = np.float32(x), np.float32(y)
    ref = np.outer(f.filter_eval(np.arange(H) + 0.5 - ys), f.filter_eval(np.arange(W) + 0.5 - xs))
    np.testing.assert_allclose(f.weight_sum(), ref, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("filt", ["box", "tent", "gaussian"])
def test_average_constant_signal(filt):
    xy, _ = _samples(20000, seed=3)
    rgb = np.tile(np.array([[0.25, 1.5, 3.0]], np.float32), (len(xy), 1))
    f = Film(W, H, filt)
    f.add_samples(xy, rgb)
    img = f.develop()
    assert (f.weight_sum() > 0).all()
    np.testing.assert_allclose(img, np.broadcast_to([0.25, 1.5, 3.0], img.shape), rtol=1e-6)


@pytest.mark.parametrize("filt", ["box", "tent", "gaussian"])
def test_splat_conserves_mass(filt):
    rng = np.random.default_rng(5)
    n = 3000
    f = Film(W, H, filt)
    m = int(np.ceil(f.radius)) + 1   # stay away from the border
    xy = np.column_stack([rng.uniform(m, W - m, n), rng.uniform(m, H - m, n)]).astype(np.float32)
    rgb = rng.random((n, 3)) * 10
    f.add_splats(xy, rgb)
    total = f.splat_sum().sum(axis=(0, 1))
    np.testing.assert_allclose(total, rgb.sum(axis=0), rtol=1e-12)
    img = f.develop_splat(0.5)
    assert img.dtype == np.float32
    np.testing.assert_allclose(img.sum(axis=(0, 1)), 0.5 * rgb.sum(axis=0), rtol=1e-5)
    assert f.n_records == n and f.n_samples == 0
    # splat and average accumulators are independent
    assert f.develop().sum() == 0


def test_box_splat_goes_to_containing_pixel():
    f = Film(W, H, "box")
    f.add_splats(np.array([[3.99, 2.01]], np.float32), np.array([[2.0, 3.0, 4.0]]))
    s = f.splat_sum()
    assert s[2, 3].tolist() == [2.0, 3.0, 4.0] and s.sum() == 9.0


def test_add_pixel_sums_equals_add_samples():
    xy, rgb = _samples(4000, seed=9)
    a = Film(W, H, "box")
    a.add_samples(xy, rgb)
    ix, iy = np.floor(xy[:, 0]).astype(int), np.floor(xy[:, 1]).astype(int)
    s = np.zeros((H, W, 3))
    c = np.zeros((H, W))
    np.add.at(s, (iy, ix), rgb.astype(np.float64))
    np.add.at(c, (iy, ix), 1)
    b = Film(W, H, "box")
    b.add_pixel_sums(s, c)
    np.testing.assert_allclose(b.develop(), a.develop(), rtol=1e-12)
    assert b.n_samples == a.n_samples == 4000
    # scalar count
    d = Film(2, 2)
    d.add_pixel_sums(np.full((2, 2, 3), 8.0), 4)
    assert (d.develop() == 2.0).all() and d.n_samples == 16
    with pytest.raises(ParameterError):
        Film(W, H, "tent").add_pixel_sums(s, c)


def test_merge_and_reset():
    xy, rgb = _samples(3000, seed=11)
    whole = Film(W, H, "tent")
    whole.add_samples(xy, rgb)
    whole.add_splats(xy, rgb)
    a, b = Film(W, H, "tent"), Film(W, H, "tent")
    a.add_samples(xy[:1000], rgb[:1000]); a.add_splats(xy[:1000], rgb[:1000])
    b.add_samples(xy[1000:], rgb[1000:]); b.add_splats(xy[1000:], rgb[1000:])
    a.merge(b)
    np.testing.assert_allclose(a.develop(), whole.develop(), rtol=1e-6)
    np.testing.assert_allclose(a.develop_splat(1), whole.develop_splat(1), rtol=1e-6)
    assert a.n_samples == 3000 and a.n_records == 3000
    with pytest.raises(ParameterError):
        a.merge(Film(W, H, "box"))
    a.reset()
    assert a.n_samples == 0 and a.n_records == 0
    assert a.develop().sum() == 0 and a.develop_splat(1).sum() == 0


def test_bad_parameters():
    with pytest.raises(ParameterError):
        Film(0, 4)
    with pytest.raises(ParameterError):
        Film(4, 4, "mitchell")
    with pytest.raises(ParameterError):
        Film(4, 4, "box", radius=2)
    with pytest.raises(ParameterError):
        Film(4, 4, "gaussian", stddev=0)
    f = Film(4, 4)
    with pytest.raises(ParameterError):
        f.add_samples(np.zeros((3, 2)), np.zeros((2, 3)))


def test_box_large_batch_fast():
    import time
    n = 1_000_000
    xy, rgb = _samples(n, seed=2, w=640, h=480)
    f = Film(640, 480)
    t = time.perf_counter()
    f.add_samples(xy, rgb)
    assert time.perf_counter() - t < 2.0
    assert f.weight_sum().sum() == n
