"""What every integrator shares: the built program, the uploaded scene, the launch loop
with a sample or time budget, progress reporting and interruption."""
from __future__ import annotations

import time as _time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Dict, Optional

import numpy as np
import pyopencl as cl

from mltcl.errors import DeviceError, MltclError, ParameterError
from mltcl.integrators.spec import checked, depth
from mltcl.notebook import ResultDisplay

# kernels every integrator program is assembled from (one program per integrator entry file)
ProgressFn = Callable[[float, float, float, str], None]   # (fraction, rate, eta_s, unit)


@dataclass
class RenderResult(ResultDisplay):
    """The image and statistics of a render; in a notebook it shows itself (mltcl/notebook.py)."""
    image: np.ndarray                  # H x W x 3 float32, linear
    stats: Dict[str, object] = field(default_factory=dict)
    interrupted: bool = False
    error: Optional[BaseException] = None
    stop_signal: Optional[str] = None  # "SIGTERM" / "SIGHUP" when a signal interrupted it (mltcl/signals.py)
    aovs: Dict[str, np.ndarray] = field(default_factory=dict)   # first-hit AOVs by channel (mltcl/aov.py)
    noisy: Optional[np.ndarray] = None    # with denoise: the image before denoising


def begin(declared, settings):
    """What every run function does first: the settings checked against their declaration
    ``declared`` (its SPEC's settings, or a pass's) and the budget; returns (max_depth,
    rr_depth, seed) as the kernels take them."""
    checked(declared, settings)
    check_budget(settings.spp, settings.time)
    max_depth, rr_depth = depth(settings)
    return max_depth, rr_depth, int(settings.seed)


def check_budget(spp, time_s):
    """Each value is checked by its declaration (the integrator's SPEC); here only
    that one of them is given."""
    if spp is None and time_s is None:
        raise ParameterError("give a sample budget (spp) or a time budget (time)")


class Budget:
    """Tracks work done against an spp (units of work) or wall-time budget."""

    def __init__(self, total_units: Optional[int], time_s: Optional[float], progress: Optional[ProgressFn], unit: str):
        self.total = total_units
        self.time_s = time_s
        self.progress = progress
        self.unit = unit
        self.t0 = _time.perf_counter()
        self.done = 0
        self.launches = 0
        self.first = 1

    @property
    def elapsed(self) -> float:
        return _time.perf_counter() - self.t0

    def remaining_units(self) -> Optional[int]:
        return None if self.total is None else self.total - self.done

    def finished(self) -> bool:
        if self.total is not None and self.done >= self.total:
            return True
        return self.time_s is not None and self.elapsed >= self.time_s

    def advance(self, units: int, rate_units: float):
        if self.launches == 0:
            self.first = units
        self.done += units
        self.launches += 1
        if self.progress is not None:
            el = self.elapsed
            rate = rate_units / el if el > 0 else 0.0
            fr_units = self.done / self.total if self.total else 0.0
            fr_time = el / self.time_s if self.time_s else 0.0
            frac = min(1.0, max(fr_units, fr_time))
            eta = el * (1 - frac) / frac if frac > 0 else float("inf")
            self.progress(frac, rate, eta, self.unit)

    def next_chunk(self, per_unit_s: float, target_s: float = 0.5, cap: int = 1 << 20) -> int:
        """Units to launch next. With a time budget: so that a launch takes about target_s.
        With a unit budget alone: a schedule that does not depend on timing (the first
        launch's size times 1, 2, 4, ... up to cap), so that the same seed gives the same
        image bit for bit: how the samples are split into launches changes the float32 sums
        the kernels return. ``cap`` bounds the launch size (callers derive it from the film
        and record memory, never from timing)."""
        if self.time_s is None:
            n = min(cap, max(1, self.first) << min(self.launches, 20))
        else:
            n = int(max(1, min(cap, target_s / max(per_unit_s, 1e-9))))
        rem = self.remaining_units()
        if rem is not None:
            n = min(n, rem)
        if self.time_s is not None:
            left = self.time_s - self.elapsed
            n = max(1, min(n, int(left / max(per_unit_s, 1e-9)) + 1))
        return max(1, n)


@contextmanager
def keep_partial(result: RenderResult, budget: Budget):
    """Around an integrator's launch loop: Ctrl-C (or SIGTERM / SIGHUP inside
    mltcl.signals.stop_on_signals) marks the result interrupted, and an
    error after some work was done is stored in result.error instead of raised, so the
    caller still writes what was rendered (and then reports the error)."""
    try:
        yield
    except KeyboardInterrupt as e:
        result.interrupted = True
        result.stop_signal = getattr(e, "signal", None)
    except (MltclError, cl.Error) as e:
        if budget.done == 0:
            raise
        result.error = e if isinstance(e, MltclError) else DeviceError(f"OpenCL error mid-render: {e}")
