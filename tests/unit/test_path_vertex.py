"""Path vertices in global memory (kernels/integrators/path_vertex.h, layout
mltcl/device/layout.py PATH_VERTEX): the vertex-major store is the declared struct, and a
vertex stored word-major and loaded back is bit-identical."""
import numpy as np
import pyopencl as cl

from mltcl.device import layout as L
from mltcl.device.kernel_args import PATH_VERTEX_TEST_ROUNDTRIP


def test_store_load_both_orders(device):
    n = 1000
    rng = np.random.default_rng(11)
    x = rng.normal(size=(n, 24)).astype(np.float32)
    x[:, 15:17] = np.abs(x[:, 15:17])
    x[:, 19] = rng.integers(0, 3, n)
    x[:, 20:22] = rng.integers(0, 1000, (n, 2))
    x[:, 21][::7] = float(np.float32(4294967040.0))     # a large light index survives the float round trip
    x[:, 22] = rng.integers(0, 3, n)                    # 0: none, 1: delta, 2: delta + on_surface
    x[:, 23] = rng.integers(0, 2, n)
    words = L.PATH_VERTEX.size // 4
    prg = device.build(["tests/path_vertex_test.cl"], {"MLT_BDPT_MAX_DEPTH": 4})
    knl = cl.Kernel(prg, PATH_VERTEX_TEST_ROUNDTRIP.name)
    bufs = {k: device.empty(4 * words * n) for k in ("aos", "soa", "back")}
    device.launch(knl, n, *PATH_VERTEX_TEST_ROUNDTRIP.bind(**{"in": device.buffer(x)}, n=n, **bufs))
    host = {}
    for k, b in bufs.items():
        host[k] = np.empty(words * n, np.uint32)
        cl.enqueue_copy(device.queue, host[k], b)
    device.queue.finish()
    rec = host["aos"].view(L.PATH_VERTEX.dtype)
    np.testing.assert_array_equal(rec["p"], x[:, 0:3])
    np.testing.assert_array_equal(rec["beta"], x[:, 12:15])
    np.testing.assert_array_equal(rec["pdf_rev"], x[:, 16])
    np.testing.assert_array_equal(rec["uv"], x[:, 17:19])
    np.testing.assert_array_equal(rec["type"], x[:, 19].astype(np.uint32))
    np.testing.assert_array_equal(rec["light"], x[:, 21].astype(np.uint32))
    flags = (x[:, 22] > 0.5) * 1 + (x[:, 23] > 0.5) * 2 + (x[:, 22] > 1.5) * 4
    np.testing.assert_array_equal(rec["flags"], flags.astype(np.uint32))
    # word-major: word j of vertex s at j * n + s
    np.testing.assert_array_equal(host["soa"].reshape(words, n).T, host["aos"].reshape(n, words))
    np.testing.assert_array_equal(host["back"], host["aos"])
