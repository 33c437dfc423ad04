"""The path tracer as a wavefront (kernels/integrators/path_wavefront.cl) for the scenes its
scalar shade covers: a pass of mltcl/integrators/units.py with PixelPass's units (the same
tiles, samples per unit, seeds and pixel sums), so its image, checkpoints and cluster tasks
are the megakernel's bit for bit, but for a ray through an edge two triangles share: both
are hit at the same t, and which one is reported depends on the order the traversals reach
their leaves (tests/unit/test_bvh_packet.py), so the hit point may differ in its last bits
(ajar, 256 x 256 at 16 spp: 2 pixels of 65536, by at most 2.4e-7). A unit's paths go
through queues of at most CHUNK paths;
per vertex the host reads two counters (paths left, shadow rays), nothing else; the
compaction keeps the paths' order."""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
import pyopencl as cl

from mltcl.device import kernel_args as K
from mltcl.device.constants import NULL, MAT_FLAGS, LIGHT
from mltcl.errors import ParameterError
from mltcl.integrators import units
from mltcl.integrators.passes import PixelPass
from mltcl.memory import Need
from mltcl.scene.bsdf_plugin import BSDF_PLUGINS

ENTRY = "integrators/path_wavefront.cl"
NULL_INDEX = NULL["NULL_INDEX"]
CHUNK = units.UNIT_SAMPLES      # paths per queue at most: a unit's paths are one queue
_BLOCK = dict(K.WF_LAYOUT_DEFINES)["WF_BLOCK"]      # paths per block of the compaction
PACKET = dict(K.WF_LAYOUT_DEFINES)["WF_PACKET"]     # rays per work-item of pwf_trace and pwf_shadow
#: the BSDFs wf_shade_scalar covers: diffuse always, each other one under -D WF_<NAME>
_SHADE_BSDFS = ("diffuse", "conductor", "dielectric")
_WORDS = {kind: K.wf_offsets(kind)["WORDS"] for kind in K.WF_LAYOUTS}


def scene_reason(packed, rfilter: str, manifold_nee: bool) -> Optional[str]:
    """None where the wavefront's kernels (path_wavefront.cl pwf_camera, path_wavefront.h
    wf_shade_scalar) cover the scene: the 8-wide BVH, a pinhole camera, triangles (and
    spheres), none moving, every material a `diffuse`, a smooth `conductor` or a smooth
    `dielectric` without texture, opacity, normal map or twosided, only triangle area lights, the box filter, no
    manifold NEE; else why not, in words."""
    mats = packed.materials
    diffuse = BSDF_PLUGINS["diffuse"].code
    checks = (
        (packed.bvh_width == 8, f"the BVH is {packed.bvh_width}-wide (packet traversal reads the 8-wide one)"),
        (not packed.has_motion, "the scene moves"),
        (float(packed.camera[0]["aperture_radius"]) == 0.0, "the camera is a thin lens (aperture_radius > 0)"),
        (packed.n_tris > 0, "the scene has no triangles"),
        (packed.env_light == NULL_INDEX, "the scene has an environment light"),
        (packed.n_lights > 0 and bool(np.all(packed.lights["type"][:packed.n_lights] == LIGHT["triangle"])),
         "a light is not a triangle area light"),
        (bool(np.all(np.isin(mats["type"], [BSDF_PLUGINS[n].code for n in _SHADE_BSDFS]))),
         "a BSDF is not `diffuse`, `conductor` or `dielectric`"),
        (bool(np.all(np.where(mats["type"] == diffuse, mats["tex0"], mats["tex1"]) == NULL_INDEX)),
         "a diffuse reflectance or a specular_reflectance is a texture"),
        (bool(np.all((mats["flags"] & (MAT_FLAGS["twosided"] | MAT_FLAGS["normalmap"])) == 0)),
         "a BSDF is twosided or has a normal map"),
        (bool(np.all((mats["tex_normal"] == NULL_INDEX) & (mats["tex_opacity"] == NULL_INDEX)
                     & (mats["opacity"] >= 1.0))), "a BSDF has a mask (opacity) or a bump map"),
        (rfilter == "box", f"the film's filter is {rfilter!r}, not 'box'"),
        (not manifold_nee, "manifold_nee is on"),
    )
    return next((why for ok, why in checks if not ok), None)


def device_reason(device) -> Optional[str]:
    """None on a CPU device (the wavefront's kernels are shaped for its work-item
    vectoriser), else why not."""
    if getattr(device, "is_cpu", False) and not getattr(device, "is_gpu", False):
        return None
    return f"{getattr(device, 'name', 'the device')} is not a CPU (a GPU runs one path per work-item)"


