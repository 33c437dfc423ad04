"""RGB images for bitmap textures and environment maps, in linear float32."""
from __future__ import annotations

import os

import numpy as np
import OpenImageIO as oiio

from ..imageio import read_image
from ..tonemap import srgb_to_linear
from .nodes import scene_error

#: extensions whose pixels are linear floats (no sRGB decoding); other files count as
#: float when OpenImageIO reports a float/half/double pixel format
FLOAT_IMAGE_EXTENSIONS = (".exr", ".hdr", ".pfm", ".rgbe")


def _is_float_file(path):
    if os.path.splitext(path)[1].lower() in FLOAT_IMAGE_EXTENSIONS:
        return True
    try:
        inp = oiio.ImageInput.open(path)
        if inp is not None:
            fmt = str(inp.spec().format)
            inp.close()
            return fmt in ("float", "half", "double")
    except Exception:
        pass
    return False


def image_path(node, p) -> str:
    """The path of the image file that the required ``filename`` property of plugin
    ``node`` names, which must exist."""
    if not p.has("filename"):
        raise scene_error(node, f'{node.what}: needs a "filename" string property')
    path = node.path_of(p.string("filename", ""))
    if not os.path.isfile(path):
        raise scene_error(p.node_of("filename"), f'{node.what}: image file not found: "{path}"')
    return path


def load_rgb_image(path, raw, node, what) -> np.ndarray:
    """The image at ``path`` as float32 (H, W, 3), row 0 = top: grey and grey+alpha
    images repeat their first channel, alpha is dropped, and 8/16-bit files are decoded
    from sRGB unless ``raw``. Errors point at ``node`` (the filename property)."""
    try:
        img = read_image(path)  # (H, W, C) float32, C >= 1
    except Exception as e:
        raise scene_error(node, f'{what}: cannot read image "{path}": {e}')
    img = np.asarray(img, dtype=np.float32)
    if img.shape[2] in (1, 2):
        img = np.repeat(img[..., :1], 3, axis=2)
    else:
        img = img[..., :3]
    if not raw and not _is_float_file(path):
        img = srgb_to_linear(img)
    return np.ascontiguousarray(img, dtype=np.float32)
