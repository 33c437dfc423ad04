"""The wavefront probe (kernels/tests/wavefront_probe.cl, driven by bench/bench_wavefront.py)
computes what the megakernel computes: one sample of every pixel rendered vertex by vertex
over path queues (camera rays, closest hit, shade, shadow rays' any hit, connect, host
compaction) gives each sample's radiance bit for bit equal to path_trace_records' for the
same seed, on cbox (diffuse, triangle light), ajar (a conductor, a sphere, 2450 triangles;
max_depth 12 with roulette from depth 5) and cbox-spheres (dielectric and conductor
spheres). The shade's variants the bench times (array-of-structures state, 16 paths per
work-item one after the other, the diffuse-only specialisation on cbox, and the same in
scalars, which PoCL vectorises) give the same radiance too, so their timings compare the
same work.
"""
from __future__ import annotations

import os
import sys

import numpy as np
import pytest

from mltcl.compile import compile_scene
from mltcl.scene import load_scene

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "bench"))
import bench_wavefront as bw  # noqa: E402

SEED = 11


def _scene(device, name):
    sc = load_scene(os.path.join(REPO, "scenes", f"{name}.xml"))
    ps = compile_scene(sc, device=device)
    return ps, ps.upload(device), int(sc.defaults.options.get("max_depth", 8))


def _check(device, name, opts):
    ps, sa, max_depth = _scene(device, name)
    n = int(ps.camera[0]["width"]) * int(ps.camera[0]["height"])
    L, queues = bw.wavefront(bw.Probe(device, ps, sa, opts), n, SEED, max_depth, keep=True)
    ref, _ = bw.megakernel(device, ps, sa, SEED, 1, max_depth)
    assert ref.shape == L.shape == (n, 3)
    assert (ref.sum(1) > 0).sum() > 300           # the comparison is not of zeros (ajar: 736 lit samples)
    assert len(queues) >= 3                       # paths reached a third vertex
    bad = np.flatnonzero((L != ref).any(1))
    assert bad.size == 0, f"{name} {opts}: {bad.size} of {n} samples differ, first {bad[:5]}: {L[bad[:3]]} vs {ref[bad[:3]]}"


@pytest.mark.parametrize("name", ["cbox", "ajar", "cbox-spheres"])
def test_wavefront_equals_megakernel(device, name):
    _check(device, name, {})


@pytest.mark.parametrize("opts", [{"WF_AOS": 1}, {"WF_ITEMS": 16}, {"WF_DIFFUSE": 1}, {"WF_DIFFUSE": 1, "WF_SCALAR": 1},
                                  {"WF_DIFFUSE": 1, "WF_SCALAR": 1, "WF_AOS": 1}],
                         ids=["aos", "items16", "diffuse", "scalar", "scalar_aos"])
def test_shade_variants_equal_megakernel(device, opts):
    _check(device, "cbox", opts)

