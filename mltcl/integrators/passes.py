"""The sample passes of mltcl/integrators/units.py that the integrators share: the film and
its memory (SamplePass), the path tracer's kernels (PixelPass: the path integrator, mlt's
side pass) and BDPT's (BdptPass: the bdpt integrator, mmlt's direct image, mlt's importance
pilot), and the scene's bounding sphere the light subpaths start from (world_sphere).
side_image runs a pass apart from a render, on its devices or cluster."""
from __future__ import annotations

import dataclasses
import math
import os
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import BDPT_TRACE, BDPT_TRACE_STRATEGIES, PATH_TRACE_PIXELS, PATH_TRACE_RECORDS
from mltcl.errors import ParameterError
from mltcl.film import Film
from mltcl.imageio import write_image
from mltcl.integrators import units
from mltcl.integrators.base import begin
from mltcl.integrators.spec import COMMON, UNBOUNDED_DEPTH, Setting, int_setting, settings_class
from mltcl.memory import Need, film_bytes

BDPT_ENTRY = "integrators/bdpt.cl"
BOX_MAX_SPP = 64              # box filter: samples per pixel per launch at most (float32 pixel sums)
# BDPT's path vertices live in fixed private arrays sized at compile time (-D
# MLT_BDPT_MAX_DEPTH, one program per max_depth). max_depth = -1 (unbounded) is rendered with
# paths of up to this many segments; longer paths are not sampled (stats: "max_depth_effective").
UNBOUNDED_CAP = 32

# ---- the passes' settings: the path and bdpt integrators' (their SPECs), and of the passes
# other integrators run (mmlt's direct image, mlt's side pass and pilot)
#: manifold next-event estimation (path, pssmlt's path tracer, bdpt)
MANIFOLD_NEE = Setting("manifold_nee", bool, False, "manifold next-event estimation: connect to light samples hidden "
                       "behind smooth dielectrics through the refraction chain (Newton's method on the specular "
                       "manifold, MIS with BSDF sampling)")
#: the path tracer's wavefront (mltcl/integrators/wavefront.py): auto where the render qualifies
WAVEFRONT = Setting("wavefront", str, "auto", "the wavefront path tracer, the megakernel's image: auto where "
                    "the render qualifies (CPU devices, triangles and spheres, `diffuse` and smooth `conductor` "
                    "and `dielectric` BSDFs, triangle lights, box filter), on "
                    "(an error where not), off (the megakernel)",
                    special=("auto", "on", "off"), must="auto, on or off", metavar="MODE")
PATH_SETTINGS = COMMON + (MANIFOLD_NEE, WAVEFRONT)
BDPT_SETTINGS = COMMON + (
    MANIFOLD_NEE,      # bdpt: the manifold strategy from each camera vertex (integrators/bdpt_manifold.h)
    # one strategy family alone, unweighted (tests, and for looking at what each finds):
    # only_t = 1 is pure light tracing, only_s = 1 next-event estimation alone, only_s = 0
    # emitter hitting alone; both given: the one strategy (s, t)
    int_setting("only_s", None, "use only the strategies with this many light vertices, unweighted",
                minimum=0, must="an integer >= 0", xml=False, metavar="S"),
    int_setting("only_t", None, "use only the strategies with this many camera vertices, unweighted",
                minimum=1, must="an integer >= 1", xml=False, metavar="T"),
    Setting("strategies", str, None, "also write each strategy's image (weighted and unweighted, "
            "paths of up to 6 segments) as EXR files into this folder", xml=False, metavar="DIR",
            must="a folder name"),
)
PathSettings = settings_class("path", PATH_SETTINGS)
BdptSettings = settings_class("bdpt", BDPT_SETTINGS)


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

    def __init__(self, declared, ctx, settings):
        self.max_depth, self.rr_depth, self.seed = begin(declared, settings)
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
        d["settings"] = {"path": PathSettings, "bdpt": BdptSettings}[self.name](**d["settings"])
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


