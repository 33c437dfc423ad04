"""The kernel sources are plain OpenCL C 1.2 for any compiler, not just PoCL's: a strict
clang syntax check of every entry point and -D variant (no warnings allowed). Skipped,
with the reason, where no clang is installed (.ci/run installs Debian's clang-14)."""
import shutil
import subprocess

import pytest

from mltcl.device.kernel_args import WF_LAYOUT_DEFINES
from mltcl.device.layout import BVH_WIDTHS
from mltcl.device.program import assemble

CLANG = shutil.which("clang-14") or shutil.which("clang")
WF = dict(WF_LAYOUT_DEFINES)
TOY = ("#define MLT_TOY_EXPR_1D(x) ((x - 0.5f) * (x - 0.5f))\n"
       "#define MLT_TOY_EXPR(x, y, t, W, H) (x / W + y / H + t)\n")
VARIANTS = [("integrators/path.cl", {}, ""), ("integrators/mlt_side.cl", {}, ""), ("integrators/pssmlt.cl", {}, ""),
            ("integrators/toy.cl", {"MLT_TOY_1D": 1}, TOY), ("integrators/toy.cl", {"MLT_TOY_IMAGE": 1}, TOY),
            ("integrators/bdpt.cl", {"MLT_BDPT_MAX_DEPTH": 3}, ""), ("integrators/mlt_side.cl", {"MLT_BDPT_MAX_DEPTH": 3}, ""),
            # mlt's split_direct, and with manifold_nee (mlt.py Split.side_defines / Split.defines)
            ("integrators/mlt_side.cl", {"MLT_SPLIT_DIRECT": 1}, ""),
            ("integrators/mlt_side.cl", {"MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1, "MLT_PATH_MANIFOLD_NEE": 1}, ""),
            ("integrators/mlt_side.cl", {"MLT_BDPT_MAX_DEPTH": 3, "MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1}, ""),
            # and with split_solved
            ("integrators/mlt_side.cl", {"MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1, "MLT_SPLIT_DIRECT_SOLVED": 1,
                                         "MLT_PATH_MANIFOLD_NEE": 1}, ""),
            ("integrators/mlt_side.cl", {"MLT_BDPT_MAX_DEPTH": 3, "MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1,
                                         "MLT_SPLIT_DIRECT_SOLVED": 1}, ""),
            ("integrators/bdpt.cl", {"MLT_BDPT_MAX_DEPTH": 8, "MLT_BDPT_ONLY_S": 1}, ""),
            ("integrators/bdpt.cl", {"MLT_BDPT_MAX_DEPTH": 8, "MLT_BDPT_ONLY_T": 1}, ""),
            # mlt's chains (mlt.py ENTRY with Split.defines): no split, split_direct, manifold_nee, split_solved
            ("integrators/path_space.cl", {}, ""), ("integrators/path_space.cl", {"MLT_BDPT_MAX_DEPTH": 3}, ""),
            ("integrators/path_space.cl", {"MLT_SPLIT_DIRECT": 1}, ""),
            ("integrators/path_space.cl", {"MLT_BDPT_MAX_DEPTH": 3, "MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1}, ""),
            ("integrators/path_space.cl", {"MLT_SPLIT_DIRECT": 1, "MLT_SPLIT_DIRECT_MNEE": 1,
                                           "MLT_SPLIT_DIRECT_SOLVED": 1}, ""),
            ("tests/bvh_test.cl", {}, ""), ("tests/bsdf_test.cl", {}, ""), ("tests/sampling_test.cl", {}, ""),
            ("integrators/bdpt.cl", {"MLT_BDPT_MAX_DEPTH": 8, "MLT_BDPT_MANIFOLD_NEE": 1}, ""),
            ("tests/bdpt_mis_test.cl", {"MLT_BDPT_MAX_DEPTH": 4}, ""),
            ("tests/bdpt_mis_test.cl", {"MLT_BDPT_MAX_DEPTH": 6, "MLT_BDPT_MANIFOLD_NEE": 1}, ""),
            ("accel/bvh_build.cl", {}, ""), ("accel/bvh_build.cl", {"MLT_BUILD_BINS": 8}, ""),
            # mmlt's chains and the AOV pass
            ("integrators/mmlt.cl", {}, ""), ("integrators/mmlt.cl", {"MLT_BDPT_MAX_DEPTH": 3}, ""),
            ("integrators/aov.cl", {}, "")]
# the wavefront path tracer (wavefront.py WavefrontPass.wf_defines), which runs the 8-wide
# BVH of scenes without motion: diffuse triangles, and with spheres and conductors
WF_SHADES = [{"WF_CDF_STEPS": 1, "WF_SPHERES": 0, "WF_CONDUCTOR": 0, "WF_DIELECTRIC": 0},
             {"WF_CDF_STEPS": 3, "WF_SPHERES": 1, "WF_CONDUCTOR": 1, "WF_DIELECTRIC": 0},
             {"WF_CDF_STEPS": 2, "WF_SPHERES": 1, "WF_CONDUCTOR": 0, "WF_DIELECTRIC": 1},
             {"WF_CDF_STEPS": 2, "WF_SPHERES": 0, "WF_CONDUCTOR": 1, "WF_DIELECTRIC": 1}]


@pytest.mark.skipif(CLANG is None, reason="no clang on PATH (apt install clang-14)")
@pytest.mark.parametrize("width", BVH_WIDTHS)
@pytest.mark.parametrize("motion", [0, 1])
@pytest.mark.parametrize("entry,defines,prefix", VARIANTS, ids=[f"{v[0]}{list(v[1])}" for v in VARIANTS])
def test_kernel_source_is_strict_opencl_1_2(tmp_path, entry, defines, prefix, motion, width):
    _strict(tmp_path, entry, defines, prefix, motion, width)


@pytest.mark.skipif(CLANG is None, reason="no clang on PATH (apt install clang-14)")
@pytest.mark.parametrize("shade", WF_SHADES, ids=lambda d: "-".join(f"{k}={v}" for k, v in d.items()))
def test_wavefront_source_is_strict_opencl_1_2(tmp_path, shade):
    _strict(tmp_path, "integrators/path_wavefront.cl", {**WF, **shade}, "", 0, 8)


def _strict(tmp_path, entry, defines, prefix, motion, width):
    src = tmp_path / "k.cl"
    src.write_text(assemble([entry], prefix=prefix))
    args = [CLANG, "-x", "cl", "-cl-std=CL1.2", "-fsyntax-only", "-Wall", "-Wextra", "-Wno-unused-parameter",
            "-Xclang", "-finclude-default-header", f"-DMLT_HAS_MOTION={motion}", f"-DMLT_BVH_WIDTH={width}"]
    args += [f"-D{k}={v}" for k, v in defines.items()] + [str(src)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr[:4000]
