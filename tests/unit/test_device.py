"""Device selection, program assembly, build errors, caching and launch."""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

from mltcl.device import program as prog
from mltcl.device import describe_devices, list_devices, select_device
from mltcl.errors import DeviceError, KernelBuildError

PROBE = "tests/device_probe"


@pytest.fixture(autouse=True)
def _environment(fresh_kernel_cache, monkeypatch):
    """Each test: a fresh kernel cache (tests/conftest.py), the default device and kernels folder."""
    monkeypatch.delenv("MLTCL_DEVICE", raising=False)
    monkeypatch.delenv("MLTCL_KERNELS_DIR", raising=False)


@pytest.fixture(scope="module")
def device():
    return select_device()


# ----------------------------------------------------------------- discovery

def test_list_devices():
    devs = list_devices()
    assert len(devs) >= 1
    assert [d.index for d in devs] == list(range(len(devs)))
    for d in devs:
        assert d.type in ("cpu", "gpu", "accelerator", "other")
        assert d.name and d.platform and d.compute_units >= 1 and d.max_alloc_mib >= 1


def test_describe_devices_marks_default():
    text = describe_devices()
    assert list_devices()[0].name in text
    assert any(line.startswith("*") for line in text.splitlines())


def test_select_by_index_substring_env(monkeypatch):
    devs = list_devices()
    d0 = select_device(0)
    assert d0.name == devs[0].name
    assert select_device("0").name == devs[0].name
    first = devs[0]
    d = select_device(first.type.upper())
    assert d.is_cpu == (first.type == "cpu") or d.is_gpu == (first.type == "gpu")
    word = first.platform.split()[0].lower()
    assert select_device(f"{word}:{first.type}").platform_name == first.platform
    monkeypatch.setenv("MLTCL_DEVICE", first.name[:5])
    assert select_device().name == first.name
    assert d0.description.startswith(first.name) and first.version in d0.description
    props = d0.queue.properties
    assert props & cl.command_queue_properties.PROFILING_ENABLE


def test_default_prefers_gpu():
    # debugging platforms (Oclgrind reports itself as a GPU) are never the default
    devs = [x for x in list_devices() if "oclgrind" not in x.platform.lower()]
    d = select_device()
    if any(x.type == "gpu" for x in devs):
        assert d.is_gpu
    elif any(x.type == "cpu" for x in devs):
        assert d.is_cpu


def test_bad_spec_lists_devices(monkeypatch):
    with pytest.raises(DeviceError, match="available devices") as ei:
        select_device("no-such-device-xyz")
    assert list_devices()[0].name in str(ei.value)
    with pytest.raises(DeviceError, match="out of range"):
        select_device(999)
    monkeypatch.setenv("MLTCL_DEVICE", "nope:nothing")
    with pytest.raises(DeviceError):
        select_device()


@pytest.mark.parametrize("behaviour", ["raise", "empty"])
def test_no_platform(monkeypatch, behaviour):
    def fake():
        if behaviour == "raise":
            raise cl.LogicError("clGetPlatformIDs failed: PLATFORM_NOT_FOUND_KHR")
        return []
    monkeypatch.setattr(cl, "get_platforms", fake)
    with pytest.raises(DeviceError, match="no OpenCL platform found") as ei:
        list_devices()
    assert "pocl-binary-distribution" in str(ei.value)
    with pytest.raises(DeviceError, match="no OpenCL platform found"):
        select_device()


def test_a_device_whose_compiler_fails_is_left_out(monkeypatch):
    # pip's PoCL 3.0 (LLVM 14) on a CPU its LLVM does not know (AMD Zen 5) targets CPU
    # 'generic', which its clang rejects: every build fails. Such a device is probed, left
    # out of the list and named in `mltcl devices`; with none left, the error says why and
    # what to install.
    from mltcl.device import context
    real = context.compiler_fault
    devs = list_devices()
    first = devs[0]

    def first_fails(plat, d):
        if d.name.strip() == first.name and plat.name.strip() == first.platform:
            return "error: unknown target CPU 'generic'"
        return real(plat, d)
    monkeypatch.setattr(context, "compiler_fault", first_fails)
    n_left = len(devs) - sum(1 for d in devs if (d.name, d.platform) == (first.name, first.platform))
    if n_left:
        left = list_devices()
        assert len(left) == n_left and [d.index for d in left] == list(range(n_left))
        assert first.name not in [d.name for d in left if d.platform == first.platform]
        assert "(left out)" in describe_devices() and "unknown target CPU" in describe_devices()
    monkeypatch.setattr(context, "compiler_fault", lambda plat, d: "error: unknown target CPU 'generic'")
    with pytest.raises(DeviceError, match="no OpenCL device can build kernels") as ei:
        select_device()
    assert "unknown target CPU 'generic'" in str(ei.value) and "pocl-opencl-icd" in str(ei.value)
    # the real probe passes the device the tests run on
    monkeypatch.setattr(context, "compiler_fault", real)
    assert list_devices() == devs


