"""Kernel builds started while the scene loads (mltcl/prebuild.py): the scene outline they
are predicted from, the background build a later build of the same program waits for, and
the programs the path tracer then asks for already built."""
from __future__ import annotations

import os
import struct

import pytest

from mltcl import prebuild
from mltcl.device import program as prog
from mltcl.device import select_device
from mltcl.device.kernel_args import PATH_TRACE_PIXELS, PATH_TRACE_RECORDS, PWF_KERNELS
from mltcl.errors import DeviceError
from mltcl.integrators import wavefront as W
from mltcl.integrators.passes import PathSettings
from mltcl.integrators.path import ENTRY, path_defines
from mltcl.integrators.units import UNIT_SAMPLES
from mltcl.render_context import RenderContext
from mltcl.scene import load_scene
from mltcl.scene.load import outline

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROBE = "tests/device_probe/add.cl"


@pytest.fixture(autouse=True)
def _environment(fresh_kernel_cache, monkeypatch):
    """Each test: a fresh kernel cache (tests/conftest.py), the BVH builder chosen as by default."""
    monkeypatch.delenv("MLTCL_BVH_BUILDER", raising=False)


@pytest.fixture(scope="module")
def device():
    return select_device()


def _binary_ply(path, n_faces):
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {n_faces}\nproperty list uchar int vertex_indices\nend_header\n")
    body = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2) * n_faces
    path.write_bytes(head.encode() + body)


def test_outline_reads_integrator_triangles_and_motion(tmp_path):
    _binary_ply(tmp_path / "m.ply", 7)
    (tmp_path / "big.obj").write_bytes(b"#" * 5000)
    (tmp_path / "s.xml").write_text(
        '<scene version="3.0.0"><integrator type="bdpt"/>'
        '<shape type="ply"><string name="filename" value="m.ply"/></shape>'
        '<shape type="obj"><string name="filename" value="big.obj"/>'
        '<animation name="to_world"><transform time="0"/><transform time="1"><translate x="1"/></transform>'
        '</animation></shape></scene>')
    ol = outline(str(tmp_path / "s.xml"))
    assert (ol.integrator, ol.animated) == ("bdpt", True)
    assert ol.triangles == 7 + 5000 // 50
    assert (ol.pixels, ol.rfilter) == (768 * 576, "gaussian")      # Mitsuba's film defaults
    (tmp_path / "still.xml").write_text(
        '<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm">'
        '<integer name="width" value="$w"/><integer name="height" value="30"/><rfilter type="box"/></film>'
        '</sensor><shape type="ply"><string name="filename" value="m.ply"/></shape></scene>')
    still = outline(str(tmp_path / "still.xml"), {"w": "20"})
    assert still == type(ol)(None, 7, False, 600, "box", frozenset({("sensor", "perspective"), ("film", "hdrfilm"),
                                                                 ("rfilter", "box"), ("shape", "ply")}), ())


def test_a_build_of_a_program_in_flight_waits_for_it(device, monkeypatch):
    builds = []
    real_build = prog.build_source
    monkeypatch.setattr(prog, "build_source", lambda d, src, opts, **k: builds.append(opts) or real_build(d, src, opts, **k))
    defines = {"SCALE": 2, "MLT_PREBUILD_TEST": 1}
    thread = prog.prebuild(device, [([PROBE], defines, [])])
    prg = device.build([PROBE], defines)              # waits for it: one compile
    thread.join()
    assert len(builds) == 1 and prg is device.build([PROBE], defines)
    assert os.listdir(os.environ["MLTCL_CACHE_DIR"])  # its binary cached once it was done


def _prebuilt(monkeypatch, scene, options):
    """(builds, launches, device) of a Prebuild of a path render of scenes/<scene>.xml"""
    builds, launches = [], []
    real_build, real_launch = prog.build_source, prog.warm_launch
    monkeypatch.setattr(prog, "build_source", lambda d, src, opts, **k: builds.append(opts) or real_build(d, src, opts, **k))
    monkeypatch.setattr(prog, "warm_launch", lambda *a: launches.append(a[2:]) or real_launch(*a))
    pre = prebuild.Prebuild(None, os.path.join(ROOT, "scenes", f"{scene}.xml"), integrator="path", options=options)
    dev, = pre.devices()
    pre.thread.join()
    return builds, launches, dev


