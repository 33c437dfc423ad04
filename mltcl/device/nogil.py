"""Kernel launches (and program binary reads) that release Python's GIL while the driver
runs them.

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

The same holds for clGetProgramInfo(CL_PROGRAM_BINARIES) (program_binary): PoCL compiles
a work-group function of every kernel for the binary (2 s for path.cl), during which
pyopencl's get_info holds the GIL and a kernel build in a background thread
(mltcl/prebuild.py) would stop the scene load.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import glob
import os
import threading

import pyopencl as cl

_lock = threading.Lock()
_fns: dict = {}     # OpenCL function name -> its ctypes function, False when there is none
#: cl_program_info values (CL/cl.h)
CL_PROGRAM_BINARY_SIZES = 0x1165
CL_PROGRAM_BINARIES = 0x1166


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


def _cl_function(name: str, argtypes: list):
    """The OpenCL library's function ``name`` (returning cl_int) with ``argtypes``, looked up
    once; False when there is none."""
    with _lock:
        if name not in _fns:
            lib = _library()
            fn = getattr(lib, name, None) if lib is not None else None
            if fn is not None:
                fn.restype = ctypes.c_int32
                fn.argtypes = argtypes
            _fns[name] = fn if fn is not None else False
        return _fns[name]


def enqueue_fn():
    return _cl_function("clEnqueueNDRangeKernel", [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint32, ctypes.c_void_p,
                                                   ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint32, ctypes.c_void_p,
                                                   ctypes.c_void_p])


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


def program_binary(program) -> bytes:
    """The binary of ``program`` (a cl.Program built for one device), with the GIL
    released while the driver makes it; pyopencl's get_info where the call fails."""
    fn = _cl_function("clGetProgramInfo", [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_size_t, ctypes.c_void_p,
                                           ctypes.c_void_p])
    if fn:
        size = ctypes.c_size_t(0)
        err = fn(program.int_ptr, CL_PROGRAM_BINARY_SIZES, ctypes.sizeof(size), ctypes.byref(size), None)
        if err == 0 and size.value:
            buf = ctypes.create_string_buffer(size.value)
            ptrs = (ctypes.c_void_p * 1)(ctypes.cast(buf, ctypes.c_void_p))
            if fn(program.int_ptr, CL_PROGRAM_BINARIES, ctypes.sizeof(ptrs), ptrs, None) == 0:
                return buf.raw
    binaries = program.get_info(cl.program_info.BINARIES)
    return bytes(binaries[0]) if binaries and binaries[0] else b""
