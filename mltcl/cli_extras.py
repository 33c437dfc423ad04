"""``mltcl render`` flags about what is written besides the image itself, kept apart from
the render flags of mltcl/cli.py:

* display output: ``--exposure EV``, ``--tonemap clamp|filmic``, ``--png-bits 8|16``
  (PNG/JPEG only; an EXR keeps the radiance);
* ``--plot FILE``: the diagnostics of the render's statistics (mltcl/diagnostics.py);
* ``--aov LIST`` (first-hit AOVs as extra EXR channels, mltcl/aov.py), ``--aov-spp N``,
  ``--denoise`` (Open Image Denoise, mltcl/denoise.py; the noisy image goes to
  ``OUT-stem.noisy.ext``).

:func:`add_output_arguments` adds them to the ``render`` parser;
:func:`check_output_options` checks them before the render, :func:`render_options`
gives the keywords of :func:`mltcl.render` and :func:`image_options` those of
:func:`mltcl.write_image` they stand for, :func:`write_render_image` writes the image
(with AOV channels, and the noisy image) and :func:`after_render` what comes after it.
"""
from __future__ import annotations

import argparse
import os
from typing import Any, Dict

from mltcl.aov import parse_aovs, stack
from mltcl.denoise import denoiser_name
from mltcl.diagnostics import plot_stats
from mltcl.errors import ParameterError
from mltcl.imageio import PNG_BITS, write_image
from mltcl.integrators import registry
from mltcl.plots import pyplot
from mltcl.tonemap import TONEMAPS


def _exposure(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of stops, got {text!r}")
    if not abs(v) <= 64:
        raise argparse.ArgumentTypeError(f"must be a number of stops in [-64, 64], got {text!r}")
    return v


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def add_output_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("display output (PNG/JPEG; an EXR keeps the linear radiance)")
    g.add_argument("--exposure", type=_exposure, default=0.0, metavar="EV",
                   help="scale the image by 2^EV before the tone curve (default 0)")
    g.add_argument("--tonemap", choices=TONEMAPS, default="clamp",
                   help="tone curve: clamp (sRGB, clipped at 1; default) or filmic (ACES fit of Narkowicz 2015)")
    g.add_argument("--png-bits", type=int, choices=PNG_BITS, default=8,
                   help="bits per channel of a PNG (default 8)")
    a = p.add_argument_group("AOVs and denoising")
    a.add_argument("--aov", metavar="LIST", default=None,
                   help="first-hit AOVs written as extra EXR channels, named as Mitsuba's aov integrator: "
                        "albedo (albedo.R/G/B), normal (nn.X/Y/Z), depth (dd.T), or Mitsuba's name:type items "
                        "with type albedo, sh_normal or depth; comma-separated")
    a.add_argument("--aov-spp", type=_positive_int, default=None, metavar="N",
                   help="rays per pixel of the AOV pass (default 16)")
    a.add_argument("--denoise", action="store_true",
                   help="denoise with Intel Open Image Denoise, guided by the albedo and normal AOVs; the noisy "
                        "image goes to OUT-stem.noisy.ext; needs the [denoise] extra")
    d = p.add_argument_group("diagnostics")
    d.add_argument("--plot", metavar="FILE", default=None,
                   help="plot the render's statistics over time (pssmlt: acceptance, b, mutations/s, relMSE "
                        "with --reference) to FILE (.png, .pdf, .svg); needs the [plot] extra")


def image_options(args: argparse.Namespace) -> Dict[str, Any]:
    """The write_image keywords of the display flags."""
    return {"exposure": args.exposure, "tonemap": args.tonemap, "bits": args.png_bits}


def check_output_options(args: argparse.Namespace, out: str, integrator: str) -> None:
    """Before rendering: the flags fit the output file and the integrator."""
    if args.png_bits == 16 and os.path.splitext(out)[1].lower() != ".png":
        raise ParameterError(f"--png-bits 16 needs a .png output, got {out!r}")
    if args.plot is not None:
        spec = registry.INTEGRATORS.get(integrator)
        if spec is None or "history" not in {s.name for s in spec.stats}:
            with_history = [n for n, sp in registry.INTEGRATORS.items() if "history" in {s.name for s in sp.stats}]
            raise ParameterError(f"--plot: the {integrator} integrator records no time series to plot "
                                 f"(use --integrator {' or '.join(with_history)})")
        pyplot()                                  # matplotlib is there (or say which extra)
        folder = os.path.dirname(os.path.abspath(args.plot))
        if not os.path.isdir(folder):
            raise ParameterError(f"--plot {args.plot!r}: directory {folder!r} does not exist")
    if args.aov is not None:
        parse_aovs(args.aov)
        if os.path.splitext(out)[1].lower() != ".exr":
            raise ParameterError(f"--aov: AOVs are extra channels of an EXR file; the output is {out!r}")
    if args.denoise:
        denoiser_name()                           # pyoidn is there (or say which extra)
    reference = getattr(args, "reference", None)
    if reference is not None and not os.path.isfile(reference):
        raise ParameterError(f"--reference {reference!r}: no such file")


def after_render(args: argparse.Namespace, result) -> None:
    """What is written after the image: the diagnostics plot."""
    if args.plot is not None:
        print(f"diagnostics -> {plot_stats(result, args.plot)}", flush=True)


def render_options(args: argparse.Namespace) -> Dict[str, Any]:
    """The mltcl.render keywords of the AOV and denoising flags."""
    return {"aovs": args.aov, "denoise": args.denoise, "aov_spp": args.aov_spp}


def noisy_path(out: str) -> str:
    """Where --denoise puts the noisy image: cbox.exr -> cbox.noisy.exr."""
    stem, ext = os.path.splitext(out)
    return f"{stem}.noisy{ext}"


def write_render_image(args: argparse.Namespace, out: str, result, meta: Dict[str, Any]) -> None:
    """The image (its AOVs as extra EXR channels); with --denoise also the noisy one."""
    opts = image_options(args)
    if result.noisy is not None:
        pixels, names = _with_aovs(result.noisy, result.aovs)
        write_image(noisy_path(out), pixels, meta, channel_names=names, **opts)
        meta = dict(meta, denoiser=denoiser_name())
    pixels, names = _with_aovs(result.image, result.aovs)
    write_image(out, pixels, meta, channel_names=names, **opts)


def _with_aovs(image, aovs):
    """(pixels, channel names or None): the image with its AOV channels."""
    if not aovs:
        return image, None
    return stack(image, aovs)


def display_metadata(args: argparse.Namespace, out: str) -> Dict[str, Any]:
    """What a PNG/JPEG header records about its display transform."""
    if os.path.splitext(out)[1].lower() not in (".png", ".jpg", ".jpeg"):
        return {}
    return {"exposure": args.exposure, "tonemap": args.tonemap}