class PixelPass(SamplePass):
    """The path tracer's kernels (kernels/integrators/path_pixel.h) as a pass: ``entry``'s
    kernels ``kernels`` = (box filter: pixel sums, any filter: splat records), built with
    ``defines``, bound with the extra arguments ``args`` (a hooked program's: path.h
    MLT_PATH_HOOK). Settings: PATH_SETTINGS."""
    name = "path"

    def __init__(self, ctx, settings, entry: str, kernels=(PATH_TRACE_PIXELS, PATH_TRACE_RECORDS),
                 defines: Optional[dict] = None, args: Optional[dict] = None):
        super().__init__(PATH_SETTINGS, ctx, settings)
        self.entry, self.defines, self.args = entry, dict(defines or {}), dict(args or {})
        if self.box:      # float32 pixel sums: 16 bytes per pixel whatever the spp
            self.tile, self.spp_cap = units.unit_shape(self.n_pixels, BOX_MAX_SPP, launch_bytes=16,
                                                       max_alloc=max_alloc_bytes(ctx))
        else:             # a splat record per sample
            self.tile, self.spp_cap = units.unit_shape(self.n_pixels, 1 << 30, SPLAT.nbytes, SPLAT.nbytes,
                                                       max_alloc=max_alloc_bytes(ctx))
        self.sig = kernels[0] if self.box else kernels[1]

    def sizes(self, spp: int, pixels: int) -> dict:
        if self.box:
            return {"out_sum": 4 * pixels}
        return {"out_rec": SPLAT.floats * pixels * spp}

    def plan(self, devices) -> list:
        (name, n), = self.sizes(self.spp_cap, self.tile).items()
        return [self.film_need()] + self.record_needs("a unit's path samples", n, 1)

    def prepare(self, ctx):
        return self.new_state(ctx, ctx.program(self.entry, self.defines), self.sig.name)

    def launch(self, st, unit) -> None:
        ctx = st["ctx"]
        ctx.device.launch(st["knl"], unit.pixel_count, *self.sig.bind(
            scene=ctx.scene_args, seed=self.seed, sample_base=unit.sample_base, spp=unit.spp,
            pixel_base=unit.pixel_base, pixel_count=unit.pixel_count, max_depth=self.max_depth,
            rr_depth=self.rr_depth, n_nonfinite=st["bad"], **self.args, **st["bufs"]))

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


def world_sphere(scene) -> np.ndarray:
    """(centre, radius) of a sphere around the scene's geometry: infinite emitters shoot
    their rays from a disk of it."""
    lo, hi = scene.bounds()
    if not np.all(np.isfinite(lo)):
        return np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    c = 0.5 * (lo + hi)
    r = max(float(np.linalg.norm(hi - c)), 1e-3) * 1.01
    return np.array([c[0], c[1], c[2], r], np.float32)


STRATEGY_SEGMENTS = 6        # strategy images: paths of up to this many segments (bdpt.cl BDPT_STRAT_K)


def strategy_index(s: int, t: int) -> int:
    """Index of camera-side strategy (s, t >= 2) in the kernel's out_strat (bdpt.cl)."""
    k = s + t - 1
    return k * (k - 1) // 2 + s


class StrategyImages:
    """Per-strategy accumulation for the strategies setting: camera-side sums on the device
    (box-filtered: a pixel's own samples), light-tracing splats in one film per s."""

    def __init__(self, dev, cap, w, h, rfilter, radius, stddev):
        self.K = min(cap, STRATEGY_SEGMENTS)
        self.n = self.K * (self.K + 1) // 2
        self.w, self.h = w, h
        self.buf = dev.buffer(np.zeros(2 * self.n * w * h * 3, np.float32), writable=True)
        self.films = {(s, weighted): Film(w, h, rfilter, radius=radius, stddev=stddev)
                      for s in range(2, self.K + 1) for weighted in (True, False)}

    def add_splats(self, records, weighted, cap):
        rec = records.reshape(-1, cap, SPLAT.floats)
        for s in range(2, self.K + 1):
            kept = SPLAT.kept(rec[:, s - 1].reshape(-1))
            if len(kept):
                self.films[(s, weighted)].add_splats(*SPLAT.film_rgb(kept))

    def write(self, dev, folder, n_samples):
        os.makedirs(folder, exist_ok=True)
        host = np.empty(2 * self.n * self.w * self.h * 3, np.float32)
        cl.enqueue_copy(dev.queue, host, self.buf).wait()
        sums = host.reshape(2, self.n, self.h, self.w, 3).astype(np.float64) / max(n_samples, 1)
        written = 0
        for k in range(1, self.K + 1):
            for s in range(0, k + 1):
                t = k + 1 - s
                if (s, t) == (1, 1):
                    continue
                for weighted in (True, False):
                    if t == 1:
                        img = self.films[(s, weighted)].develop_splat(1.0 / max(n_samples, 1))
                    else:
                        img = sums[0 if weighted else 1, strategy_index(s, t)].astype(np.float32)
                    name = f"bdpt_s{s}_t{t}{'' if weighted else '_unweighted'}.exr"
                    write_image(os.path.join(folder, name), img, metadata={"s": s, "t": t, "weighted": weighted,
                                                                           "spp": n_samples})
                    written += 1
        return written