def test_the_probe_answer_is_kept_in_the_kernel_cache(fresh_kernel_cache, monkeypatch):
    # the probe's answer per PoCL device lives in the kernel cache (<key>.probe), so that a
    # process whose kernels come from the cache starts no compiler for it; MLTCL_NO_CACHE
    # probes again
    from mltcl.device import context
    devs = list_devices()
    pocl = [d for d in devs if "portable computing language" in d.platform.lower()]
    if not pocl:
        pytest.skip("no PoCL device: nothing is probed")
    context.probed.clear()
    assert list_devices() == devs
    kept = sorted(p.name for p in fresh_kernel_cache.glob("*.probe"))
    assert len(kept) >= len(pocl)

    def no_compiler(d):
        raise AssertionError("probed again")
    monkeypatch.setattr(context, "_probe", no_compiler)
    context.probed.clear()
    assert list_devices() == devs                      # answered from the cache
    monkeypatch.setenv("MLTCL_NO_CACHE", "1")
    context.probed.clear()
    with pytest.raises(AssertionError, match="probed again"):
        list_devices()
    context.probed.clear()


def test_a_probe_keeps_its_context(fresh_kernel_cache):
    # PoCL drops its compiler's state with its last context: the probe's context is kept,
    # so that the device's own context does not start the compiler again
    from mltcl.device import context
    pocl = [d for p in cl.get_platforms() if "portable computing language" in p.name.lower()
            for d in p.get_devices()]
    if not pocl:
        pytest.skip("no PoCL device: nothing is probed")
    before = len(context.probe_contexts)
    context.probed.clear()
    list_devices()
    kept = context.probe_contexts[before:]
    assert [c.devices for c in kept] == [[d] for d in pocl]
    context.probed.clear()


# ----------------------------------------------------------------- assembly

def test_kernels_dir_lookup(monkeypatch, tmp_path):
    assert (prog.KERNELS_DIR / PROBE / "add.cl").is_file()
    monkeypatch.setenv("MLTCL_KERNELS_DIR", str(tmp_path))
    assert prog.find_kernels_dir() == tmp_path.resolve()


def test_assemble_inlines_once_with_line_markers():
    src = prog.assemble([f"{PROBE}/add.cl"], prefix="struct S { int x; };")
    lines = src.splitlines()
    assert lines[0] == '#line 1 "<generated>"'
    assert lines[1] == "struct S { int x; };"
    assert f'#line 1 "{PROBE}/add.cl"' in lines
    assert f'#line 1 "{PROBE}/util.h"' in lines
    assert f'#line 1 "{PROBE}/inner.h"' in lines
    assert f'#line 2 "{PROBE}/add.cl"' in lines  # back in add.cl after the include
    assert src.count("inline float probe_add") == 1
    assert src.count("#define PROBE_ZERO") == 1
    assert "#pragma once" not in src
    assert not any(re.match(r'\s*#\s*include\s*"', ln) for ln in lines)


def test_assemble_inlines_a_template_at_every_include(tmp_path):
    (tmp_path / "tmpl.h").write_text("#pragma mltcl_each_include\nKERNEL(NAME)\n#undef NAME\n")
    (tmp_path / "once.h").write_text("int once;\n")
    (tmp_path / "entry.cl").write_text('#define NAME a\n#include "tmpl.h"\n#include "once.h"\n'
                                       '#define NAME b\n#include "tmpl.h"\n#include "once.h"\n')
    src = prog.assemble(["entry.cl"], root=tmp_path)
    assert src.count("KERNEL(NAME)") == 2 and src.count("int once;") == 1
    assert "mltcl_each_include" not in src


