"""Host-side film accumulation (float64, numpy, vectorised).

Coordinates: continuous ``(x, y)`` with ``x`` in ``[0, W)``, ``y`` in ``[0, H)``; pixel
``(i, j)`` has its centre at ``(i + 0.5, j + 0.5)``; row ``j = 0`` is the top image row.
Samples outside the film are dropped.

Reconstruction filters follow Mitsuba 3:

* ``box``: radius 0.5, a sample only reaches the pixel that contains it;
* ``tent``: radius 1 by default, ``w(d) = max(0, 1 - |d| / r)``, separable;
* ``gaussian``: ``stddev`` 0.5 by default, radius ``4 * stddev``,
  ``w(d) = max(0, exp(-d^2 / (2 s^2)) - exp(-r^2 / (2 s^2)))``, separable.

Two accumulators:

* *average* (path tracing): :meth:`Film.add_samples` / :meth:`Film.add_pixel_sums`
  accumulate ``sum w * rgb`` and ``sum w``; :meth:`Film.develop` returns their ratio.
* *splat* (MLT): :meth:`Film.add_splats` spreads each record's mass with the filter
  normalised over its discrete footprint (mass conserved exactly away from the border);
  :meth:`Film.develop_splat` returns ``sum * scale``.

Non-finite sample values are not filtered here (callers drop them).
"""
from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError

FILTERS = ("box", "tent", "gaussian")

# Footprint entries (samples x window cells) handled per bincount batch.
_BATCH_ENTRIES = 1 << 22


