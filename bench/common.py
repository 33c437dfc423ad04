"""Helpers shared by the bench/*.py scripts: repo import path, commit id, device name and
the one-JSON-object output every bench prints.

    from common import commit, device_name, emit
    emit("path", figures, device=device_name(dev))
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from contextlib import contextmanager

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if REPO not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, REPO)


def commit() -> str | None:
    """Short commit id of the checkout (None outside a git work tree)."""
    try:
        r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                           timeout=10, cwd=REPO)
        return (r.stdout.strip() or None) if r.returncode == 0 else None
    except Exception:
        return None


def device_name(device=None) -> str:
    """Description of an mltcl Device (or of the default one)."""
    try:
        if device is None:
            from mltcl.device import select_device
            device = select_device()
        return str(getattr(device, "description", device))
    except Exception as e:  # no OpenCL device: the bench reports it instead of failing
        return f"unavailable ({e})"


def jsonable(v):
    """numpy scalars/arrays, non-finite floats -> plain JSON values (recursively)."""
    try:
        import numpy as np
        if isinstance(v, np.generic):
            v = v.item()
        elif isinstance(v, np.ndarray):
            v = v.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(v, dict):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if v is None or isinstance(v, (str, int, bool)):
        return v
    return str(v)


def emit(bench: str, figures: dict, device: str | None = None, **extra) -> dict:
    """Print the bench's single JSON object on stdout (and return it)."""
    doc = {"bench": bench, "commit": commit(), "device": device if device is not None else device_name(),
           "figures": jsonable(figures)}
    doc.update(jsonable(extra))
    print(json.dumps(doc), flush=True)
    return doc


def log(*a) -> None:
    """Progress notes go to stderr so stdout stays one JSON object."""
    print(*a, file=sys.stderr, flush=True)


@contextmanager
def timed(out: dict, key: str):
    t = time.perf_counter()
    try:
        yield
    finally:
        out[key] = round(time.perf_counter() - t, 4)


def run_timed(cmd, env) -> float:
    """Wall seconds of a whole process (run from the temp folder); its stderr on failure."""
    return run_timed_cpu(cmd, env)[0]


def run_timed_cpu(cmd, env):
    """(wall seconds, CPU seconds: user + system of all its threads) of a whole process, as
    run_timed. CPU seconds move much less than wall seconds with a shared machine's load."""
    import resource
    import tempfile

    def children_cpu():
        r = resource.getrusage(resource.RUSAGE_CHILDREN)
        return r.ru_utime + r.ru_stime
    c, t = children_cpu(), time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=tempfile.gettempdir())
    dt, dc = time.perf_counter() - t, children_cpu() - c
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{r.stderr[-2000:]}")
    return dt, dc
