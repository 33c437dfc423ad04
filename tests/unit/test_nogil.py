"""Kernel launches through mltcl/device/nogil.py (ctypes clEnqueueNDRangeKernel, the GIL
released): the ctypes path is the one taken, and it honours the local size and the
events waited for."""
import numpy as np
import pyopencl as cl

from mltcl.device import nogil

SRC = "__kernel void k(__global uint* o, uint v) { o[get_global_id(0)] = v + get_local_size(0); }"


def test_launch_waits_for_its_events_and_uses_the_local_size(device):
    assert nogil.enqueue_fn(), "clEnqueueNDRangeKernel not found: launches would hold the GIL"
    ctx, q = device.ctx, device.queue
    k = cl.Kernel(cl.Program(ctx, SRC).build(), "k")
    buf = cl.Buffer(ctx, cl.mem_flags.READ_WRITE, 4 * 64)
    gate = cl.UserEvent(ctx)
    k.set_args(buf, np.uint32(7))
    ev = nogil.enqueue_nd_range_kernel(q, k, (64,), (8,), wait_for=[gate])
    assert ev.command_execution_status != cl.command_execution_status.COMPLETE
    gate.set_status(cl.command_execution_status.COMPLETE)
    ev.wait()
    out = np.empty(64, np.uint32)
    cl.enqueue_copy(q, out, buf)
    assert (out == 15).all()
