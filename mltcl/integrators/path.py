"""Unidirectional path tracer (kernels/integrators/path.cl): the baseline integrator and
the bootstrap sampler of MLT. One work-item per pixel; each work unit (one launch,
mltcl/integrators/units.py) adds a run of samples per pixel; the host film accumulates in
float64, unit by unit in index order."""
from __future__ import annotations

import dataclasses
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
        """Device buffers (one per unit a lane has in flight) and their host copies (per unit
        in flight, counted by run_units) of ``floats_per_spp`` x spp floats."""
        n = 4 * floats_per_spp * spp
        change = "a smaller film (width, height)" + ("" if self.box else ", or the box filter")
        return [Need(what, n, "device", change, copies=self.IN_FLIGHT),
                Need(what + " (host copy)", n, "host", change, per_copy=True)]

    # A lane (mltcl/integrators/units.py) keeps IN_FLIGHT units on its device, each in its own
    # state: while the device runs one, the host reads back and filters another's records.
    # A pass declares sizes(spp, pixels) (its output buffers: {kernel argument: floats}),
    # launch(st, unit) (binds the kernel's arguments and enqueues it) and raw(st, unit, host)
    # (the unit's raw result from its host copies, which the next unit overwrites).
    IN_FLIGHT = 2

    def new_state(self, ctx, program, kernel: str) -> dict:
        """Per-device state of one unit in flight: the kernel, the output buffers for the
        largest unit and their host copies, the non-finite counter."""
        dev = ctx.device
        sizes = self.sizes(self.spp_cap, self.tile)
        return {"ctx": ctx, "knl": cl.Kernel(program, kernel),
                "bad": dev.buffer(np.zeros(1, np.uint32), writable=True),
                "bad_host": np.zeros(1, np.uint32), "zero": np.zeros(1, np.uint32),
                "bufs": {name: dev.empty(4 * n) for name, n in sizes.items()},
                "host": {name: np.empty(n, np.float32) for name, n in sizes.items()},
                "events": [], "unit": None, "views": None}

    def start_unit(self, st, unit) -> None:
        """Enqueue ``unit`` on st's device: counter reset, kernel, and the reads of its
        outputs, none of them waited for."""
        q = st["ctx"].device.queue
        cl.enqueue_copy(q, st["bad"], st["zero"], is_blocking=False)
        self.launch(st, unit)
        sizes = self.sizes(unit.spp, unit.pixel_count)
        st["views"] = {name: a[:sizes[name]] for name, a in st["host"].items()}     # this unit's part
        st["events"] = [cl.enqueue_copy(q, st["views"][name], buf, is_blocking=False)
                        for name, buf in st["bufs"].items()]
        st["events"].append(cl.enqueue_copy(q, st["bad_host"], st["bad"], is_blocking=False))
        st["unit"] = unit
        q.flush()

    def finish_unit(self, st) -> dict:
        """Wait for st's unit; its raw result (copied out of st's host arrays)."""
        cl.wait_for_events(st["events"])
        unit, views = st["unit"], st["views"]
        st["events"], st["unit"], st["views"] = [], None, None
        raw = self.raw(st, unit, views)
        raw["nonfinite"] = int(st["bad_host"][0])
        return raw

    def run_unit(self, st, unit) -> dict:
        """One unit, start to finish (a cluster's task)."""
        self.start_unit(st, unit)
        return self.finish_unit(st)

    def stats(self, n_samples, seconds) -> dict:
        return {"integrator": self.name, "spp": n_samples, "seconds": seconds, "seed": self.seed,
                "max_depth": self.settings.max_depth, "rr_depth": self.rr_depth}


class PathPass(SamplePass):
    name = "path"

    def __init__(self, ctx, settings, mlt_side: Optional[float] = None):
        super().__init__(registry.PATH, ctx, settings)
        self.short_edge = float(mlt_side or 0.0)
        if self.box:      # float32 pixel sums: 16 bytes per pixel whatever the spp
            self.tile, self.spp_cap = units.unit_shape(self.n_pixels, BOX_MAX_SPP, launch_bytes=16,
                                                       max_alloc=max_alloc_bytes(ctx))
        else:             # a splat record per sample
            self.tile, self.spp_cap = units.unit_shape(self.n_pixels, 1 << 30, SPLAT.nbytes, SPLAT.nbytes,
                                                       max_alloc=max_alloc_bytes(ctx))
        self.sig = PATH_TRACE_PIXELS if self.box else PATH_TRACE_RECORDS
        self.defines = {"MLT_PATH_MLT_SIDE": 1} if mlt_side is not None else {}
        if getattr(settings, "manifold_nee", False):     # mlt's side pass has no such setting
            self.defines["MLT_PATH_MANIFOLD_NEE"] = 1

    def sizes(self, spp: int, pixels: int) -> dict:
        if self.box:
            return {"out_sum": 4 * pixels}
        return {"out_rec": SPLAT.floats * pixels * spp}

    def plan(self, devices) -> list:
        (name, n), = self.sizes(self.spp_cap, self.tile).items()
        return [self.film_need()] + self.record_needs("a unit's path samples", n, 1)

    def prepare(self, ctx):
        return self.new_state(ctx, ctx.program(ENTRY, self.defines), self.sig.name)

    def launch(self, st, unit) -> None:
        ctx = st["ctx"]
        ctx.device.launch(st["knl"], unit.pixel_count, *self.sig.bind(
            scene=ctx.scene_args, seed=self.seed, sample_base=unit.sample_base, spp=unit.spp,
            pixel_base=unit.pixel_base, pixel_count=unit.pixel_count, max_depth=self.max_depth,
            rr_depth=self.rr_depth, short_edge=self.short_edge, n_nonfinite=st["bad"], **st["bufs"]))

    def raw(self, st, unit, host) -> dict:
        if self.box:
            return {"out": host["out_sum"].copy()}
        return {"out": SPLAT.kept(host["out_rec"])}

    def merge(self, film: Film, raw, unit) -> None:
        if self.box:
            s = raw["out"].reshape(unit.pixel_count, 4).astype(np.float64)
            film.add_pixel_range_sums(unit.pixel_base, s[:, :3], s[:, 3])
        else:
            film.add_samples(*SPLAT.film_rgb(raw["out"]))

    def image(self, film: Film, n_samples: int) -> np.ndarray:
        return film.develop()


def run_path(ctx, settings: PathSettings, progress: Optional[ProgressFn] = None,
             mlt_side: Optional[float] = None) -> RenderResult:
    """ctx: mltcl.render_context.RenderContext (device, packed scene, uploaded buffers, film spec;
    ctx.job: the devices, checkpoint and cluster of the render). mlt_side (d0 of mlt's
    short-edge split, 0: none): only the part mlt renders apart from its chains, the paths
    on which the camera sees an emitter directly or through specular bounces alone (E L,
    E S+ L) and the share 1 - h of the others (path.h MLT_PATH_MLT_SIDE)."""
    return units.run_units(PathPass(ctx, settings, mlt_side), settings, progress, units.job_of(ctx))
