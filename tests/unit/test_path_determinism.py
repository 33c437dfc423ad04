"""The path tracer is deterministic for a given seed and device, and seeds differ."""
import os

import numpy as np

import mltcl

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _scene():
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "cbox.xml"))
    sc.camera.width = sc.camera.height = 24
    return sc


def test_same_seed_same_image(device):
    a = mltcl.render(_scene(), integrator="path", spp=4, seed=7, device=device)
    b = mltcl.render(_scene(), integrator="path", spp=4, seed=7, device=device)
    assert np.array_equal(a, b)


def test_other_seed_other_image(device):
    a = mltcl.render(_scene(), integrator="path", spp=4, seed=7, device=device)
    b = mltcl.render(_scene(), integrator="path", spp=4, seed=8, device=device)
    assert not np.array_equal(a, b)


def test_pssmlt_same_seed_same_image(device):
    kw = dict(integrator="pssmlt", spp=4, seed=3, device=device, chains=128, bootstrap=4096)
    assert np.array_equal(mltcl.render(_scene(), **kw), mltcl.render(_scene(), **kw))


def test_launch_sizes_do_not_depend_on_timing():
    # with a sample budget, the split into launches (which changes the kernels' float32 sums)
    # must not follow the measured speed, or a loaded machine renders another image
    from mltcl.integrators.base import Budget
    runs = []
    for per_unit_s in (1e-9, 1e-3, 10.0):
        b, sizes = Budget(300, None, None, "samples/s"), []
        while not b.finished():
            n = b.next_chunk(per_unit_s, target_s=0.5, cap=64) if sizes else 1
            sizes.append(n)
            b.advance(n, 0)
        runs.append(sizes)
    assert runs[0] == runs[1] == runs[2] == [1, 2, 4, 8, 16, 32, 64, 64, 64, 45]