def use_wavefront(mode: str, packed, rfilter: str, manifold_nee: bool, devices) -> bool:
    """The wavefront setting's rule: ``off`` never; ``auto`` where the scene qualifies
    (scene_reason) and every device is a CPU; ``on`` the same or a ParameterError naming
    why not."""
    if mode == "off":
        return False
    why = scene_reason(packed, rfilter, manifold_nee) or next(
        (r for r in (device_reason(d) for d in devices) if r), None)
    if why is not None and mode == "on":
        raise ParameterError(f"wavefront on: the wavefront path tracer does not cover this render: {why} "
                             f"(use wavefront auto or off)")
    return why is None


def cdf_steps(n_lights: int) -> int:
    """wf_light_pick's bisection steps: ceil(log2 n_lights), at least 1."""
    return max(1, int(math.ceil(math.log2(max(n_lights, 1)))))


def shade_defines(packed) -> dict:
    """The -D values of wf_shade_scalar for a qualifying scene: the light pick's steps and
    the kinds of surface it holds besides diffuse triangles."""
    return {"WF_CDF_STEPS": cdf_steps(packed.n_lights), "WF_SPHERES": int(packed.n_spheres > 0),
            **{f"WF_{n.upper()}": int(bool(np.any(packed.materials["type"] == BSDF_PLUGINS[n].code)))
               for n in _SHADE_BSDFS if n != "diffuse"}}


#: emissive triangles of a shape type with an area emitter, for the prebuild's guess of the
#: light count (another type: a guess of 1; a wrong guess costs only a background build)
_EMITTER_TRIANGLES = {"rectangle": 2, "cube": 12}


def outline_defines(ol, options, device) -> Optional[dict]:
    """The prebuild's guess (mltcl/prebuild.py) from a scene file's outline (scene.load.Outline),
    before the scene is built: the wavefront's -D values where nothing in the outline is
    against a wavefront render on ``device`` (scene_reason and use_wavefront decide at render
    time), else None."""
    kinds = {}
    for tag, kind in ol.types:
        kinds.setdefault(tag, set()).add(kind)
    if (options.get("wavefront", "auto") == "off" or options.get("manifold_nee") or device_reason(device)
            or ol.animated or ol.rfilter != "box" or kinds.get("sensor", set()) - {"perspective"}
            or not kinds.get("bsdf", set()) <= set(_SHADE_BSDFS) or kinds.get("texture")
            or kinds.get("emitter", set()) - {"area"} or not ol.emitter_shapes or "sphere" in ol.emitter_shapes):
        return None
    lights = sum(_EMITTER_TRIANGLES.get(t, 1) for t in ol.emitter_shapes)
    return {**dict(K.WF_LAYOUT_DEFINES), "WF_CDF_STEPS": cdf_steps(lights),
            "WF_SPHERES": int("sphere" in kinds.get("shape", ())),
            **{f"WF_{n.upper()}": int(n in kinds.get("bsdf", ())) for n in _SHADE_BSDFS if n != "diffuse"}}


