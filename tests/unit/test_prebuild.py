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
from mltcl.integrators.path import ENTRY, path_defines
from mltcl.render_context import RenderContext
from mltcl.scene import load_scene
from mltcl.scene.load import outline

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROBE = "tests/device_probe/add.cl"


@pytest.fixture(autouse=True)
def _fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MLTCL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("MLTCL_NO_CACHE", raising=False)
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
    (tmp_path / "still.xml").write_text('<scene version="3.0.0"><shape type="ply">'
                                        '<string name="filename" value="m.ply"/></shape></scene>')
    assert outline(str(tmp_path / "still.xml")) == type(ol)(None, 7, False)


def test_a_build_of_a_program_in_flight_waits_for_it(device):
    defines = {"SCALE": 2, "MLT_PREBUILD_TEST": 1}
    thread = prog.prebuild(device, [([PROBE], defines)])
    prg = prog.build(device, [PROBE], defines)        # waits, then loads the binary it wrote
    thread.join()
    assert prg.mltcl_cache_hit
    fresh = prog.build(device, [PROBE], {"SCALE": 2, "MLT_PREBUILD_TEST": 2})
    assert not fresh.mltcl_cache_hit


def test_start_builds_what_the_path_tracer_asks_for(device, monkeypatch):
    builds = []
    real = prog.build_source
    monkeypatch.setattr(prog, "build_source", lambda d, src, opts, **k: builds.append(opts) or real(d, src, opts, **k))
    path = os.path.join(ROOT, "scenes", "cbox.xml")
    threads = prebuild.start([device], path, integrator="path", options={})
    assert len(threads) == 1
    threads[0].join()
    assert len(builds) == 1                           # cbox: no BVH build kernel
    ctx = RenderContext(load_scene(path), device)
    ctx.program(ENTRY, path_defines(False))           # the prebuilt program: no build
    assert len(builds) == 1
