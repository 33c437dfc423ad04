"""Progress of a render through tqdm: ``Progress`` is the ``progress`` callback of
:func:`mltcl.render` (``(fraction, rate, eta_s, unit)``, called after every launch).

* on a terminal: one tqdm bar that redraws itself (percent, bar, rate, ETA), at most ten
  times a second;
* in a Jupyter notebook: tqdm's notebook widget (``tqdm.auto``) where ipywidgets is
  installed, else tqdm's text bar;
* elsewhere (a log file, a pipe): no redrawing, at most about ten plain lines, one per
  10 % (tqdm's bar would fill a log with carriage returns).

The rate and the ETA are the integrator's (it knows its budget: samples or seconds), so
the bar counts per mille of the budget and shows them as its description.
"""
from __future__ import annotations

import math
import sys

STEPS = 1000              # the bar's total: per mille of the budget
_BAR_FORMAT = "{percentage:5.1f}%|{bar:24}| {desc}"     # desc: the integrator's rate and ETA


def si(x: float) -> str:
    """1234567 -> '1.23 M'."""
    if not math.isfinite(x):
        return "inf"
    for div, pre in ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(x) >= div:
            return f"{x / div:.3g} {pre}"
    return f"{x:.3g} "


def duration(s: float) -> str:
    if not math.isfinite(s):
        return "--"
    s = max(0.0, s)
    if s < 60:
        return f"{s:.1f}s"
    m, sec = divmod(int(round(s)), 60)
    if m < 60:
        return f"{m}m{sec:02d}s"
    h, m = divmod(m, 60)
    return f"{h}h{m:02d}m"


def in_notebook() -> bool:
    """Whether this runs in a Jupyter kernel."""
    ip = sys.modules.get("IPython")
    try:
        shell = ip.get_ipython() if ip is not None else None
    except Exception:
        return False
    return shell is not None and "IPKernelApp" in getattr(shell, "config", {})


class Progress:
    """Progress callback for :func:`mltcl.render`; ``close()`` ends its line or widget.
    ``stream``: where text goes (default stderr); ``notebook``: use the notebook widget
    (default: when running in a Jupyter kernel)."""

    def __init__(self, stream=None, enabled: bool = True, notebook=None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.notebook = in_notebook() if notebook is None else bool(notebook)
        try:
            self.tty = bool(self.stream.isatty())
        except Exception:
            self.tty = False
        self.bar = None
        self.next_decile = 1
        self.rate = 0.0
        self.unit = "samples/s"

    def _open_bar(self, text: str, n: int):
        import importlib.util
        kw = dict(total=STEPS, initial=n, bar_format=_BAR_FORMAT, mininterval=0.1, leave=True, desc=text)
        if self.notebook and importlib.util.find_spec("ipywidgets") is not None:
            from tqdm.auto import tqdm          # the notebook widget
            return tqdm(**kw)
        from tqdm import tqdm                   # text (also in a notebook without ipywidgets)
        return tqdm(file=self.stream, dynamic_ncols=True, **kw)

    def __call__(self, fraction: float, rate: float, eta_s: float, unit: str) -> None:
        self.rate, self.unit = float(rate), str(unit)
        if not self.enabled:
            return
        fraction = min(1.0, max(0.0, float(fraction)))
        text = f"{si(rate)}{unit}  ETA {duration(eta_s)}"
        if self.tty or self.notebook:
            n = int(round(fraction * STEPS))
            if self.bar is None:
                self.bar = self._open_bar(text, n)
            self.bar.set_description_str(text, refresh=False)
            self.bar.update(n - self.bar.n)          # drawn at most every 0.1 s
        elif fraction * 10 + 1e-9 >= self.next_decile:
            self.next_decile = int(fraction * 10 + 1e-9) + 1
            self.stream.write(f"{100 * fraction:5.1f}%  {text}\n")
            self.stream.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
