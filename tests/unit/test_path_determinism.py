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
