"""Renders in Jupyter: a :class:`~mltcl.integrators.base.RenderResult` shows itself
(tonemapped image and its statistics), and :func:`show` displays any image.

* ``RenderResult._repr_png_``: the image as a PNG (sRGB clamp, exposure 0);
* ``RenderResult._repr_html_``: that PNG inline with a table of the statistics;
* ``mltcl.show(image, exposure=0.0, tonemap="clamp")``: an array, an image path or a
  RenderResult, through the display transform of mltcl/tonemap.py; returns a
  :class:`Picture` (which a notebook displays as the cell's value; outside a notebook it
  is just an object with ``png`` bytes).
"""
from __future__ import annotations

import base64
import html
import os
import tempfile

import numpy as np

from mltcl.imageio import read_image, write_image
from mltcl.progress import in_notebook

#: statistics that tables leave out (time series, long per-launch records)
_TABLE_SKIP = ("history",)


def png_bytes(image, exposure: float = 0.0, tonemap: str = "clamp") -> bytes:
    """An (H, W, 3) linear image as 8-bit PNG bytes (through OpenImageIO)."""
    with tempfile.TemporaryDirectory(prefix="mltcl_png_") as d:
        path = os.path.join(d, "image.png")
        write_image(path, np.asarray(image)[:, :, :3], exposure=exposure, tonemap=tonemap)
        with open(path, "rb") as fh:
            return fh.read()


def _format(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def stats_table(stats: dict) -> str:
    """The statistics as an HTML table (numbers and strings only)."""
    rows = []
    for k, v in stats.items():
        if k in _TABLE_SKIP or isinstance(v, (list, tuple, dict, np.ndarray)):
            continue
        rows.append(f"<tr><td style='text-align:left'>{html.escape(str(k))}</td>"
                    f"<td style='text-align:left'>{html.escape(_format(v))}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def _img_tag(png: bytes) -> str:
    return f"<img src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'/>"


class Picture:
    """A tonemapped image for notebooks (``_repr_png_``), with an optional caption."""

    def __init__(self, png: bytes, caption: str = ""):
        self.png = png
        self.caption = caption

    def _repr_png_(self) -> bytes:
        return self.png

    def _repr_html_(self) -> str:
        cap = f"<div>{html.escape(self.caption)}</div>" if self.caption else ""
        return _img_tag(self.png) + cap

    def __repr__(self) -> str:
        return f"<mltcl Picture, {len(self.png)} bytes of PNG{': ' + self.caption if self.caption else ''}>"


class ResultDisplay:
    """Mixed into RenderResult: how a result shows itself in a notebook."""

    def _repr_png_(self) -> bytes:
        return png_bytes(self.image)

    def _repr_html_(self) -> str:
        st = dict(self.stats or {})
        head = (f"<b>{html.escape(str(st.get('integrator', '?')))}</b>, "
                f"{html.escape(_format(st.get('spp', '?')))} spp in {html.escape(_format(st.get('seconds', '?')))} s"
                + (" (interrupted)" if getattr(self, "interrupted", False) else ""))
        return (f"<div style='display:flex;gap:1em;align-items:flex-start'><div>{_img_tag(self._repr_png_())}"
                f"<div>{head}</div></div><div style='max-height:24em;overflow:auto'>{stats_table(st)}</div></div>")


def show(image, exposure: float = 0.0, tonemap: str = "clamp", caption: str = "") -> Picture:
    """Display ``image`` (an (H, W, 3) linear array, an image path or a RenderResult)
    tonemapped (mltcl/tonemap.py); in a notebook it is shown at once."""
    if hasattr(image, "image") and hasattr(image, "stats"):
        image = image.image
    elif isinstance(image, (str, os.PathLike)):
        image = read_image(image)
    a = np.asarray(image)
    if a.ndim == 2:
        a = np.repeat(a[:, :, None], 3, axis=2)
    elif a.ndim == 3 and a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    pic = Picture(png_bytes(a, exposure, tonemap), caption)
    if in_notebook():
        from IPython.display import display
        display(pic)
    return pic
