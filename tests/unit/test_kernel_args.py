"""Kernel parameters are declared once (mltcl/device/kernel_args.py) and bound by name: every
integrator kernel is written with its generated parameter macro, the device sees exactly the
declared names and types, and a launch with a missing or unknown name fails."""
import re
from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

from mltcl.device import kernel_args as K
from mltcl.device.program import assemble, build_source, find_kernels_dir, make_options
from mltcl.errors import ParameterError

TOY_PREFIX = ("#define MLT_TOY_EXPR_1D(x) ((x - 0.5f) * (x - 0.5f))\n"
              "#define MLT_TOY_EXPR(x, y, t, W, H) (x / W + y / H + t)\n")


def test_kernels_use_their_declared_parameter_list():
    root = Path(find_kernels_dir())
    declared = {k.name for k in K.KERNELS}
    seen, bad = set(), []
    for path in (sorted(root.glob("integrators/*")) + sorted(root.glob("mlt/*")) + sorted(root.glob("accel/*.cl"))
                 + sorted(root.glob("tests/*.cl"))):
        text = path.read_text(encoding="utf-8")
        kernels = [(m.group(1), m.group(2).strip())
                   for m in re.finditer(r"__kernel\s+(?:MLT_KERNEL_HINT\s+)?void\s+(\w+)\s*\(([^)]*)\)", text)]
        # a plug-in of the Metropolis engine names the engine's run kernel (kernels/mlt/engine.h)
        run = re.search(r"#define MLT_PLUGIN_RUN (\w+)\s*\n#define MLT_PLUGIN_RUN_KARGS (\w+)", text)
        if run:
            kernels.append(run.groups())
        for name, params in kernels:
            if name == "MLT_PLUGIN_RUN":
                continue
            seen.add(name)
            if name not in declared:
                bad.append(f"{path.name}: kernel {name} is not declared in mltcl/device/kernel_args.py")
            elif params != f"MLT_KARGS_{name}":
                bad.append(f"{path.name}: kernel {name}({params}) must take (MLT_KARGS_{name})")
    assert not bad, "\n".join(bad)
    assert declared <= seen, f"declared but not defined: {sorted(declared - seen)}"


def _norm_type(t: str) -> str:
    t = re.sub(r"\b(__global|global|const|restrict)\b", "", t)
    t = t.replace("unsigned int", "uint")
    return re.sub(r"\s+", "", t)


@pytest.mark.parametrize("prog", K.PROGRAMS, ids=[f"{p.entry}{dict(p.defines)}" for p in K.PROGRAMS])
def test_device_sees_the_declared_parameters(device, prog):
    source = assemble([prog.entry], prefix=TOY_PREFIX if "toy" in prog.entry else "")
    options = make_options(dict(prog.defines)) + " -cl-kernel-arg-info"
    prg = build_source(device, source, options, use_cache=False)
    slots = {"target": prog.target} if prog.target is not None else {}
    bad = []
    for sig in prog.kernels:
        knl = cl.Kernel(prg, sig.name)
        n = knl.get_info(cl.kernel_info.NUM_ARGS)
        got = [(knl.get_arg_info(i, cl.kernel_arg_info.NAME),
                _norm_type(knl.get_arg_info(i, cl.kernel_arg_info.TYPE_NAME))) for i in range(n)]
        want = list(zip(sig.c_names(slots), [_norm_type(t) for t in sig.c_types(slots)]))
        if got != want:
            bad.append(f"{sig.name}:\n  device {got}\n  host   {want}")
    assert not bad, "\n".join(bad)


def test_bind_is_by_name_and_complete():
    values = dict(bins=3, n_sub=4, out=object())
    args = K.TOY1D_QUADRATURE.bind(**values)
    assert args[0] == np.uint32(3) and args[0].dtype == np.uint32 and args[2] is values["out"]
    with pytest.raises(ParameterError, match="missing n_sub"):
        K.TOY1D_QUADRATURE.bind(bins=3, out=object())
    with pytest.raises(ParameterError, match="unknown nsub"):
        K.TOY1D_QUADRATURE.bind(bins=3, n_sub=4, nsub=4, out=object())
    with pytest.raises(ParameterError, match="must be a device buffer"):
        K.TOY1D_QUADRATURE.bind(bins=3, n_sub=4, out=5)
    with pytest.raises(ParameterError, match="bound group"):
        K.PRIMARY_SAMPLE_BOOTSTRAP.bind(target={"toy_w": 1, "toy_h": 1}, key=0, index_base=0, n=1, out_I=object(),
                                        out_tag=object(), out_film=object(), out_L=object())
    target = K.TOY_TARGET.bind(toy_w=8, toy_h=2)
    args = K.PRIMARY_SAMPLE_BOOTSTRAP.bind(target=target, key=1, index_base=0, n=1, out_I=object(), out_tag=object(),
                                           out_film=object(), out_L=object())
    assert [int(a) for a in args[:3]] == [8, 2, 1]
