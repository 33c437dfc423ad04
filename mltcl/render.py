"""The public render entry point: scene + device -> compiled, uploaded RenderContext
(mltcl/render_context.py, imported from here too) -> integrator -> RenderResult.
Integrators, their settings and statistics are looked up in mltcl/integrators/registry.py (each
integrator module's SPEC)."""
from __future__ import annotations

import os
import time as _time
from typing import Any, Dict, List, Optional, Sequence

from mltcl import checkpoint as ckm, phases
from mltcl.aov import finish
from mltcl.device import Device, select_device, select_devices
from mltcl.errors import ParameterError
from mltcl.integrators import registry, units
from mltcl.integrators.spec import record_settings, resolve
from mltcl.integrators.base import ProgressFn, RenderResult
from mltcl.progress import Progress
from mltcl.render_context import RenderContext, camera_spec, contexts_for  # noqa: F401
from mltcl.scene.load import load_scene_to_render
from mltcl.scene.loader import skip_integrator
from mltcl.scene.types import Scene


def _devices(device) -> List[Device]:
    if isinstance(device, Device):
        return [device]
    if isinstance(device, (list, tuple)) and device and all(isinstance(d, Device) for d in device):
        return list(device)
    return select_devices(device)


def _resume_settings(ck, spec, given: Dict[str, Any]) -> Dict[str, Any]:
    """The settings of a resumed render: the checkpoint's, with the budget (and any setting
    given again, which Checkpoint.check then compares) from ``given``."""
    stored = dict(ck.header["settings"])
    out = {k: v for k, v in stored.items() if k not in ("spp", "time")}
    out.update({k: v for k, v in given.items() if v is not None})
    if given.get("spp") is None and given.get("time") is None:
        budget = ck.header.get("budget", {})
        if budget.get("spp") is not None:
            out["spp"] = budget["spp"]
        elif budget.get("time") is not None:
            out["time"] = max(1e-9, float(budget["time"]) - float(ck.header.get("seconds", 0.0)))
    return out


def _budget(settings, ck) -> Dict[str, Any]:
    """The render's whole budget, as its checkpoints record it: spp, or the seconds of every
    run so far (a resumed checkpoint's) plus this run's time."""
    before = float(ck.header.get("seconds", 0.0)) if ck is not None else 0.0
    return {"spp": settings.spp, "time": None if settings.time is None else before + float(settings.time)}


