"""``mltcl render`` flags about what is written besides the image itself, kept apart from
the render flags of mltcl/cli.py:

* display output: ``--exposure EV``, ``--tonemap clamp|filmic``, ``--png-bits 8|16``
  (PNG/JPEG only; an EXR keeps the radiance).

:func:`add_output_arguments` adds them to the ``render`` parser; :func:`image_options`
gives the keywords of :func:`mltcl.write_image` they stand for.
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


def image_options(args: argparse.Namespace) -> Dict[str, Any]:
    """The write_image keywords of the display flags."""
    return {"exposure": args.exposure, "tonemap": args.tonemap, "bits": args.png_bits}


def check_output_options(args: argparse.Namespace, out: str) -> None:
    """Before rendering: the display flags fit the output file."""
    import os
    from mltcl.errors import ParameterError
    if args.png_bits == 16 and os.path.splitext(out)[1].lower() != ".png":
        raise ParameterError(f"--png-bits 16 needs a .png output, got {out!r}")


def display_metadata(args: argparse.Namespace, out: str) -> Dict[str, Any]:
    """What a PNG/JPEG header records about its display transform."""
    import os
    if os.path.splitext(out)[1].lower() not in (".png", ".jpg", ".jpeg"):
        return {}
    return {"exposure": args.exposure, "tonemap": args.tonemap}
