"""What every integrator shares: the built program, the uploaded scene, the launch loop
with a sample or time budget, progress reporting and interruption."""
from __future__ import annotations

import time as _time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Dict, Optional

import numpy as np

from mltcl.errors import DeviceError, MltclError, ParameterError

UNBOUNDED_DEPTH = 0xFFFFFFFF

# kernels every integrator program is assembled from (one program per integrator entry file)
ProgressFn = Callable[[float, float, float, str], None]   # (fraction, rate, eta_s, unit)


@dataclass
class RenderResult:
    image: np.ndarray                  # H x W x 3 float32, linear
    stats: Dict[str, object] = field(default_factory=dict)
    interrupted: bool = False
    error: Optional[BaseException] = None


def check_budget(spp, time_s):
    if spp is None and time_s is None:
        raise ParameterError("give a sample budget (spp) or a time budget (time)")
    if spp is not None:
        if not isinstance(spp, (int, np.integer)) or spp <= 0:
            raise ParameterError(f"spp must be a positive integer, got {spp!r}")
    if time_s is not None:
        if not (isinstance(time_s, (int, float)) and np.isfinite(time_s) and time_s > 0):
            raise ParameterError(f"time must be a positive number of seconds, got {time_s!r}")


def check_depth(max_depth, rr_depth):
    """max_depth: >= 1, or -1 for unbounded (Mitsuba); rr_depth: >= 1."""
    def is_int(v):
        return isinstance(v, (int, np.integer)) and not isinstance(v, bool)
    if not is_int(max_depth) or not (max_depth >= 1 or max_depth == -1):
        raise ParameterError(f"max_depth must be an integer >= 1, or -1 for unbounded; got {max_depth!r}")
    if not is_int(rr_depth) or rr_depth < 1:
        raise ParameterError(f"rr_depth must be an integer >= 1, got {rr_depth!r}")
    return (UNBOUNDED_DEPTH if max_depth == -1 else int(max_depth)), int(rr_depth)


def check_seed(seed):
    if not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2 ** 32:
        raise ParameterError(f"seed must be an integer in [0, 2^32), got {seed!r}")
    return int(seed)


class Budget:
    """Tracks work done against an spp (units of work) or wall-time budget."""

    def __init__(self, total_units: Optional[int], time_s: Optional[float], progress: Optional[ProgressFn], unit: str):
        self.total = total_units
        self.time_s = time_s
        self.progress = progress
        self.unit = unit
        self.t0 = _time.perf_counter()
        self.done = 0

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
        self.done += units
        if self.progress is not None:
            el = self.elapsed
            rate = rate_units / el if el > 0 else 0.0
            fr_units = self.done / self.total if self.total else 0.0
            fr_time = el / self.time_s if self.time_s else 0.0
            frac = min(1.0, max(fr_units, fr_time))
            eta = el * (1 - frac) / frac if frac > 0 else float("inf")
            self.progress(frac, rate, eta, self.unit)

    def next_chunk(self, per_unit_s: float, target_s: float = 0.5, cap: int = 1 << 20) -> int:
        """Units to launch next so that a launch takes about target_s."""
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
    """Around an integrator's launch loop: Ctrl-C marks the result interrupted, and an
    error after some work was done is stored in result.error instead of raised, so the
    caller still writes what was rendered (and then reports the error)."""
    import pyopencl as cl
    try:
        yield
    except KeyboardInterrupt:
        result.interrupted = True
    except (MltclError, cl.Error) as e:
        if budget.done == 0:
            raise
        result.error = e if isinstance(e, MltclError) else DeviceError(f"OpenCL error mid-render: {e}")