def render(scene=None, integrator: Optional[str] = None, spp: Optional[int] = None,
           time: Optional[float] = None, seed: Optional[int] = None, device=None,
           max_depth: Optional[int] = None, rr_depth: Optional[int] = None,
           progress: Optional[ProgressFn] = None, return_result: bool = False,
           checkpoint: Optional[str] = None, checkpoint_every: Optional[float] = None,
           resume=None, client=None, aovs=None, denoise: bool = False, aov_spp: Optional[int] = None,
           **options):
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
    device: one device (index, name substring, Device), several (``"all"``, ``"0,2"``, a
    list), default ``$MLTCL_DEVICE`` (which may be a list too), else the first GPU, else
    the CPU. Work units go to whichever device is free (mltcl/integrators/units.py).
    checkpoint: a file the render's state is written to every ``checkpoint_every`` seconds
    (default 60) and at the end; resume: such a file (or a loaded mltcl.checkpoint
    Checkpoint): the render continues where it stopped, to the ``spp`` or for ``time``
    more seconds given, else to its own budget (``scene`` may be left out: the checkpoint's
    scene file and parameters are loaded). client: a ``dask.distributed.Client``: units run
    as tasks on its workers (mltcl/cluster.py).
    """
    if progress is True:
        bar = Progress()
        try:
            return render(scene, integrator, spp, time, seed, device, max_depth, rr_depth, bar,
                          return_result, checkpoint=checkpoint, checkpoint_every=checkpoint_every,
                          resume=resume, client=client, aovs=aovs, denoise=denoise, aov_spp=aov_spp,
                          **options)
        finally:
            bar.close()
    if progress is False:
        progress = None
    elif progress is not None and not callable(progress):
        raise ParameterError(f"progress must be a callable (fraction, rate, eta_s, unit), True or None, "
                             f"got {progress!r}")
    ck = None
    if resume is not None:
        ck = resume if isinstance(resume, ckm.Checkpoint) else ckm.load(str(resume))
        if integrator and integrator != ck.integrator:
            raise ckm.CheckpointError(f"checkpoint {ck.path!r} is a {ck.integrator} render, not {integrator}")
        integrator = ck.integrator
        if scene is None:
            scene = _scene_of(ck)
    if scene is None:
        raise ParameterError("render: give a scene (a Scene, an XML path or a dict)")
    if not isinstance(scene, Scene):
        scene = load_scene_to_render(scene, None, integrator)
    if scene.integrator_error is not None:
        if not integrator:
            raise scene.integrator_error
        skip_integrator(scene, integrator)
    name = integrator or scene.defaults.integrator or "path"
    spec = registry.get(name, from_scene=not integrator)
    if ck is None and spp is None and time is None:
        spp = scene.defaults.spp
    given = dict(options, spp=spp, time=time, seed=seed, max_depth=max_depth, rr_depth=rr_depth)
    if ck is not None:
        given = _resume_settings(ck, spec, given)
    settings = resolve(spec, given, scene.defaults.options)
    if checkpoint_every is not None and not (isinstance(checkpoint_every, (int, float)) and checkpoint_every > 0):
        raise ParameterError(f"checkpoint_every must be a positive number of seconds, got {checkpoint_every!r}")
    devices = _devices(device) if client is None else [_host_context_device()]
    contexts = contexts_for(scene, devices, hide_emitters=settings.hide_emitters)
    ctx = contexts[0]
    # the hash names the scene to a checkpoint and to cluster workers (sha256 of every
    # buffer: 0.3 s for a million triangles); a render with neither has no use for it
    h = ckm.scene_hash(ctx.packed, camera_spec(ctx)) if checkpoint or ck is not None or client is not None else ""
    settings_doc = {s.name: getattr(settings, s.name) for s in spec.settings}
    if ck is not None:
        ck.check(spec.name, settings_doc, h)
    ctx.job = units.Job(
        contexts=contexts if client is None else [], client=client,
        checkpoint=str(checkpoint) if checkpoint else None,
        checkpoint_every_s=float(checkpoint_every or units.DEFAULT_CHECKPOINT_EVERY_S),
        resume=ck, scene_hash=h, scene=scene, host=ctx if client is not None else None,
        header={"integrator": spec.name, "settings": settings_doc, "scene_hash": h, "scene": scene.path,
                "params": dict(getattr(scene, "params", None) or {}), "budget": _budget(settings, ck)})
    ctx.job.phases = phases.Phases(ctx.job, ck.arrays if ck is not None and ck.header.get("kind") == "phases" else None)
    try:
        result = spec.run(ctx, settings, progress)
    except KeyboardInterrupt as e:
        result = _stopped_early(ctx.job, e)
    result.stats = dict(result.stats or {})
    _no_chain_work(ctx.job, result)
    result.stats.setdefault("phase", "render")
    result.stats["interrupted"] = bool(result.interrupted)
    stats = dict(result.stats or {}, integrator=spec.name)
    stats.setdefault("device", devices_description([c.device for c in contexts]) if client is None
                     else f"dask cluster {getattr(client, 'scheduler_info', lambda: {})().get('address', '')}")
    stats.setdefault("scene", scene.path)
    stats["checkpoint"] = str(checkpoint) if checkpoint else None
    for k in ("units", "device_share", "resumed_from_spp"):
        stats.setdefault(k, None)
    result.stats = record_settings(spec, settings, stats)
    if (aovs or denoise) and result.image is not None:
        finish(result, ctx, aovs, denoise, aov_spp, settings.seed)
    return result if return_result else result.image


def _stopped_early(job, stop: KeyboardInterrupt) -> RenderResult:
    """A Metropolis render stopped (Ctrl-C, a stop signal) before its chains ran: its phases
    so far are written as a checkpoint (with a checkpoint file; mltcl/phases.py), and the
    result is the image of those phases (their PhaseImage), flagged by stats["phase"]. With
    no image yet, the stop goes on up (carrying ``checkpoint``: the file written, or None)."""
    ph = job.phases
    stop.checkpoint = None
    if ph is None or not (ph.steps or (job.pass_image is not None and job.pass_image.spp > 0)):
        raise stop
    if job.checkpoint:
        phases.save(job)
        stop.checkpoint = job.checkpoint
    img = job.pass_image.image() if job.pass_image is not None else None
    if img is None:
        raise stop
    return RenderResult(image=img, interrupted=True, stop_signal=getattr(stop, "signal", None),
                        stats={"phase": ph.current, "spp": job.pass_image.spp,
                               "seconds": _time.perf_counter() - ph.t0})


def _no_chain_work(job, result: RenderResult) -> None:
    """A Metropolis render whose chains made no mutation (its time budget spent before
    them, or a stop in their first launch): the image of its phases instead (an image of
    the chains' share would be black), flagged by stats["phase"] (the last phase) and spp."""
    img = job.pass_image
    if (result.stats.get("phase", "render") != "render" or result.stats.get("mutations", 1) != 0
            or img is None or not img.spp > 0):
        return
    result.image = img.image()
    result.stats.update(phase=job.phases.current, spp=img.spp)


def devices_description(devices: Sequence[Device]) -> str:
    """"<description>", or "2 x <description> + <other>" for several devices."""
    names: Dict[str, int] = {}
    for d in devices:
        names[d.description] = names.get(d.description, 0) + 1
    return " + ".join(name if n == 1 else f"{n} x {name}" for name, n in names.items())


def _scene_of(ck) -> Scene:
    """The scene a checkpoint was rendered from (its file and parameters)."""
    path = ck.header.get("scene")
    if not path or path.startswith("<") or not os.path.exists(path):
        raise ckm.CheckpointError(f"checkpoint {ck.path!r} was rendered from {path!r}, which cannot be "
                                  "loaded again; give the scene")
    return load_scene_to_render(path, ck.header.get("params", {}), ck.integrator)


def _host_context_device() -> Device:
    """With a cluster, the scene is still compiled here (for its hash and the film); on a
    device of this machine, which renders nothing."""
    return select_device(None)


def default_scene_path() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    for cand in (os.path.join(here, "scenes", "cbox.xml"), os.path.join(here, "..", "scenes", "cbox.xml")):
        if os.path.exists(cand):
            return os.path.normpath(cand)
    return os.path.join(here, "scenes", "cbox.xml")
