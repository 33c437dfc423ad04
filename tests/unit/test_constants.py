"""Constants that the host and the kernels must agree on. Each is declared once in
mltcl/device/constants.py; kernels/common/constants.h is generated from it. These tests
check that the header is fresh, that no other kernel file defines one of those names (a
second copy), and that a device compiles the header to exactly the host's values."""
import re
from pathlib import Path

import numpy as np
import pyopencl as cl

from mltcl.accel.bvh import MAX_DEPTH
from mltcl.device import constants as C
from mltcl.device.generate import generated_headers
from mltcl.device.program import find_kernels_dir
from mltcl.integrators import chain_engine, primary_sample, pssmlt


def _define(path, name):
    text = (Path(find_kernels_dir()) / path).read_text()
    m = re.search(rf"#define\s+{name}\s+(\d+)u?\b", text)
    assert m, f"{name} not defined in {path}"
    return int(m.group(1))


def test_generated_headers_are_fresh():
    root = Path(find_kernels_dir())
    for rel, text in generated_headers().items():
        assert (root / rel).read_text(encoding="utf-8") == text, (
            f"kernels/{rel} is stale: run `python -m mltcl.device.generate`")


def test_no_kernel_file_defines_a_declared_constant_again():
    root = Path(find_kernels_dir())
    names = set(C.all_defines()) | {C.SPLAT.prefix + "EMPTY"}
    generated = {root / rel for rel in generated_headers()}
    dups = []
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".h", ".cl") or path in generated:
            continue
        for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            m = re.match(r"\s*#\s*define\s+([A-Za-z_]\w*)", line)
            if m and m.group(1) in names:
                dups.append(f"{path.relative_to(root)}:{lineno}: {m.group(1)}")
    assert not dups, "declared in mltcl/device/constants.py, defined again:\n" + "\n".join(dups)


def test_constants_on_device(device, tmp_path):
    names = sorted(C.all_defines())
    lines = ['#include "common/portable.h"', "__kernel void constants_probe(__global uint* out)", "{",
             "    if (get_global_id(0) != 0) return;"]
    lines += [f"    out[{i}] = (uint)({n});" for i, n in enumerate(names)]
    lines += [f"    out[{len(names)}] = isnan(MLT_SPLAT_EMPTY) ? 1u : 0u;", "}"]
    entry = tmp_path / "constants_probe.cl"
    entry.write_text("\n".join(lines) + "\n")
    prg = device.build([str(entry)])
    out = np.zeros(len(names) + 1, np.uint32)
    buf = device.empty(out.nbytes)
    device.launch(prg.constants_probe, 1, buf, local_size=None)
    cl.enqueue_copy(device.queue, out, buf).wait()
    want = C.all_defines()
    bad = [f"{n}: device {int(v)} != host {want[n]}" for n, v in zip(names, out) if int(v) != want[n]]
    assert not bad, "\n".join(bad)
    assert out[-1] == 1, "MLT_SPLAT_EMPTY is not NaN on the device"


def test_host_modules_read_the_declaration():
    assert (pssmlt.PSS_VERTEX_BASE, pssmlt.PSS_VERTEX_DIMS) == (5, 7)
    assert primary_sample.NCOUNT == C.MLT_COUNTERS["ncount"] == C.MLT_COUNTERS["cstride"] * C.MLT_COUNTERS["max_kinds"]
    assert C.MLT_COUNTERS["cstride"] == len(C.MLT_COUNT)
    assert max(len(C.PSS_KIND), len(C.PATH_SPACE_KIND)) <= C.MLT_COUNTERS["max_kinds"]
    # counter MLT_CSTRIDE * kind + MLT_COUNT_* reads back as the table's [kind, count]
    flat = np.zeros(primary_sample.NCOUNT, np.int64)
    flat[C.MLT_COUNTERS["cstride"] * C.PSS_KIND["large"] + C.MLT_COUNT["accepted"]] = 7
    flat[C.MLT_COUNTERS["cstride"] * C.PSS_KIND["small"] + C.MLT_COUNT["nonfinite"]] = 2
    assert primary_sample.count_table(flat)[C.PSS_KIND["large"], C.MLT_COUNT["accepted"]] == 7
    d = primary_sample.pss_counts(flat)
    assert d["accepted_large"] == 7 and d["nonfinite_proposals"] == 2 and set(d) == set(primary_sample.COUNT_NAMES)
    # the RNG purposes are the ASCII tags they are documented as
    assert chain_engine.RNG_BOOTSTRAP == 0x424F4F54 and C.RNG_PURPOSE["path"] == 0x50415448


def test_splat_record_sentinel():
    rec = np.arange(3 * C.SPLAT.floats, dtype=np.float32)
    rec[C.SPLAT.floats * 1 + C.SPLAT.offsets["x"]] = np.nan
    kept = C.SPLAT.kept(rec)
    assert kept.shape == (2, C.SPLAT.floats) and C.SPLAT.nbytes == 20


def test_bvh_depth_fits_the_traversal_stack():
    # a stack of S entries holds at most S far children, one per level below the root
    assert MAX_DEPTH <= _define("common/portable.h", "MLT_BVH_STACK")
