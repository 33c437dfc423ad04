"""Image reading and writing through OpenImageIO.

* :func:`read_image` / :func:`read_image_with_meta` return float32 ``(H, W, C)`` arrays,
  row 0 = top, values as stored (8-bit files map to [0, 1], no colour conversion).
* :func:`write_image` picks the format from the extension: ``.exr`` (float32 RGB, plus
  extra named channels such as AOVs, with header attributes from ``metadata``),
  ``.png``/``.jpg``/``.jpeg`` (exposure, tone curve and sRGB encoding of
  ``mltcl/tonemap.py``, rounded to 8 bit, or 16 bit for PNG), ``.hdr`` (RGBE) and
  ``.pfm`` (float). Writes are atomic: the image goes to a temporary file in the target
  folder, then ``os.replace``.
"""
from __future__ import annotations

import os
import tempfile

import numpy as np
import OpenImageIO as oiio

from .errors import ImageIOError, ParameterError
from .tonemap import display

#: extension -> (kind, OIIO pixel format)
_FORMATS = {
    ".exr": ("float", oiio.FLOAT),
    ".hdr": ("float", oiio.FLOAT),
    ".pfm": ("float", oiio.FLOAT),
    ".png": ("8bit", oiio.UINT8),
    ".jpg": ("8bit", oiio.UINT8),
    ".jpeg": ("8bit", oiio.UINT8),
}
SUPPORTED_EXTENSIONS = tuple(_FORMATS)
#: bits per channel of PNG output (JPEG is 8 bit)
PNG_BITS = (8, 16)

_INT32_MIN, _INT32_MAX = -(2 ** 31), 2 ** 31 - 1

# mkstemp creates 0600 files; give the final file the usual umask-based mode.
_UMASK = os.umask(0)
os.umask(_UMASK)
_FILE_MODE = 0o666 & ~_UMASK


# ---------------------------------------------------------------------------- PFM orientation
# PFM stores scanlines bottom-to-top. OpenImageIO versions differ on whether their PNM
# plugin flips PFM rows on read and on write (3.2 flips on write but not on read), so
# both directions are calibrated once with a tiny probe file and corrected here.
_PFM_FLIP = {}


def _pfm_flips():
    """Return (flip_after_read, flip_before_write) so that row 0 = top in memory."""
    if not _PFM_FLIP:
        with tempfile.TemporaryDirectory(prefix="mltcl_pfm_") as d:
            # Conforming file: bottom row (2.0) first, top row (1.0) second.
            raw = os.path.join(d, "raw.pfm")
            with open(raw, "wb") as f:
                f.write(b"PF\n1 2\n-1.0\n" + np.array([2, 2, 2, 1, 1, 1], "<f4").tobytes())
            inp = oiio.ImageInput.open(raw)
            top = float(inp.read_image(0, 0, 0, 3, oiio.FLOAT)[0, 0, 0])
            inp.close()
            _PFM_FLIP["read"] = top != 1.0
            # Write top=1, bottom=2 through OIIO and look at the bytes.
            wr = os.path.join(d, "w.pfm")
            out = oiio.ImageOutput.create(wr)
            out.open(wr, oiio.ImageSpec(1, 2, 3, oiio.FLOAT))
            out.write_image(np.array([[[1, 1, 1]], [[2, 2, 2]]], np.float32))
            out.close()
            with open(wr, "rb") as f:
                first = np.frombuffer(f.read()[-24:], "<f4")[0]
            _PFM_FLIP["write"] = first != 2.0
    return _PFM_FLIP["read"], _PFM_FLIP["write"]


def _is_pfm(path: str) -> bool:
    try:
        with open(path, "rb") as f:
            return f.read(2) in (b"PF", b"Pf")
    except OSError:
        return False


# ---------------------------------------------------------------------------- reading

def _geterror(obj=None) -> str:
    msg = ""
    if obj is not None:
        try:
            msg = obj.geterror()
        except Exception:  # pragma: no cover - binding differences
            msg = ""
    if not msg:
        msg = oiio.geterror()
    return msg.strip() or "unknown OpenImageIO error"


def _read(path, want_meta: bool):
    path = os.fspath(path)
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise ImageIOError(f"cannot read image {path!r}: {_geterror()}")
    try:
        spec = inp.spec()
        pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
        if pixels is None:
            raise ImageIOError(f"cannot read image {path!r}: {_geterror(inp)}")
        meta = {}
        if want_meta:
            for attr in spec.extra_attribs:
                meta[attr.name] = attr.value
    finally:
        inp.close()
    arr = np.asarray(pixels, dtype=np.float32)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    elif arr.ndim == 4:  # volume images: keep first slice
        arr = arr[0]
    if _is_pfm(path) and _pfm_flips()[0]:
        arr = arr[::-1]
    return np.ascontiguousarray(arr), meta


def read_image(path) -> np.ndarray:
    """Read an image as float32 ``(H, W, C)``, row 0 = top; raise ImageIOError on failure."""
    return _read(path, False)[0]