class Film:
    def __init__(self, width, height, rfilter="box", radius=None, stddev=0.5):
        try:
            width, height = int(width), int(height)
        except (TypeError, ValueError):
            raise ParameterError(f"film size must be integers, got {width!r} x {height!r}")
        if width < 1 or height < 1:
            raise ParameterError(f"film size must be positive, got {width} x {height}")
        rfilter = str(rfilter).lower()
        if rfilter not in FILTERS:
            raise ParameterError(f"unknown reconstruction filter {rfilter!r}; "
                                 f"supported: {', '.join(FILTERS)}")
        self.width, self.height = width, height
        self.rfilter = rfilter
        self.stddev = float(stddev)
        if rfilter == "box":
            if radius is not None and float(radius) != 0.5:
                raise ParameterError(f"the box filter has radius 0.5, got radius={radius!r}")
            self.radius = 0.5
        elif rfilter == "tent":
            self.radius = 1.0 if radius is None else float(radius)
        else:
            if not (math.isfinite(self.stddev) and self.stddev > 0):
                raise ParameterError(f"gaussian stddev must be > 0, got {stddev!r}")
            self.radius = 4.0 * self.stddev if radius is None else float(radius)
        if not (math.isfinite(self.radius) and self.radius >= 0.5):
            raise ParameterError(f"filter radius must be finite and >= 0.5, got {self.radius!r}")
        if rfilter == "gaussian":
            self._galpha = -1.0 / (2.0 * self.stddev ** 2)
            self._gbias = math.exp(self._galpha * self.radius ** 2)

        # Window: pixels whose centre lies strictly within the radius of the sample.
        self._k = 1 if rfilter == "box" else int(math.ceil(2.0 * self.radius))
        # Internal accumulators are padded by ``pad`` pixels on every side so every
        # footprint cell of an in-film sample has a valid index (no per-cell masking).
        self._pad = 0 if rfilter == "box" else self._k
        self._wp = width + 2 * self._pad
        self._hp = height + 2 * self._pad
        try:
            self._acc = np.zeros((4, self._hp * self._wp), np.float64)   # r, g, b, weight
            self._spl = np.zeros((3, self._hp * self._wp), np.float64)   # splat mass
        except MemoryError:
            gib = 7 * 8 * self._hp * self._wp / 2 ** 30
            raise ParameterError(f"a {width} x {height} film needs {gib:.1f} GiB of host memory for its "
                                 f"float64 accumulators, more than this machine can allocate") from None
        self.n_samples = 0
        self.n_records = 0
        self.n_dropped = 0

    # ------------------------------------------------------------------ filter
    def filter_eval(self, d):
        """1-D filter weight at offset ``d`` (pixels); the 2-D weight is the product."""
        d = np.abs(np.asarray(d, dtype=np.float64))
        if self.rfilter == "box":
            return (d <= 0.5).astype(np.float64)
        if self.rfilter == "tent":
            return np.maximum(0.0, 1.0 - d / self.radius)
        return np.maximum(0.0, np.exp(self._galpha * d * d) - self._gbias)

    # ------------------------------------------------------------------ helpers
    @property
    def shape(self):
        return (self.height, self.width)

    def _check(self, xy, rgb):
        xy = np.asarray(xy)
        rgb = np.asarray(rgb)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise ParameterError(f"xy must have shape (N, 2), got {xy.shape}")
        if rgb.ndim != 2 or rgb.shape[1] != 3 or rgb.shape[0] != xy.shape[0]:
            raise ParameterError(f"rgb must have shape ({xy.shape[0]}, 3), got {rgb.shape}")
        return xy, rgb

    def _inside(self, xy, rgb):
        """Drop samples outside [0, W) x [0, H) (and NaN positions)."""
        x, y = xy[:, 0], xy[:, 1]
        ok = (x >= 0) & (x < self.width) & (y >= 0) & (y < self.height)
        if not ok.all():
            self.n_dropped += int(ok.size - np.count_nonzero(ok))
            xy, rgb = xy[ok], rgb[ok]
        return xy, rgb

    def _box_index(self, xy):
        # In-film coordinates are >= 0 and < W (resp. H): truncation == floor <= W - 1.
        ix = xy[:, 0].astype(np.intp)
        iy = xy[:, 1].astype(np.intp)
        iy *= self._wp
        iy += ix
        return iy

    def _footprints(self, xy, normalise):
        """Yield (flat padded indices (n, K*K), weights (n, K*K), slice) per batch."""
        k, pad, r = self._k, self._pad, self.radius
        n = xy.shape[0]
        batch = max(1, _BATCH_ENTRIES // (k * k))
        offs = np.arange(k, dtype=np.float64)
        for s in range(0, n, batch):
            p = xy[s:s + batch].astype(np.float64)
            # First pixel whose centre is strictly right of x - r.
            i0 = np.floor(p - 0.5 - r) + 1.0                       # (n, 2)
            d = (i0[:, None, :] + offs[None, :, None] + 0.5) - p[:, None, :]   # (n, K, 2)
            w = self.filter_eval(d)
            wx, wy = w[:, :, 0], w[:, :, 1]
            if normalise:
                sx = wx.sum(axis=1, keepdims=True)
                sy = wy.sum(axis=1, keepdims=True)
                with np.errstate(divide="ignore", invalid="ignore"):
                    wx = np.where(sx > 0, wx / sx, 0.0)
                    wy = np.where(sy > 0, wy / sy, 0.0)
            w2 = (wy[:, :, None] * wx[:, None, :]).reshape(-1, k * k)   # row-major (dy, dx)
            i0i = i0.astype(np.intp) + pad
            base = i0i[:, 1] * self._wp + i0i[:, 0]
            cell = (np.arange(k)[:, None] * self._wp + np.arange(k)[None, :]).ravel()
            idx = base[:, None] + cell[None, :]
            yield idx, w2, slice(s, s + batch)

    def _view(self, acc):
        p = self._pad
        return acc.reshape(acc.shape[0], self._hp, self._wp)[:, p:p + self.height,
                                                             p:p + self.width]

    # ------------------------------------------------------------------ average mode
    def add_samples(self, xy, rgb):
        """Splat samples with filter weights; accumulates sum(w*rgb) and sum(w)."""
        xy, rgb = self._check(xy, rgb)
        self.n_samples += xy.shape[0]
        xy, rgb = self._inside(xy, rgb)
        if xy.shape[0] == 0:
            return
        m = self._acc.shape[1]
        if self.rfilter == "box":
            idx = self._box_index(xy)
            for c in range(3):
                self._acc[c] += np.bincount(idx, weights=rgb[:, c], minlength=m)
            self._acc[3] += np.bincount(idx, minlength=m)
            return
        rgb64 = rgb.astype(np.float64, copy=False)
        for idx, w, sl in self._footprints(xy, normalise=False):
            fi = idx.ravel()
            for c in range(3):
                self._acc[c] += np.bincount(fi, weights=(w * rgb64[sl, c:c + 1]).ravel(),
                                            minlength=m)
            self._acc[3] += np.bincount(fi, weights=w.ravel(), minlength=m)

    def add_pixel_sums(self, rgb_sum, count):
        """Box-filter fast path: add per-pixel sample sums (H, W, 3) and counts (H, W) or scalar."""
        if self.rfilter != "box":
            raise ParameterError("add_pixel_sums is only valid with the box filter "
                                 f"(film filter is {self.rfilter!r})")
        rgb_sum = np.asarray(rgb_sum, dtype=np.float64)
        if rgb_sum.shape != (self.height, self.width, 3):
            raise ParameterError(f"rgb_sum must have shape {(self.height, self.width, 3)}, "
                                 f"got {rgb_sum.shape}")
        count = np.asarray(count, dtype=np.float64)
        if count.ndim != 0 and count.shape != (self.height, self.width):
            raise ParameterError(f"count must be a scalar or have shape "
                                 f"{(self.height, self.width)}, got {count.shape}")
        v = self._view(self._acc)
        v[:3] += np.moveaxis(rgb_sum, 2, 0)
        v[3] += count
        self.n_samples += int(round(float(count) * self.width * self.height
                                    if count.ndim == 0 else float(count.sum())))

    def add_pixel_range_sums(self, first: int, rgb_sum, count) -> None:
        """Box-filter fast path for a range of pixels (row-major from pixel ``first``):
        per-pixel sums (n, 3) and counts (n,)."""
        if self.rfilter != "box":
            raise ParameterError("add_pixel_range_sums is only valid with the box filter "
                                 f"(film filter is {self.rfilter!r})")
        rgb_sum = np.asarray(rgb_sum, dtype=np.float64)
        count = np.asarray(count, dtype=np.float64)
        n = rgb_sum.shape[0]
        if rgb_sum.shape != (n, 3) or count.shape != (n,) or not 0 <= first <= self.width * self.height - n:
            raise ParameterError(f"pixel range sums of shape {rgb_sum.shape}, {count.shape} at pixel {first} "
                                 f"do not fit a {self.width} x {self.height} film")
        self._acc[:3, first:first + n] += rgb_sum.T
        self._acc[3, first:first + n] += count
        self.n_samples += int(round(float(count.sum())))

    def weight_sum(self) -> np.ndarray:
        """Per-pixel filter weight sum (H, W) float64 (a copy)."""
        return self._view(self._acc)[3].copy()

    def develop(self) -> np.ndarray:
        """Average-mode image: float32 (H, W, 3) = sum(w*rgb) / sum(w), 0 where sum(w) = 0."""
        v = self._view(self._acc)
        w = v[3]
        with np.errstate(divide="ignore", invalid="ignore"):
            img = np.where(w > 0, v[:3] / np.where(w > 0, w, 1.0), 0.0)
        return np.ascontiguousarray(np.moveaxis(img, 0, 2), dtype=np.float32)

    # ------------------------------------------------------------------ splat mode
    def add_splats(self, xy, rgb):
        """Spread each record's mass with the filter normalised to sum 1 over its footprint."""
        xy, rgb = self._check(xy, rgb)
        self.n_records += xy.shape[0]
        xy, rgb = self._inside(xy, rgb)
        if xy.shape[0] == 0:
            return
        m = self._spl.shape[1]
        if self.rfilter == "box":
            idx = self._box_index(xy)
            for c in range(3):
                self._spl[c] += np.bincount(idx, weights=rgb[:, c], minlength=m)
            return
        rgb64 = rgb.astype(np.float64, copy=False)
        for idx, w, sl in self._footprints(xy, normalise=True):
            fi = idx.ravel()
            for c in range(3):
                self._spl[c] += np.bincount(fi, weights=(w * rgb64[sl, c:c + 1]).ravel(),
                                            minlength=m)

    def splat_sum(self) -> np.ndarray:
        """Accumulated in-film splat mass (H, W, 3) float64 (a copy)."""
        return np.ascontiguousarray(np.moveaxis(self._view(self._spl), 0, 2))

    def develop_splat(self, scale=1.0) -> np.ndarray:
        """Splat-mode image: float32 (H, W, 3) = accumulated mass * scale."""
        return (self.splat_sum() * float(scale)).astype(np.float32)

    # ------------------------------------------------------------------ bookkeeping
    def _same_layout(self, other):
        return (isinstance(other, Film) and other.width == self.width
                and other.height == self.height and other.rfilter == self.rfilter
                and other.radius == self.radius and other.stddev == self.stddev)

    def merge(self, other: "Film") -> None:
        """Add another film's accumulators and counters into this one."""
        if not self._same_layout(other):
            raise ParameterError("cannot merge films with different size or filter")
        self._acc += other._acc
        self._spl += other._spl
        self.n_samples += other.n_samples
        self.n_records += other.n_records
        self.n_dropped += other.n_dropped

    def state(self) -> dict:
        """The accumulators and counters (for checkpoints, mltcl/checkpoint.py)."""
        return {"acc": self._acc, "spl": self._spl, "counts": np.array(
            [self.n_samples, self.n_records, self.n_dropped], np.int64)}

    def load_state(self, state) -> None:
        """Restore what :meth:`state` returned (same film size and filter)."""
        acc, spl = np.asarray(state["acc"]), np.asarray(state["spl"])
        if acc.shape != self._acc.shape or spl.shape != self._spl.shape:
            raise ParameterError(f"film state of shape {acc.shape} does not fit a {self!r}")
        self._acc[...] = acc
        self._spl[...] = spl
        self.n_samples, self.n_records, self.n_dropped = (int(v) for v in state["counts"])

    def reset(self) -> None:
        self._acc.fill(0.0)
        self._spl.fill(0.0)
        self.n_samples = 0
        self.n_records = 0
        self.n_dropped = 0

    def __repr__(self):
        return (f"Film({self.width}x{self.height}, {self.rfilter}, radius={self.radius}, "
                f"samples={self.n_samples}, records={self.n_records})")
