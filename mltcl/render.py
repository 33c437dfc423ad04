"""The public render entry point: scene + device -> compiled, uploaded RenderContext ->
integrator -> RenderResult. Integrators, their settings and statistics are looked up in
mltcl/integrators/registry.py."""
from __future__ import annotations

import os
from typing import Any, Dict, Optional

from mltcl.compile import PackedScene, compile_scene
from mltcl.device import Device, select_device
from mltcl.errors import ParameterError
from mltcl.integrators import registry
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
        self.packed: PackedScene = compile_scene(scene, hide_emitters, bvh_width=width, device=device)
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


def render(scene, integrator: Optional[str] = None, spp: Optional[int] = None,
           time: Optional[float] = None, seed: Optional[int] = None, device=None,
           max_depth: Optional[int] = None, rr_depth: Optional[int] = None,
           progress: Optional[ProgressFn] = None, return_result: bool = False, aovs=None,
           denoise: bool = False, aov_spp: Optional[int] = None, **options):
    """Render ``scene`` (a Scene, a path, or a dict) and return an H x W x 3 float32 image.

    integrator: a name in mltcl.integrators.registry.INTEGRATORS ("path", "pssmlt"; default:
    the scene's integrator, else "path").
    spp / time: sample budget (samples per pixel; for MLT, mutations per pixel) or seconds.
    With neither, the scene's sample_count is used. Further keyword ``options`` are the
    integrator's settings (e.g. ``p_large=0.3, chains=4096`` for pssmlt). A setting left
    out (or None) comes from the scene's ``<integrator>``, else from its declared default.
    With ``return_result=True`` the RenderResult (image + stats) is returned instead.
    progress: a callback ``(fraction, rate, eta_s, unit)``, or True for a tqdm bar
    (mltcl/progress.py: the notebook widget in Jupyter, a text bar elsewhere).
    aovs: first-hit AOVs to compute after the render ("albedo,normal,depth" or Mitsuba's
    name:type items; mltcl/aov.py), in ``result.aovs``, from ``aov_spp`` rays per pixel
    (default 16). denoise: denoise the image with Open Image Denoise guided by the albedo
    and normal AOVs (the [denoise] extra); the image before is ``result.noisy``.
    """
    if progress is True:
        from mltcl.progress import Progress
        bar = Progress()
        try:
            return render(scene, integrator, spp, time, seed, device, max_depth, rr_depth, bar,
                          return_result, aovs, denoise, aov_spp, **options)
        finally:
            bar.close()
    if progress is False:
        progress = None
    elif progress is not None and not callable(progress):
        raise ParameterError(f"progress must be a callable (fraction, rate, eta_s, unit), True or None, "
                             f"got {progress!r}")
    if not isinstance(scene, Scene):
        from mltcl.scene import load_scene
        scene = load_scene(scene)
    name = integrator or scene.defaults.integrator or "path"
    spec = registry.get(name, from_scene=not integrator)
    if spp is None and time is None:
        spp = scene.defaults.spp
    given = dict(options, spp=spp, time=time, seed=seed, max_depth=max_depth, rr_depth=rr_depth)
    settings = registry.resolve(spec, given, scene.defaults.options)
    ctx = RenderContext(scene, _device(device), hide_emitters=settings.hide_emitters)
    result = spec.runner()(ctx, settings, progress)
    stats = dict(result.stats or {}, integrator=spec.name)
    stats.setdefault("device", ctx.device.description)
    stats.setdefault("scene", scene.path)
    result.stats = registry.record_settings(spec, settings, stats)
    if (aovs or denoise) and result.image is not None:
        from mltcl.aov import finish
        finish(result, ctx, aovs, denoise, aov_spp, settings.seed)
    return result if return_result else result.image


def default_scene_path() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    for cand in (os.path.join(here, "scenes", "cbox.xml"), os.path.join(here, "..", "scenes", "cbox.xml")):
        if os.path.exists(cand):
            return os.path.normpath(cand)
    return os.path.join(here, "scenes", "cbox.xml")