def read_image_with_meta(path):
    """Like :func:`read_image`, also returning a dict of the header attributes."""
    return _read(path, True)


# ---------------------------------------------------------------------------- writing

def _set_attribute(spec, key: str, value) -> None:
    if isinstance(value, (bool, np.bool_)):
        value = int(value)
    if isinstance(value, (int, np.integer)):
        v = int(value)
        if _INT32_MIN <= v <= _INT32_MAX:
            spec.attribute(key, oiio.TypeDesc(oiio.INT), v)
        else:  # does not fit the file formats' int attributes: keep it exact as text
            spec.attribute(key, str(v))
    elif isinstance(value, (float, np.floating)):
        spec.attribute(key, oiio.TypeDesc(oiio.FLOAT), float(value))
    else:
        spec.attribute(key, str(value))


def _prepare_pixels(image, kind: str, exposure: float, tonemap: str, bits: int,
                    channel_names) -> np.ndarray:
    img = np.asarray(image)
    extra = channel_names is not None and kind == "float"
    if img.ndim != 3 or img.shape[0] < 1 or img.shape[1] < 1 or \
            (img.shape[2] != 3 if not extra else img.shape[2] != len(channel_names)):
        want = f"(H, W, {len(channel_names)})" if extra else "(H, W, 3)"
        raise ImageIOError(f"write_image expects an {want} image, got shape {img.shape}")
    if kind == "float":
        return np.ascontiguousarray(img, dtype=np.float32)
    x = display(img, exposure, tonemap)
    top = (1 << bits) - 1
    return np.ascontiguousarray(np.rint(x * top).astype(np.uint16 if bits == 16 else np.uint8))


def _check_channels(path: str, ext: str, channel_names) -> None:
    if channel_names is None:
        return
    names = list(channel_names)
    if ext != ".exr":
        raise ImageIOError(f"cannot write image {path!r}: extra channels (AOVs) need an .exr file")
    if names[:3] != ["R", "G", "B"] or len(set(names)) != len(names):
        raise ImageIOError(f"cannot write image {path!r}: channel names must start with R, G, B "
                           f"and be distinct, got {names}")


def write_image(path, image, metadata: dict | None = None, *, exposure: float = 0.0,
                tonemap: str = "clamp", bits: int = 8, channel_names=None) -> None:
    """Write an (H, W, 3) linear float image; the format comes from the extension.

    PNG/JPEG: ``exposure`` (stops), ``tonemap`` ("clamp" or "filmic", mltcl/tonemap.py)
    and ``bits`` (8, or 16 for PNG) decide the display values; float formats store the
    radiance as it is. ``channel_names`` (EXR only): names of all C channels of an
    (H, W, C) image, starting with R, G, B (e.g. AOVs ``albedo.R``)."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in _FORMATS:
        raise ImageIOError(
            f"cannot write image {path!r}: unsupported extension {ext or '(none)'!r}; "
            f"supported: {', '.join(SUPPORTED_EXTENSIONS)}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ImageIOError(f"cannot write image {path!r}: directory {folder!r} does not exist")
    kind, fmt = _FORMATS[ext]
    if bits not in PNG_BITS or (bits == 16 and ext != ".png"):
        raise ParameterError(f"bits must be 8, or 16 for a .png file, got {bits!r} for {ext}")
    if kind == "8bit" and bits == 16:
        fmt = oiio.UINT16
    _check_channels(path, ext, channel_names)
    pixels = _prepare_pixels(image, kind, exposure, tonemap, bits, channel_names)
    if ext == ".pfm" and _pfm_flips()[1]:
        pixels = np.ascontiguousarray(pixels[::-1])
    h, w, c = pixels.shape

    spec = oiio.ImageSpec(w, h, c, fmt)
    if channel_names is not None:
        spec.channelnames = tuple(str(n) for n in channel_names)
    if ext == ".exr":
        spec.attribute("compression", "zip")
    if metadata:
        for key, value in metadata.items():
            if ext == ".png":  # PNG text chunks only hold strings
                spec.attribute(str(key), str(value))
            else:
                _set_attribute(spec, str(key), value)

    base = os.path.basename(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{base}.", suffix=ext, dir=folder)
    except OSError as e:
        raise ImageIOError(f"cannot write image {path!r}: {e}") from e
    os.close(fd)
    ok = False
    try:
        out = oiio.ImageOutput.create(tmp)
        if out is None:
            raise ImageIOError(f"cannot write image {path!r}: {_geterror()}")
        try:
            if not out.open(tmp, spec):
                raise ImageIOError(f"cannot write image {path!r}: {_geterror(out)}")
            if not out.write_image(pixels):
                raise ImageIOError(f"cannot write image {path!r}: {_geterror(out)}")
        finally:
            out.close()
        try:
            os.chmod(tmp, _FILE_MODE)
            os.replace(tmp, path)
        except OSError as e:
            raise ImageIOError(f"cannot write image {path!r}: {e}") from e
        ok = True
    finally:
        if not ok:
            try:
                os.unlink(tmp)
            except OSError:
                pass
