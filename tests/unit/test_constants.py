"""Constants that the host and the kernels must agree on, read from the kernel sources."""
import re
from pathlib import Path

from mltcl.accel.bvh import MAX_DEPTH
from mltcl.device.program import find_kernels_dir
from mltcl.integrators import pssmlt


def _define(path, name):
    text = (Path(find_kernels_dir()) / path).read_text()
    m = re.search(rf"#define\s+{name}\s+(\d+)u?\b", text)
    assert m, f"{name} not defined in {path}"
    return int(m.group(1))


def test_pss_layout_matches_kernel():
    assert pssmlt.PSS_VERTEX_BASE == _define("integrators/pss.h", "PSS_VERTEX_BASE")
    assert pssmlt.PSS_VERTEX_DIMS == _define("integrators/pss.h", "PSS_VERTEX_DIMS")


def test_bvh_depth_fits_the_traversal_stack():
    # a stack of S entries holds at most S far children, one per level below the root
    assert MAX_DEPTH <= _define("common/portable.h", "MLT_BVH_STACK")
