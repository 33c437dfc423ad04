"""Plots through matplotlib (the optional extra ``[plot]``; without it, a
MissingDependencyError naming the extra). Everything here draws onto a matplotlib
Figure (Agg backend, no display needed) and saves it; the format follows the extension
(.png, .pdf, .svg, ...).

* :func:`plot_toy_1d`: the 1D toy's final chain states per mode (histogram density)
  against f / int f;
* :func:`plot_render_stats`: a render's statistics over time (see
  :func:`mltcl.diagnostics.plot_stats`).
"""
from __future__ import annotations

import os

import numpy as np

from mltcl.errors import ImageIOError, require
from mltcl.progress import in_notebook


def pyplot():
    """matplotlib.pyplot on the Agg backend (a MissingDependencyError when missing)."""
    mpl = require("matplotlib", "plotting", "plot")
    if not in_notebook():          # notebooks keep their inline backend
        mpl.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path, dpi: int = 110) -> str:
    """Save and close ``fig``; an ImageIOError for a path that cannot be written."""
    path = os.fspath(path)
    try:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    except (OSError, ValueError) as e:
        raise ImageIOError(f"cannot write plot {path!r}: {e}") from e
    finally:
        pyplot().close(fig)
    return path


def plot_toy_1d(res, path) -> str:
    """One panel per mode: grey bars = density of the final chain states, red line =
    f / int f (the target), x = 0.5 marked."""
    plt = pyplot()
    modes = list(res.modes)
    fig, axes = plt.subplots(1, len(modes), figsize=(3.6 * len(modes), 3.0), sharey=True, squeeze=False)
    edges = np.linspace(0.0, 1.0, res.bins + 1)
    centres = 0.5 * (edges[:-1] + edges[1:])
    for ax, mode in zip(axes[0], modes):
        m = res.modes[mode]
        ax.bar(centres, m["final_density"], width=1.0 / res.bins, color="0.6", label="final states")
        ax.plot(centres, res.target, color="tab:red", lw=1.8, label="f / ∫f")
        ax.axvline(0.5, color="0.8", lw=0.8, zorder=0)
        ax.set_title(f"{mode} (p_large {m['p_large']:.1f})\nchi2 {m['chi2']:.1f}, dof {m['dof']}, "
                     f"p = {m['p_value']:.2g}", fontsize=9)
        ax.set_xlabel("x")
        ax.set_xlim(0, 1)
    axes[0][0].set_ylabel("density")
    axes[0][0].legend(fontsize=8, loc="upper center")
    fig.tight_layout()
    return save(fig, path)