def test_assemble_line_numbers_are_exact():
    """Every source line maps back to (file, line) through the #line markers."""
    src = prog.assemble([f"{PROBE}/add.cl"])
    cur_file, cur_line = None, 0
    for ln in src.splitlines():
        m = re.match(r'#line (\d+) "(.*)"$', ln)
        if m:
            cur_line, cur_file = int(m.group(1)), m.group(2)
            continue
        if ln.strip():
            real = (prog.KERNELS_DIR / cur_file).read_text().splitlines()[cur_line - 1]
            assert real == ln, (cur_file, cur_line)
        cur_line += 1


def test_assemble_missing_include():
    with pytest.raises(KernelBuildError, match=rf"{PROBE}/missing.cl:2: .*does_not_exist.h"):
        prog.assemble([f"{PROBE}/missing.cl"])
    with pytest.raises(KernelBuildError, match="not found"):
        prog.assemble(["tests/device_probe/nope.cl"])


def test_make_options_sorted():
    assert prog.make_options(None) == "-cl-std=CL1.2"
    opts = prog.make_options({"B": 2, "A": True, "C": 0.5})
    assert opts == "-cl-std=CL1.2 -D A=1 -D B=2 -D C=0.5f"
    assert "fast-relaxed-math" not in opts
    with pytest.raises(KernelBuildError):
        prog.make_options({"X": "a b"})


# ----------------------------------------------------------------- build / run

def test_build_error_names_header_and_line(device):
    with pytest.raises(KernelBuildError) as ei:
        device.build([f"{PROBE}/broken.cl"], defines={"FOO": 1})
    msg = str(ei.value)
    assert f"{PROBE}/broken.h:4" in msg
    assert "-cl-std=CL1.2 -D FOO=1" in msg
    assert device.name in msg
    m = re.search(r"source:\s+(\S+\.cl)", msg)
    assert m and "broken_fn" in Path(m.group(1)).read_text()
    Path(m.group(1)).unlink()


def _run_add(device, prg, n):
    a = np.arange(n, dtype=np.float32)
    b = np.full(n, 2.0, np.float32)
    out = np.zeros(n, np.float32)
    ba, bb = device.buffer(a), device.buffer(b)
    bo = device.buffer(out, writable=True)
    prog.launch(device.queue, cl.Kernel(prg, "add"), n, ba, bb, bo, np.int32(n))
    cl.enqueue_copy(device.queue, out, bo)
    device.queue.finish()
    return a, b, out


def test_trivial_kernel_runs(device):
    prg = device.build([f"{PROBE}/add.cl"], defines={"SCALE": 3.0})
    for n in (1, 37, 1000):  # not multiples of the work-group size
        a, b, out = _run_add(device, prg, n)
        np.testing.assert_allclose(out, (a + b) * 3.0)
    assert device.build([f"{PROBE}/add.cl"], defines={"SCALE": 3.0}) is prg  # memoized
    a = np.arange(5, dtype=np.float32)
    out = np.zeros(5, np.float32)
    bo = device.buffer(out, writable=True)
    ev = device.launch(cl.Kernel(prg, "add"), 5, device.buffer(a), device.buffer(a), bo, np.int32(5),
                       local_size=None)
    ev.wait()
    cl.enqueue_copy(device.queue, out, bo).wait()
    np.testing.assert_allclose(out, a * 6.0)


def test_shared_buffer_reads_the_host_array_in_place(device):
    """buffer(share=True): on a CPU device an aligned array is the buffer's memory (a later
    host write is what a kernel reads); an unaligned one, share=False and GPUs copy."""
    from mltcl.device.layout import HOST_ALIGN, aligned_empty, aligned_zeros
    prg = device.build([f"{PROBE}/add.cl"], defines={"SCALE": 1.0})
    kernel = cl.Kernel(prg, "add")
    zero = device.buffer(np.zeros(64, np.float32))
    for make in (aligned_empty, aligned_zeros):
        a = make((8, 8), np.float32)
        assert a.shape == (8, 8) and a.ctypes.data % HOST_ALIGN == 0 and a.flags.c_contiguous
    a = aligned_zeros(64, np.float32)
    unaligned = np.zeros(65, np.float32)[1:]
    assert device.shares_host_memory(a) == (device.is_cpu and not device.is_gpu)
    assert not device.shares_host_memory(unaligned)
    for arr, share in ((a, True), (a, False), (unaligned, True)):
        arr[:] = 1.0
        buf = device.buffer(arr, share=share)
        arr[:] = 2.0                      # after the buffer was made
        out = np.zeros(64, np.float32)
        bo = device.buffer(out, writable=True)
        device.launch(kernel, 64, buf, zero, bo, np.int32(64), local_size=None).wait()
        cl.enqueue_copy(device.queue, out, bo).wait()
        in_place = share and device.shares_host_memory(arr)
        np.testing.assert_array_equal(out, np.full(64, 2.0 if in_place else 1.0, np.float32))


