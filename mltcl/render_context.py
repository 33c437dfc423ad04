"""A scene compiled and uploaded to one device, plus its programs: what an integrator renders
with (mltcl/render.py makes one per device; a cluster worker makes its own, mltcl/cluster.py)."""
from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence

from mltcl import memory
from mltcl.compile import PackedScene, compile_scene
from mltcl.device import Device, select_device
from mltcl.errors import ParameterError
from mltcl.scene.types import Scene


def default_bvh_width(device: Device) -> int:
    """BVH width for ``device``: ``$MLTCL_BVH_WIDTH`` (2, 4 or 8) if set, else 8 on CPUs
    (one AVX float8 slab test per node) and 4 elsewhere (float4: fewer registers per
    work-item on GPUs)."""
    env = os.environ.get("MLTCL_BVH_WIDTH", "").strip()
    if env:
        try:
            w = int(env)
        except ValueError:
            w = -1
        if w not in (2, 4, 8):
            raise ParameterError(f"MLTCL_BVH_WIDTH must be 2, 4 or 8, got {env!r}")
        return w
    return 8 if getattr(device, "is_cpu", False) else 4


class RenderContext:
    """A scene compiled and uploaded to one device, plus its programs (built once)."""

    def __init__(self, scene: Scene, device: Device, hide_emitters: Optional[bool] = None,
                 bvh_width: Optional[int] = None, packed: Optional[PackedScene] = None):
        self.scene = scene
        self.device = device
        width = default_bvh_width(device) if bvh_width is None else bvh_width
        if packed is None or packed.bvh_width != width:
            packed = compile_scene(scene, hide_emitters, bvh_width=width, device=device)
        self.packed: PackedScene = packed
        memory.check(memory.scene_needs(self.packed), [device])
        self.scene_args = self.packed.upload(device)
        self.job = None            # mltcl.integrators.units.Job, set by render()
        cam = scene.camera
        self.rfilter = cam.rfilter
        self.rfilter_radius = cam.rfilter_radius if cam.rfilter == "tent" else None
        self.rfilter_stddev = cam.rfilter_stddev
        self._programs: Dict[tuple, Any] = {}

    def program(self, entry: str, defines: Optional[Dict[str, Any]] = None, prefix: str = ""):
        d = dict(self.packed.kernel_defines())
        d.update(defines or {})
        key = (entry, tuple(sorted(d.items())), prefix)
        if key not in self._programs:
            self._programs[key] = self.device.build([entry], d, prefix=prefix)
        return self._programs[key]


def device_of(device) -> Device:
    """One device (a Device, or a spec for select_device)."""
    if isinstance(device, Device):
        return device
    return select_device(device)


def contexts_for(scene: Scene, devices: Sequence[Device], hide_emitters=None) -> List[RenderContext]:
    """A RenderContext per device; the scene is compiled once per BVH width."""
    out: List[RenderContext] = []
    for d in devices:
        packed = next((c.packed for c in out if c.packed.bvh_width == default_bvh_width(d)), None)
        out.append(RenderContext(scene, d, hide_emitters=hide_emitters, packed=packed))
    return out


def camera_spec(ctx: RenderContext) -> dict:
    """The film as the checkpoint's scene hash covers it."""
    return {"width": ctx.packed.width, "height": ctx.packed.height, "rfilter": ctx.rfilter,
            "radius": ctx.rfilter_radius, "stddev": ctx.rfilter_stddev}