def outline_launches(first: int, pixels: int) -> list:
    """The wavefront's kernels over a first chunk of ``first`` paths of a unit of ``pixels``
    pixels, as WavefrontPass launches them (the prebuild's warm-up shapes)."""
    blocks = -(-first // _BLOCK)
    packets = -(-first // PACKET)
    return [(K.PWF_CAMERA, first, "auto"), (K.PWF_TRACE, packets, "auto"), (K.PWF_SHADE, first, "auto"),
            (K.PWF_COUNT, blocks, "auto"), (K.PWF_SCAN, 1, "auto"), (K.PWF_LISTS, blocks, "auto"),
            (K.PWF_GATHER, first, "auto"), (K.PWF_SHADOW, packets, "auto"), (K.PWF_ACCUMULATE, pixels, "auto")]


class WavefrontPass(PixelPass):
    """PixelPass's box-filter units rendered by path_wavefront.cl, in chunks of at most
    CHUNK paths: per device state holds one chunk's queues and the radiance of the largest
    unit."""

    def __init__(self, ctx, settings, entry_defines: dict):
        super().__init__(ctx, settings, "integrators/path.cl", defines=entry_defines)
        self.cap = min(self.tile * self.spp_cap, CHUNK)
        self.radiance_floats = 3 * self.tile * self.spp_cap
        self.wf_defines = {**dict(K.WF_LAYOUT_DEFINES), **shade_defines(ctx.packed)}

    def stats(self, n_samples, seconds) -> dict:
        return {**super().stats(n_samples, seconds), "wavefront": True}

    def plan(self, devices) -> list:
        words = 2 * _WORDS["S"] + _WORDS["SH"] + _WORDS["H"] + 4
        return super().plan(devices) + [
            Need("a chunk's path queues", 4 * words * self.cap, "device", "a smaller film (width, height)", single=False),
            Need("a unit's path radiance", 4 * self.radiance_floats, "device", "a smaller film (width, height)")]

    def prepare(self, ctx):
        prg = ctx.program(ENTRY, self.wf_defines)
        st = self.new_state(ctx, prg, K.PWF_ACCUMULATE.name)
        dev, cap = ctx.device, self.cap
        st["wf"] = {kn.name: cl.Kernel(prg, kn.name) for kn in K.PWF_KERNELS}
        st["queues"] = {"state": dev.empty(4 * _WORDS["S"] * cap), "next_state": dev.empty(4 * _WORDS["S"] * cap),
                        "shadow": dev.empty(4 * _WORDS["SH"] * cap), "hits": dev.empty(4 * _WORDS["H"] * cap),
                        "alive": dev.empty(4 * cap), "src": dev.empty(4 * cap),
                        "shadow_src": dev.empty(4 * cap), "dst": dev.empty(4 * cap),
                        "radiance": dev.empty(4 * self.radiance_floats), "counters": dev.empty(8),
                        "blocks": dev.empty(8 * (-(-cap // _BLOCK)))}
        st["counts"] = np.zeros(2, np.uint32)
        return st

    def _run(self, st, kn, items, per_item=1, **args):
        ctx = st["ctx"]
        if K.SCENE in kn.items:
            args["scene"] = ctx.scene_args
        return ctx.device.launch(st["wf"][kn.name], -(-items // per_item), *kn.bind(**args))

    def launch(self, st, unit) -> None:
        total = unit.spp * unit.pixel_count
        for first in range(0, total, self.cap):
            self._chunk(st, unit, first, min(self.cap, total - first))
        q = st["queues"]
        self._run(st, K.PWF_ACCUMULATE, unit.pixel_count, radiance=q["radiance"], spp=unit.spp,
                  pixel_count=unit.pixel_count, out_sum=st["bufs"]["out_sum"], n_nonfinite=st["bad"])

    def _chunk(self, st, unit, first, count) -> None:
        """Paths [first, first + count) of ``unit``, vertex by vertex until none is left."""
        q, dev = st["queues"], st["ctx"].device
        cap = self.cap
        pix = dict(pixel_base=unit.pixel_base, pixel_count=unit.pixel_count)
        self._run(st, K.PWF_CAMERA, count, seed=self.seed, sample_base=unit.sample_base, **pix, first=first,
                  count=count, cap=cap, state=q["state"])
        depth = 0
        while count:
            self._run(st, K.PWF_TRACE, count, PACKET, state=q["state"], count=count, cap=cap, hits=q["hits"])
            self._run(st, K.PWF_SHADE, count, state=q["state"], hits=q["hits"], count=count, cap=cap, depth=depth,
                      seed=self.seed, max_depth=self.max_depth, rr_depth=self.rr_depth, shadow=q["shadow"],
                      alive=q["alive"])
            n_blocks = -(-count // _BLOCK)
            self._run(st, K.PWF_COUNT, n_blocks, alive=q["alive"], shadow=q["shadow"], count=count, cap=cap,
                      blocks=q["blocks"])
            self._run(st, K.PWF_SCAN, 1, blocks=q["blocks"], n_blocks=n_blocks, counters=q["counters"])
            read = cl.enqueue_copy(dev.queue, st["counts"], q["counters"], is_blocking=False)
            self._run(st, K.PWF_LISTS, n_blocks, state=q["state"], shadow=q["shadow"], alive=q["alive"], count=count,
                      cap=cap, sample_base=unit.sample_base, **pix, blocks=q["blocks"], src=q["src"],
                      shadow_src=q["shadow_src"], dst=q["dst"], radiance=q["radiance"])
            read.wait()
            live, n_shadow = int(st["counts"][0]), int(st["counts"][1])
            if live:
                self._run(st, K.PWF_GATHER, live, state=q["state"], src=q["src"], counters=q["counters"], count=count,
                          cap=cap, next_state=q["next_state"])
            if n_shadow:
                self._run(st, K.PWF_SHADOW, n_shadow, PACKET, shadow=q["shadow"], shadow_src=q["shadow_src"], dst=q["dst"],
                          alive=q["alive"], count=n_shadow, cap=cap, next_state=q["next_state"],
                          radiance=q["radiance"])
            q["state"], q["next_state"] = q["next_state"], q["state"]
            count, depth = live, depth + 1
