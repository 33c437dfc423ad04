"""``mltcl render`` flags about what is written besides the image itself, kept apart from
the render flags of mltcl/cli.py:

* display output: ``--exposure EV``, ``--tonemap clamp|filmic``, ``--png-bits 8|16``
  (PNG/JPEG only; an EXR keeps the radiance);
* ``--plot FILE``: the diagnostics of the render's statistics (mltcl/diagnostics.py).

:func:`add_output_arguments` adds them to the ``render`` parser;
:func:`check_output_options` checks them before the render, :func:`image_options` gives
the keywords of :func:`mltcl.write_image` they stand for and :func:`after_render` writes
what comes after the image.
"""
from __future__ import annotations

import argparse
from typing import Any, Dict

from mltcl.imageio import PNG_BITS
from mltcl.tonemap import TONEMAPS


def _exposure(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of stops, got {text!r}")
    if not abs(v) <= 64:
        raise argparse.ArgumentTypeError(f"must be a number of stops in [-64, 64], got {text!r}")
    return v


def add_output_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("display output (PNG/JPEG; an EXR keeps the linear radiance)")
    g.add_argument("--exposure", type=_exposure, default=0.0, metavar="EV",
                   help="scale the image by 2^EV before the tone curve (default 0)")
    g.add_argument("--tonemap", choices=TONEMAPS, default="clamp",
                   help="tone curve: clamp (sRGB, clipped at 1; default) or filmic (ACES fit of Narkowicz 2015)")
    g.add_argument("--png-bits", type=int, choices=PNG_BITS, default=8,
                   help="bits per channel of a PNG (default 8)")
    d = p.add_argument_group("diagnostics")
    d.add_argument("--plot", metavar="FILE", default=None,
                   help="plot the render's statistics over time (pssmlt: acceptance, b, mutations/s, relMSE "
                        "with --reference) to FILE (.png, .pdf, .svg); needs the [plot] extra")


def image_options(args: argparse.Namespace) -> Dict[str, Any]:
    """The write_image keywords of the display flags."""
    return {"exposure": args.exposure, "tonemap": args.tonemap, "bits": args.png_bits}


def check_output_options(args: argparse.Namespace, out: str, integrator: str) -> None:
    """Before rendering: the flags fit the output file and the integrator."""
    import os
    from mltcl.errors import ParameterError
    from mltcl.integrators import registry
    if args.png_bits == 16 and os.path.splitext(out)[1].lower() != ".png":
        raise ParameterError(f"--png-bits 16 needs a .png output, got {out!r}")
    if args.plot is not None:
        spec = registry.INTEGRATORS.get(integrator)
        if spec is None or "history" not in {s.name for s in spec.stats}:
            with_history = [n for n, sp in registry.INTEGRATORS.items() if "history" in {s.name for s in sp.stats}]
            raise ParameterError(f"--plot: the {integrator} integrator records no time series to plot "
                                 f"(use --integrator {' or '.join(with_history)})")
        from mltcl.plots import pyplot
        pyplot()                                  # matplotlib is there (or say which extra)
        folder = os.path.dirname(os.path.abspath(args.plot))
        if not os.path.isdir(folder):
            raise ParameterError(f"--plot {args.plot!r}: directory {folder!r} does not exist")
    reference = getattr(args, "reference", None)
    if reference is not None and not os.path.isfile(reference):
        raise ParameterError(f"--reference {reference!r}: no such file")


def after_render(args: argparse.Namespace, result) -> None:
    """What is written after the image: the diagnostics plot."""
    if args.plot is not None:
        from mltcl.diagnostics import plot_stats
        print(f"diagnostics -> {plot_stats(result, args.plot)}", flush=True)


def display_metadata(args: argparse.Namespace, out: str) -> Dict[str, Any]:
    """What a PNG/JPEG header records about its display transform."""
    import os
    if os.path.splitext(out)[1].lower() not in (".png", ".jpg", ".jpeg"):
        return {}
    return {"exposure": args.exposure, "tonemap": args.tonemap}