@pytest.fixture(params=["binary", "stamp"])
def entry_kind(request, monkeypatch, device):
    """The kind of kernel cache entry a build writes: a program binary (PoCL with its own
    kernel cache off, or another driver) or a stamp (PoCL keeping its builds)."""
    if request.param == "binary":
        monkeypatch.setenv("POCL_KERNEL_CACHE", "0")
    elif not prog.keeps_own_builds(device):
        pytest.skip("the device's driver keeps no builds of its own (not PoCL)")
    else:
        monkeypatch.delenv("POCL_KERNEL_CACHE", raising=False)
    return {"binary": prog.BINARY_SUFFIX, "stamp": prog.STAMP_SUFFIX}[request.param]


def test_binary_cache_hit_and_header_change(tmp_path, monkeypatch, entry_kind):
    root = tmp_path / "kernels"
    (root / PROBE).mkdir(parents=True)
    for f in ("add.cl", "util.h", "inner.h"):
        (root / PROBE / f).write_text((prog.KERNELS_DIR / PROBE / f).read_text())
    monkeypatch.setenv("MLTCL_KERNELS_DIR", str(root))
    cache = Path(prog.cache_dir())

    dev1 = select_device()
    p1 = dev1.build([f"{PROBE}/add.cl"], defines={"SCALE": 1})
    assert p1.mltcl_cache_hit is False
    assert len(list(cache.glob("*.bin"))) + len(list(cache.glob("*.pocl"))) == 1
    assert len(list(cache.glob("*" + entry_kind))) == 1

    dev2 = select_device()  # fresh Device: no in-memory memo
    p2 = dev2.build([f"{PROBE}/add.cl"], defines={"SCALE": 1})
    assert p2.mltcl_cache_hit is True
    assert p2.mltcl_build_info.key == p1.mltcl_build_info.key
    a, b, out = _run_add(dev2, p2, 50)
    np.testing.assert_allclose(out, a + b)

    # editing an included header changes the source, hence the key: no stale hit
    (root / PROBE / "inner.h").write_text("#pragma once\n#define PROBE_ZERO 10.0f\n")
    dev3 = select_device()
    p3 = dev3.build([f"{PROBE}/add.cl"], defines={"SCALE": 1})
    assert p3.mltcl_cache_hit is False
    assert p3.mltcl_build_info.key != p1.mltcl_build_info.key
    a, b, out = _run_add(dev3, p3, 50)
    np.testing.assert_allclose(out, a + b + 10.0)


def _probe_entry(device, scale):
    """(source, options, cache entry path) of the probe's add.cl built with SCALE = scale, as
    build_source keys it (program_key, entry_path: a binary entry with POCL_KERNEL_CACHE=0)."""
    src = prog.assemble([f"{PROBE}/add.cl"])
    opts = prog.make_options({"SCALE": scale})
    return src, opts, prog.entry_path(device, prog.program_key(device, src, opts))


def test_corrupt_cache_falls_back(device, monkeypatch):
    monkeypatch.setenv("POCL_KERNEL_CACHE", "0")      # binary entries
    src, opts, path = _probe_entry(device, 2)
    assert path.suffix == prog.BINARY_SUFFIX
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"garbage")
    p = prog.build_source(device, src, opts)
    assert p.mltcl_cache_hit is False
    assert path.read_bytes() != b"garbage"  # overwritten with a good binary
    a, b, out = _run_add(device, p, 10)
    np.testing.assert_allclose(out, (a + b) * 2)