@pytest.mark.parametrize("scene,options", [("cbox", {"wavefront": "off"}), ("materials", {})])
def test_start_builds_what_the_path_megakernel_asks_for(device, monkeypatch, scene, options):
    # the megakernel: asked for, or the outline shows what the wavefront does not cover
    # (materials.xml: rough and layered BSDFs, textures)
    builds, launches, dev = _prebuilt(monkeypatch, scene, options)
    assert len(builds) == 1                           # no BVH build kernel
    ctx = RenderContext(load_scene(os.path.join(ROOT, "scenes", f"{scene}.xml")), dev)
    ctx.program(ENTRY, path_defines(False, ctx.rfilter == "box"))     # the prebuilt program: no build
    assert len(builds) == 1
    kernel = PATH_TRACE_PIXELS if ctx.rfilter == "box" else PATH_TRACE_RECORDS
    assert launches == [(kernel, min(ctx.packed.width * ctx.packed.height, UNIT_SAMPLES), "auto")]


@pytest.mark.parametrize("scene", ["cbox", "ajar", "glass-ball"])
def test_start_builds_what_the_wavefront_asks_for(device, monkeypatch, scene):
    # diffuse triangles (cbox); spheres and a conductor (ajar); a dielectric (glass-ball)
    builds, launches, dev = _prebuilt(monkeypatch, scene, {})
    ctx = RenderContext(load_scene(os.path.join(ROOT, "scenes", f"{scene}.xml")), dev)
    if W.device_reason(dev) is not None:              # a GPU: the megakernel
        assert launches[0][0] in (PATH_TRACE_PIXELS, PATH_TRACE_RECORDS)
        return
    assert len(builds) == 1
    wf = W.WavefrontPass(ctx, PathSettings(spp=1), path_defines(False, True))
    ctx.program(W.ENTRY, wf.wf_defines)               # the prebuilt program: no build
    assert len(builds) == 1
    first = min(ctx.packed.width * ctx.packed.height, UNIT_SAMPLES)
    assert launches == W.outline_launches(first, first)
    assert {k for k, *_ in launches} == set(PWF_KERNELS)


def test_a_device_error_comes_from_devices():
    pre = prebuild.Prebuild("no such device", os.path.join(ROOT, "scenes", "cbox.xml"))
    with pytest.raises(DeviceError, match="no such device"):
        pre.devices()


def test_a_prebuilt_entry_stays_locked_until_its_binary_is_written(device, monkeypatch):
    # the prebuild thread writes a binary after its warm-up launches; till then another
    # process sharing the cache waits on the entry's build lock instead of compiling it again
    import fcntl
    monkeypatch.setenv("POCL_KERNEL_CACHE", "0")      # binary entries (a stamp is written at once)
    cache = os.environ["MLTCL_CACHE_DIR"]
    seen = []
    real_build = prog.build_source

    def locked(name):
        with open(os.path.join(cache, name), "a+b") as f:
            try:
                fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return True
            fcntl.flock(f.fileno(), fcntl.LOCK_UN)
            return False

    def build(d, src, opts, **k):
        prg = real_build(d, src, opts, **k)
        names = os.listdir(cache)
        seen.append(([n for n in names if n.endswith(".bin")], [locked(n) for n in names if n.endswith(".lock")]))
        return prg

    monkeypatch.setattr(prog, "build_source", build)
    prog.prebuild(device, [([PROBE], {"SCALE": 5, "MLT_PREBUILD_TEST": 2}, [])]).join()
    assert seen == [([], [True])]                     # built, its binary not written: locked
    names = os.listdir(cache)
    assert len([n for n in names if n.endswith(".bin")]) == 1
    assert [locked(n) for n in names if n.endswith(".lock")] == [False]
