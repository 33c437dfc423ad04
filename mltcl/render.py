"""The public render entry point: scene + device -> compiled, uploaded RenderContext ->
integrator -> RenderResult. Integrators are looked up by name in INTEGRATORS."""
from __future__ import annotations

import os
from typing import Any, Dict, Optional

from mltcl.compile import PackedScene, compile_scene
from mltcl.device import Device, select_device
from mltcl.errors import ParameterError
from mltcl.integrators.base import ProgressFn
from mltcl.scene.types import Scene

KERNEL_DEFINES: Dict[str, Any] = {}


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
                 bvh_width: Optional[int] = None):
        self.scene = scene
        self.device = device
        width = default_bvh_width(device) if bvh_width is None else bvh_width
        self.packed: PackedScene = compile_scene(scene, hide_emitters, bvh_width=width)
        self.scene_args = self.packed.upload(device)
        cam = scene.camera
        self.rfilter = cam.rfilter
        self.rfilter_radius = cam.rfilter_radius if cam.rfilter == "tent" else None
        self.rfilter_stddev = cam.rfilter_stddev
        self._programs: Dict[tuple, Any] = {}

    def program(self, entry: str, defines: Optional[Dict[str, Any]] = None, prefix: str = ""):
        d = dict(KERNEL_DEFINES)
        d.update(self.packed.kernel_defines())
        d.update(defines or {})
        key = (entry, tuple(sorted(d.items())), prefix)
        if key not in self._programs:
            self._programs[key] = self.device.build([entry], d, prefix=prefix)
        return self._programs[key]


def _device(device) -> Device:
    if isinstance(device, Device):
        return device
    return select_device(device)


def _integrators():
    from mltcl.integrators import path
    table = {"path": (path.PathSettings, path.run_path)}
    try:
        from mltcl.integrators import pssmlt
        table["pssmlt"] = (pssmlt.PssmltSettings, pssmlt.run_pssmlt)
    except (ImportError, AttributeError):
        pass
    return table


def render(scene, integrator: Optional[str] = None, spp: Optional[int] = None,
           time: Optional[float] = None, seed: int = 0, device=None,
           max_depth: Optional[int] = None, rr_depth: Optional[int] = None,
           progress: Optional[ProgressFn] = None, return_result: bool = False, **options):
    """Render ``scene`` (a Scene, a path, or a dict) and return an H x W x 3 float32 image.

    integrator: "path" or "pssmlt" (default: the scene's integrator, else "path").
    spp / time: sample budget (samples per pixel; for MLT, mutations per pixel) or seconds.
    With neither, the scene's sample_count is used. Further keyword ``options`` go to the
    integrator's settings (e.g. ``p_large=0.3, chains=4096`` for pssmlt).
    With ``return_result=True`` the RenderResult (image + stats) is returned instead.
    """
    if not isinstance(scene, Scene):
        from mltcl.scene import load_scene
        scene = load_scene(scene)
    name = integrator or scene.defaults.integrator or "path"
    table = _integrators()
    if name not in table:
        where = "" if integrator else f" (the scene's <integrator type=\"{name}\">; override with --integrator or integrator=)"
        raise ParameterError(f"integrator {name!r} is not available{where}; available: {', '.join(sorted(table))}")
    settings_cls, run = table[name]
    if spp is None and time is None:
        spp = scene.defaults.spp
    kw = dict(spp=spp, time=time, seed=seed,
              max_depth=scene.defaults.max_depth if max_depth is None else max_depth,
              rr_depth=scene.defaults.rr_depth if rr_depth is None else rr_depth)
    fields = set(settings_cls.__dataclass_fields__)
    for k, v in options.items():
        if k not in fields:
            raise ParameterError(f"integrator {name!r} has no option {k!r}; options: {', '.join(sorted(fields))}")
        kw[k] = v
    settings = settings_cls(**kw)
    ctx = RenderContext(scene, _device(device))
    result = run(ctx, settings, progress)
    result.stats.setdefault("device", ctx.device.description)
    result.stats.setdefault("scene", scene.path)
    return result if return_result else result.image


def default_scene_path() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    for cand in (os.path.join(here, "scenes", "cbox.xml"), os.path.join(here, "..", "scenes", "cbox.xml")):
        if os.path.exists(cand):
            return os.path.normpath(cand)
    return os.path.join(here, "scenes", "cbox.xml")