class BdptPass(SamplePass):
    """BDPT as a pass of mltcl/integrators/units.py: a unit's camera-side records land in
    the average film, its light-tracing splats in the splat film (scaled by 1 / spp)."""
    name = "bdpt"

    def __init__(self, ctx, settings):
        super().__init__(BDPT_SETTINGS, ctx, settings)
        self.cap = UNBOUNDED_CAP if self.max_depth == UNBOUNDED_DEPTH else self.max_depth
        self.max_depth = self.cap
        self.defines = {"MLT_BDPT_MAX_DEPTH": self.cap}
        if getattr(settings, "manifold_nee", False):
            self.defines["MLT_BDPT_MANIFOLD_NEE"] = 1
        for name, v in (("MLT_BDPT_ONLY_S", settings.only_s), ("MLT_BDPT_ONLY_T", settings.only_t)):
            if v is not None:
                if v > self.cap + 1:
                    raise ParameterError(f"{name.lower()[9:]} must be at most max_depth + 1 = {self.cap + 1}, got {v!r}")
                self.defines[name] = int(v)
        self.sig = BDPT_TRACE_STRATEGIES if settings.strategies else BDPT_TRACE
        self.world = world_sphere(ctx.scene)
        copies = 2 if settings.strategies else 1
        # records per pixel sample: out_cam (1), out_splat (cap) and out_splat_uw (cap)
        self.tile, self.spp_cap = units.unit_shape(self.n_pixels, 1 << 30, SPLAT.nbytes * (1 + copies * self.cap),
                                                   SPLAT.nbytes * self.cap, max_alloc=max_alloc_bytes(ctx))
        self.strat = None

    def sizes(self, spp, pixels) -> dict:
        n = SPLAT.floats * pixels * spp
        out = {"out_cam": n, "out_splat": n * self.cap}
        if self.settings.strategies:
            out["out_splat_uw"] = n * self.cap
        return out

    def plan(self, devices) -> list:
        rows = [self.film_need()]
        for name, n in self.sizes(self.spp_cap, self.tile).items():
            rows += self.record_needs(f"a unit's {name} records", n, 1)
        return rows

    def prepare(self, ctx):
        if self.settings.strategies and self.strat is None:
            self.strat = StrategyImages(ctx.device, self.cap, self.width, self.height, self.rfilter,
                                        self.radius, self.stddev)
            self.strat_dev = ctx.device
        return self.new_state(ctx, ctx.program(BDPT_ENTRY, self.defines), self.sig.name)

    def launch(self, st, unit) -> None:
        ctx = st["ctx"]
        extra = {"out_strat": self.strat.buf} if self.strat else {}
        ctx.device.launch(st["knl"], unit.pixel_count, *self.sig.bind(
            scene=ctx.scene_args, world=self.world, seed=self.seed, sample_base=unit.sample_base,
            spp=unit.spp, pixel_base=unit.pixel_base, pixel_count=unit.pixel_count, max_depth=self.max_depth,
            rr_depth=self.rr_depth, n_nonfinite=st["bad"], **st["bufs"], **extra))

    def raw(self, st, unit, host) -> dict:
        raw = {"out": SPLAT.kept(host["out_cam"]), "splats": SPLAT.kept(host["out_splat"])}
        if self.strat:
            raw["strat"] = (host["out_splat"].copy(), host["out_splat_uw"].copy())
        return raw

    def merge(self, film: Film, raw, unit) -> None:
        film.add_samples(*SPLAT.film_rgb(raw["out"]))
        if len(raw["splats"]):
            film.add_splats(*SPLAT.film_rgb(raw["splats"]))
        if self.strat:
            self.strat.add_splats(raw["strat"][0], True, self.cap)
            self.strat.add_splats(raw["strat"][1], False, self.cap)

    def image(self, film: Film, n_samples: int) -> np.ndarray:
        if not n_samples:
            return film.develop()
        return (film.develop() + film.develop_splat(1.0 / n_samples)).astype(np.float32)

    def stats(self, n_samples, seconds) -> dict:
        return dict(super().stats(n_samples, seconds), max_depth_effective=self.cap)


def side_image(ctx, job, make_pass, settings) -> np.ndarray:
    """The image of the pass ``make_pass(ctx, settings)`` rendered apart from the render of
    ``job`` (mmlt's direct image, mlt's side pass and importance pilot), on its devices or
    cluster, without its checkpoint (the caller keeps the result in its own)."""
    with units.side_pass(ctx, job):
        return units.run_units(make_pass(ctx, settings), settings, None, units.job_of(ctx)).image
