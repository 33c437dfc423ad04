"""Host/kernel struct layouts: the generated header is up to date and every device agrees
with the numpy dtypes on sizeof and offsetof of every field."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pyopencl as cl

from mltcl.device import layout as L
from mltcl.device.program import KERNELS_DIR


def test_types_header_is_fresh():
    path = Path(KERNELS_DIR) / "common" / "types.h"
    assert path.read_text(encoding="utf-8") == L.generate_header(), (
        "kernels/common/types.h is stale: run `python -m mltcl.device.layout`")


def _probe_entries():
    """[(struct, field or None)] in output order: sizeof first, then each field's offset."""
    out = []
    for s in L.STRUCTS:
        out.append((s, None))
        out.extend((s, f[0]) for f in s.fields)
    return out


def _probe_source() -> str:
    lines = ['#include "common/portable.h"', '#include "common/types.h"', "",
             "__kernel void layout_probe(__global uint* out)", "{", "    if (get_global_id(0) != 0) return;"]
    k = 0
    for s in L.STRUCTS:
        v = f"v_{s.name}"
        lines.append(f"    {s.name} {v};")
        lines.append(f"    out[{k}] = (uint)sizeof({s.name});")
        k += 1
        for fname, _, _ in s.fields:
            lines.append(f"    out[{k}] = (uint)((char*)&{v}.{fname} - (char*)&{v});")
            k += 1
    lines.append("}")
    return "\n".join(lines) + "\n"


def test_layout_on_device(device, tmp_path):
    entry = tmp_path / "layout_probe.cl"
    entry.write_text(_probe_source())
    prg = device.build([str(entry)])
    entries = _probe_entries()
    out = np.zeros(len(entries), np.uint32)
    buf = device.empty(out.nbytes)
    device.launch(prg.layout_probe, 1, buf, local_size=None)
    cl.enqueue_copy(device.queue, out, buf).wait()
    bad = []
    for (s, fname), got in zip(entries, out):
        want = s.dtype.itemsize if fname is None else s.dtype.fields[fname][1]
        if int(got) != want:
            bad.append(f"{s.name}.{fname or 'sizeof'}: device {int(got)} != host {want}")
    assert not bad, f"layout mismatch on {device.description}:\n" + "\n".join(bad)
