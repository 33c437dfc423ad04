"""First-hit AOVs (arbitrary output variables), computed by a small kernel pass of their
own (kernels/integrators/aov.cl), independent of the integrator, and named as Mitsuba 3's
``aov`` integrator names its EXR channels.

An AOV is ``name:type`` as in Mitsuba's ``aovs`` string; the short forms are Mitsuba's
usual names:

=========== ================ =============================================
given       name:type        channels
=========== ================ =============================================
``albedo``  ``albedo:albedo`` ``albedo.R``, ``albedo.G``, ``albedo.B``
``normal``  ``nn:sh_normal``  ``nn.X``, ``nn.Y``, ``nn.Z`` (world space)
``depth``   ``dd:depth``      ``dd.T`` (distance from the camera along the ray)
=========== ================ =============================================

Each is the mean over ``spp`` rays per pixel (jittered, box filter), so edges are
antialiased as in the render. The albedo is pi times the BSDF towards the shading normal
(Mitsuba's ``eval_diffuse_reflectance``: the reflectance of a diffuse surface, 0 for
mirrors and glass); pixels that see no surface get 0 everywhere.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pyopencl as cl

from mltcl.denoise import denoise as run_denoise, denoiser_name
from mltcl.device.constants import AOV_PIXEL
from mltcl.device.kernel_args import AOV_FIRST_HIT
from mltcl.errors import ParameterError
from mltcl.render_context import RenderContext, device_of
from mltcl.scene import load_scene

ENTRY = "integrators/aov.cl"
DEFAULT_SPP = 16

#: AOV type -> (channel suffixes, the AOV_PIXEL fields holding them)
AOV_TYPES: Dict[str, Tuple[Tuple[str, ...], Tuple[str, ...]]] = {
    "albedo": (("R", "G", "B"), ("albedo_r", "albedo_g", "albedo_b")),
    "sh_normal": (("X", "Y", "Z"), ("normal_x", "normal_y", "normal_z")),
    "depth": (("T",), ("depth",)),
}
#: the short forms of ``--aov``
SHORT_NAMES = {"albedo": ("albedo", "albedo"), "normal": ("nn", "sh_normal"), "depth": ("dd", "depth")}


def parse_aovs(spec) -> List[Tuple[str, str]]:
    """``"albedo,normal,dd:depth"`` (or a sequence of items) -> [(name, type), ...]."""
    items = [t.strip() for t in (spec.split(",") if isinstance(spec, str) else spec)]
    out: List[Tuple[str, str]] = []
    for item in items:
        if not item:
            raise ParameterError(f"aov: empty item in {spec!r}")
        if ":" in item:
            name, _, kind = item.partition(":")
            name, kind = name.strip(), kind.strip()
        elif item in SHORT_NAMES:
            name, kind = SHORT_NAMES[item]
        else:
            raise ParameterError(f"aov: unknown AOV {item!r}; give {', '.join(SHORT_NAMES)} or name:type "
                                 f"with type one of {', '.join(AOV_TYPES)}")
        if kind not in AOV_TYPES or not name:
            raise ParameterError(f"aov: bad AOV {item!r}: name:type with type one of {', '.join(AOV_TYPES)}")
        if any(n == name for n, _ in out):
            raise ParameterError(f"aov: the name {name!r} is given twice")
        out.append((name, kind))
    return out


def channel_names(aovs: Sequence[Tuple[str, str]]) -> List[str]:
    return [f"{name}.{c}" for name, kind in aovs for c in AOV_TYPES[kind][0]]


def first_hit(ctx, spp: int = DEFAULT_SPP, seed: int = 0) -> np.ndarray:
    """The AOV kernel on a RenderContext: (H, W, MLT_AOV_NFLOATS) float32, fields AOV_PIXEL."""
    if not isinstance(spp, (int, np.integer)) or isinstance(spp, bool) or spp < 1:
        raise ParameterError(f"aov_spp must be a positive integer, got {spp!r}")
    dev, ps = ctx.device, ctx.packed
    npix = ps.width * ps.height
    n = len(AOV_PIXEL)
    buf = dev.empty(4 * n * npix)
    knl = cl.Kernel(ctx.program(ENTRY), AOV_FIRST_HIT.name)
    dev.launch(knl, npix, *AOV_FIRST_HIT.bind(scene=ctx.scene_args, seed=int(seed), spp=int(spp), out=buf))
    host = np.empty(n * npix, np.float32)
    cl.enqueue_copy(dev.queue, host, buf).wait()
    return host.reshape(ps.height, ps.width, n)


def select(px: np.ndarray, aovs) -> Dict[str, np.ndarray]:
    """{channel name: (H, W)} of the AOVs ``aovs`` from the kernel's pixels, in
    Mitsuba's channel order."""
    out: Dict[str, np.ndarray] = {}
    for name, kind in parse_aovs(aovs):
        for suffix, field in zip(*AOV_TYPES[kind]):
            out[f"{name}.{suffix}"] = np.ascontiguousarray(px[:, :, AOV_PIXEL[field]])
    return out


def render_aovs(scene, aovs="albedo,normal,depth", spp: int = DEFAULT_SPP, seed: int = 0, device=None,
                ctx=None) -> Dict[str, np.ndarray]:
    """The AOVs of ``scene`` (a Scene, path or dict): {channel name: (H, W) float32}, in
    Mitsuba's channel order. ``ctx``: an existing RenderContext to reuse."""
    parse_aovs(aovs)
    if ctx is None:
        if not hasattr(scene, "camera"):
            scene = load_scene(scene)
        ctx = RenderContext(scene, device_of(device))
    return select(first_hit(ctx, spp, seed), aovs)


def finish(result, ctx, aovs, denoise: bool, spp: Optional[int], seed: int) -> None:
    """After a render (mltcl.render's ``aovs``/``denoise``): ``result.aovs`` gets the AOVs
    asked for; with ``denoise``, ``result.noisy`` keeps the image and ``result.image``
    becomes the one denoised with the albedo and normal guides."""
    if not aovs and not denoise:
        return
    if aovs:
        parse_aovs(aovs)
    if denoise:
        denoiser_name()                      # pyoidn is there (or which extra to install)
    px = first_hit(ctx, DEFAULT_SPP if spp is None else spp, seed)
    if aovs:
        result.aovs = select(px, aovs)
    if denoise:
        guides = select(px, "albedo,normal")
        result.noisy = result.image
        result.image = run_denoise(result.image, guides)


def stack(image: np.ndarray, aovs: Dict[str, np.ndarray]):
    """(H, W, 3 + n) pixels and their channel names R, G, B, then the AOVs."""
    names = ["R", "G", "B"] + list(aovs)
    planes = [np.asarray(image, np.float32)[:, :, :3]] + [a[:, :, None] for a in aovs.values()]
    return np.concatenate(planes, axis=2), names
