"""Unidirectional path tracer (kernels/integrators/path.cl): the baseline integrator and
the bootstrap sampler of MLT. One work-item per pixel; each work unit (one launch,
mltcl/integrators/units.py) adds a run of samples per pixel; the host film accumulates in
float64, unit by unit in index order."""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import PATH_TRACE_PIXELS, PATH_TRACE_RECORDS
from mltcl.film import Film
from mltcl.integrators import registry, units
from mltcl.integrators.base import ProgressFn, RenderResult, begin
from mltcl.memory import Need, film_bytes

ENTRY = "integrators/path.cl"
BOX_MAX_SPP = 64              # box filter: samples per pixel per launch at most (float32 pixel sums)

#: settings (declared in mltcl/integrators/registry.py PATH)
PathSettings = registry.PATH.settings_class()


def film_padding(rfilter: str, radius, stddev) -> int:
    """The padding of a Film's accumulators (mltcl/film.py), for memory planning."""
    if rfilter == "box":
        return 0
    r = radius if radius is not None else (1.0 if rfilter == "tent" else 4.0 * stddev)
    return int(math.ceil(2.0 * r))


def max_alloc_bytes(ctx) -> int:
    """The smallest CL_DEVICE_MAX_MEM_ALLOC_SIZE of the render's devices: units are sized
    so that their buffers fit it (no real device has less than MAX_RECORD_BYTES, so the
    units, and the image, do not depend on the devices)."""
    if units.job_of(ctx).client is not None:
        return units.MAX_RECORD_BYTES * 2      # a cluster's workers: a device of at least that (OpenCL's minimum)
    devs = [c.device for c in units.job_of(ctx).contexts] or [ctx.device]
    return int(min(d.max_alloc_mib for d in devs) * (1 << 20))


class SamplePass:
    """What path and bdpt share as passes of mltcl/integrators/units.py: the film and its
    memory, the settings, the film's filter."""

    name = ""

    def __init__(self, spec, ctx, settings):
        self.max_depth, self.rr_depth, self.seed = begin(spec, settings)
        self.settings = settings
        self.width, self.height = ctx.packed.width, ctx.packed.height
        self.n_pixels = self.width * self.height
        self.rfilter, self.radius, self.stddev = ctx.rfilter, ctx.rfilter_radius, ctx.rfilter_stddev
        self.box = self.rfilter == "box"

    def __getstate__(self):
        """Picklable (a cluster's tasks carry the pass): the settings as a dict."""
        import dataclasses
        d = dict(self.__dict__)
        d["settings"] = dataclasses.asdict(self.settings)
        return d

    def __setstate__(self, d):
        d = dict(d)
        d["settings"] = registry.INTEGRATORS[self.name].settings_class()(**d["settings"])
        self.__dict__.update(d)

    def new_film(self) -> Film:
        return Film(self.width, self.height, self.rfilter, radius=self.radius, stddev=self.stddev)

    def film_need(self) -> Need:
        pad = film_padding(self.rfilter, self.radius, self.stddev)
        return Need(f"a {self.width} x {self.height} film's float64 accumulators",
                    film_bytes(self.width, self.height, pad), "host", "a smaller film (width, height)")

    def record_needs(self, what, floats_per_spp, spp) -> list:
        """A device buffer and its host copy (per unit in flight) of ``floats_per_spp`` x spp floats."""
        n = 4 * floats_per_spp * spp
        change = "a smaller film (width, height)" + ("" if self.box else ", or the box filter")
        return [Need(what, n, "device", change), Need(what + " (host copy)", n, "host", change, per_copy=True)]

    def read(self, dev, bufs, sizes) -> dict:
        """Copy device buffers back: {name: float32 array of sizes[name] floats}."""
        host = {name: np.empty(sizes[name], np.float32) for name in bufs}
        for name, buf in bufs.items():
            cl.enqueue_copy(dev.queue, host[name], buf)
        return host

    @staticmethod
    def nonfinite(dev, bad_buf) -> int:
        bad = np.zeros(1, np.uint32)
        cl.enqueue_copy(dev.queue, bad, bad_buf).wait()
        return int(bad[0])

    @staticmethod
    def reset_counter(dev, bad_buf) -> None:
        cl.enqueue_copy(dev.queue, bad_buf, np.zeros(1, np.uint32))

    def stats(self, n_samples, seconds) -> dict:
        return {"integrator": self.name, "spp": n_samples, "seconds": seconds, "seed": self.seed,
                "max_depth": self.settings.max_depth, "rr_depth": self.rr_depth}


class PathPass(SamplePass):
    name = "path"

    def __init__(self, ctx, settings):
        super().__init__(registry.PATH, ctx, settings)
        if self.box:      # float32 pixel sums: 16 bytes per pixel whatever the spp
            self.tile, self.spp_cap = units.unit_shape(self.n_pixels, BOX_MAX_SPP, launch_bytes=16,
                                                       max_alloc=max_alloc_bytes(ctx))
        else:             # a splat record per sample
            self.tile, self.spp_cap = units.unit_shape(self.n_pixels, 1 << 30, SPLAT.nbytes, SPLAT.nbytes,
                                                       max_alloc=max_alloc_bytes(ctx))
        self.sig = PATH_TRACE_PIXELS if self.box else PATH_TRACE_RECORDS

    def floats(self, spp: int, pixels: int) -> int:
        return 4 * pixels if self.box else SPLAT.floats * pixels * spp

    def plan(self, devices) -> list:
        return [self.film_need()] + self.record_needs("a unit's path samples", self.floats(self.spp_cap, self.tile), 1)

    def prepare(self, ctx):
        dev = ctx.device
        return {"ctx": ctx, "knl": cl.Kernel(ctx.program(ENTRY), self.sig.name),
                "bad": dev.buffer(np.zeros(1, np.uint32), writable=True),
                "out": dev.empty(4 * self.floats(self.spp_cap, self.tile))}

    def run_unit(self, st, unit) -> dict:
        ctx = st["ctx"]
        dev = ctx.device
        self.reset_counter(dev, st["bad"])
        out = {"out_sum": st["out"]} if self.box else {"out_rec": st["out"]}
        dev.launch(st["knl"], unit.pixel_count, *self.sig.bind(
            scene=ctx.scene_args, seed=self.seed, sample_base=unit.sample_base, spp=unit.spp,
            pixel_base=unit.pixel_base, pixel_count=unit.pixel_count, max_depth=self.max_depth,
            rr_depth=self.rr_depth, n_nonfinite=st["bad"], **out))
        host = self.read(dev, {"out": st["out"]}, {"out": self.floats(unit.spp, unit.pixel_count)})["out"]
        if not self.box:
            host = SPLAT.kept(host)
        return {"out": host, "nonfinite": self.nonfinite(dev, st["bad"])}

    def merge(self, film: Film, raw, unit) -> None:
        if self.box:
            s = raw["out"].reshape(unit.pixel_count, 4).astype(np.float64)
            film.add_pixel_range_sums(unit.pixel_base, s[:, :3], s[:, 3])
        else:
            film.add_samples(*SPLAT.film_rgb(raw["out"]))

    def image(self, film: Film, n_samples: int) -> np.ndarray:
        return film.develop()


def run_path(ctx, settings: PathSettings, progress: Optional[ProgressFn] = None) -> RenderResult:
    """ctx: mltcl.render.RenderContext (device, packed scene, uploaded buffers, film spec;
    ctx.job: the devices, checkpoint and cluster of the render)."""
    return units.run_units(PathPass(ctx, settings), settings, progress, units.job_of(ctx))
