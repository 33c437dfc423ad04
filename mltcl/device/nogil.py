"""Kernel launches that release Python's GIL while the driver runs them.

pyopencl holds the GIL inside clEnqueueNDRangeKernel, and PoCL's ``basic`` device runs
the kernel inside that call (``pthread`` hands it to its own threads and returns). With
several devices in one process (mltcl/integrators/units.py: a thread per device) a
``basic`` device's launch then stalls every other thread for the kernel's whole length:
with POCL_DEVICES="pthread basic" the single-threaded device did most of the units.
Calling clEnqueueNDRangeKernel through ctypes, which releases the GIL around a foreign
call, lets the other devices run meanwhile.

The OpenCL library is the one pyopencl loaded (its wheel's bundled ICD loader), else
the system's; without one, or when the call fails, pyopencl's own enqueue is used (it
raises pyopencl's exceptions for the failure).
"""
from __future__ import annotations

import ctypes
import ctypes.util
import glob
import os
import threading

import pyopencl as cl

_lock = threading.Lock()
_fn = None          # clEnqueueNDRangeKernel; False when there is none


def _library():
    here = os.path.dirname(cl.__file__)
    for path in sorted(glob.glob(os.path.join(here, ".libs", "libOpenCL*"))) + \
            sorted(glob.glob(os.path.join(here, "..", "pyopencl.libs", "*OpenCL*"))):
        try:
            return ctypes.CDLL(path)
        except OSError:
            continue
    name = ctypes.util.find_library("OpenCL")
    if name:
        try:
            return ctypes.CDLL(name)
        except OSError:
            return None
    return None


def enqueue_fn():
    global _fn
    with _lock:
        if _fn is None:
            lib = _library()
            fn = getattr(lib, "clEnqueueNDRangeKernel", None) if lib is not None else None
            if fn is not None:
                fn.restype = ctypes.c_int32
                fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint32, ctypes.c_void_p, ctypes.c_void_p,
                               ctypes.c_void_p, ctypes.c_uint32, ctypes.c_void_p, ctypes.c_void_p]
            _fn = fn if fn is not None else False
        return _fn


def enqueue_nd_range_kernel(queue, kernel, gsize, lsize, wait_for=None) -> "cl.Event":
    """cl.enqueue_nd_range_kernel for a 1-D launch, with the GIL released during the call."""
    fn = enqueue_fn()
    if fn:
        gws = (ctypes.c_size_t * 1)(int(gsize[0]))
        lws = (ctypes.c_size_t * 1)(int(lsize[0])) if lsize is not None else None
        waits = list(wait_for or ())
        wl = (ctypes.c_void_p * len(waits))(*[e.int_ptr for e in waits]) if waits else None
        ev = ctypes.c_void_p()
        err = fn(queue.int_ptr, kernel.int_ptr, 1, None, gws, lws, len(waits), wl, ctypes.byref(ev))
        if err == 0 and ev.value:
            return cl.Event.from_int_ptr(ev.value, retain=False)
    return cl.enqueue_nd_range_kernel(queue, kernel, gsize, lsize, wait_for=wait_for)