def test_a_build_waits_for_the_entry_another_process_is_building(device, monkeypatch):
    # a build from source holds an flock on <key>.lock (a second process sharing the cache,
    # pytest-xdist's or a cluster's, waits for it); one that waited reads the binary
    # written meanwhile instead of compiling the source again
    import fcntl
    import threading
    monkeypatch.setenv("POCL_KERNEL_CACHE", "0")      # binary entries
    src, opts, path = _probe_entry(device, 3)
    built = prog.build_source(device, src, opts, use_cache=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    got = []
    with open(path.with_suffix(".lock"), "a+b") as lock:
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
        t = threading.Thread(target=lambda: got.append(prog.build_source(device, src, opts)))
        t.start()
        t.join(1.0)
        assert t.is_alive() and not got          # waiting for the lock, not compiling
        path.write_bytes(bytes(built.get_info(cl.program_info.BINARIES)[0]))
        fcntl.flock(lock.fileno(), fcntl.LOCK_UN)
    t.join(60.0)
    assert got and got[0].mltcl_cache_hit is True
    a, b, out = _run_add(device, got[0], 10)
    np.testing.assert_allclose(out, (a + b) * 3)


def test_a_pocl_entry_is_a_stamp_and_reads_no_binary(device, monkeypatch):
    # PoCL keeps its own builds: the entry is a stamp, and no program binary is read for it
    # (PoCL would compile every kernel's generic work-group function for that)
    from mltcl.device import nogil
    if "portable computing language" not in device.cl_device.platform.name.lower():
        pytest.skip("not a PoCL device")
    monkeypatch.delenv("POCL_KERNEL_CACHE", raising=False)
    read = []
    monkeypatch.setattr(nogil, "program_binary", lambda p: read.append(p) or b"")
    cache = Path(prog.cache_dir())
    p1 = select_device().build([f"{PROBE}/add.cl"], defines={"SCALE": 4})
    stamps = list(cache.glob("*" + prog.STAMP_SUFFIX))
    assert p1.mltcl_cache_hit is False and not read
    assert len(stamps) == 1 and not list(cache.glob("*" + prog.BINARY_SUFFIX))
    assert stamps[0].stem == p1.mltcl_build_info.key
    dev2 = select_device()
    p2 = dev2.build([f"{PROBE}/add.cl"], defines={"SCALE": 4})
    assert p2.mltcl_cache_hit is True and not read
    a, b, out = _run_add(dev2, p2, 20)
    np.testing.assert_allclose(out, (a + b) * 4)
    # another program's stamp says nothing about this one
    assert select_device().build([f"{PROBE}/add.cl"], defines={"SCALE": 6}).mltcl_cache_hit is False
    # with PoCL's own cache off a stamp is no entry: a miss, and a binary is written
    monkeypatch.setenv("POCL_KERNEL_CACHE", "0")
    monkeypatch.setattr(nogil, "program_binary", lambda p: bytes(p.get_info(cl.program_info.BINARIES)[0]))
    p3 = select_device().build([f"{PROBE}/add.cl"], defines={"SCALE": 4})
    assert p3.mltcl_cache_hit is False
    assert [q.stem for q in cache.glob("*" + prog.BINARY_SUFFIX)] == [p1.mltcl_build_info.key]


def test_zero_size_buffer(device):
    buf = device.buffer(np.zeros(0, np.float32))
    assert buf.size >= 16
    buf2 = device.buffer(np.zeros((0, 3), np.int32), writable=True)
    assert buf2.size >= 16


def test_opencl_builtins_define_only_where_needed(device):
    # PoCL runs Clang's inline scalar builtins: its options (and kernels) stay as they are;
    # Oclgrind cannot call the LLVM intrinsics they lower to: it gets -D MLT_OPENCL_BUILTINS
    opts = prog.make_options({"A": 1})
    plat = device.cl_device.platform.name.lower()
    if "portable computing language" in plat:
        assert not prog.needs_opencl_builtins(device)
        assert prog.device_options(opts, device) == opts
    if "oclgrind" in plat:
        assert prog.device_options(opts, device) == opts + " -D MLT_OPENCL_BUILTINS"
        assert prog.device_options(prog.device_options(opts, device), device).count("MLT_OPENCL_BUILTINS") == 1


def test_host_thread_only_device_runs_lanes_inline(device, monkeypatch):
    # a device whose host calls must come from its context's thread (Oclgrind checking
    # uninitialised values): the sample passes run in the calling thread, same image
    import threading
    import mltcl
    from mltcl.scene import load_scene
    sc = load_scene(os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "cbox.xml"))
    sc.camera.width = sc.camera.height = 8
    threaded = mltcl.render(sc, integrator="path", spp=3, seed=2, device=device)
    started = []
    real_start = threading.Thread.start
    monkeypatch.setattr(threading.Thread, "start", lambda self: (started.append(self.name), real_start(self))[1])
    monkeypatch.setattr(device, "host_thread_only", True)
    inline = mltcl.render(sc, integrator="path", spp=3, seed=2, device=device)
    assert not [n for n in started if n.startswith("mltcl-")]
    assert np.array_equal(threaded, inline)
