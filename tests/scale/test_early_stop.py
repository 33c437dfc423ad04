"""A Metropolis render (mmlt, mlt) stopped before its chains start keeps the image of its
normalisation passes (mltcl/integrators/normalisation.py PassImage, mltcl/render.py): BDPT's image
of the samples done, flagged stats["phase"] = "normalisation" and interrupted. The stops
are made at a phase, not at a time: normalisation.PASS_HOOK raises the stop after a pass is merged
(as the signal handler of mltcl/signals.py raises it), or a side pass (mlt's direct image,
run after the normalisation passes) stops in its first unit."""
import os
import signal

import numpy as np
import pytest

import mltcl
import mltcl.integrators.normalisation as normalisation
import mltcl.integrators.units as units
from mltcl.signals import Stopped
from scale_helpers import TINY

RES = 16


def _scene():
    return mltcl.load_scene(TINY, res=RES)


@pytest.fixture(scope="module")
def reference_mean():
    """BDPT's image mean at 1024 spp (relative noise of the mean ~0.3%)."""
    return float(mltcl.render(_scene(), integrator="bdpt", spp=1024, seed=11).mean())


def _stop_after_first_pass(stop):
    def hook(acc):
        if acc.spp > 0:
            raise stop
    return hook


@pytest.mark.parametrize("integrator", ["mmlt", "mlt"])
@pytest.mark.parametrize("stop", ["SIGTERM", "SIGHUP", "SIGINT"])
def test_stop_in_normalisation_keeps_its_image(monkeypatch, reference_mean, integrator, stop):
    exc = KeyboardInterrupt() if stop == "SIGINT" else Stopped(getattr(signal, stop))
    monkeypatch.setattr(normalisation, "PASS_HOOK", _stop_after_first_pass(exc))
    r = mltcl.render(_scene(), integrator=integrator, spp=64, seed=1, return_result=True)
    assert r.interrupted and r.stats["interrupted"] is True and r.stats["phase"] == "normalisation"
    assert r.stop_signal == (None if stop == "SIGINT" else stop)
    assert r.image.shape == (RES, RES, 3) and np.isfinite(r.image).all()
    # the first pass: NORM_SAMPLES (mmlt: half of them) BDPT samples over the 256 pixels
    assert r.stats["spp"] >= 256
    assert r.image.mean() == pytest.approx(reference_mean, rel=0.04)


def test_mlt_stopped_in_its_direct_pass_keeps_the_normalisation_image(monkeypatch, reference_mean):
    # mlt's path-traced part (a side pass of units.run_units) runs after the normalisation
    # passes: a stop in its first unit ends the render with the passes' image
    real_add = units._State.add

    def add(self, pass_, unit, raw):
        if pass_.name == "path":
            raise Stopped(signal.SIGTERM)
        return real_add(self, pass_, unit, raw)
    monkeypatch.setattr(units._State, "add", add)
    r = mltcl.render(_scene(), integrator="mlt", spp=64, seed=1, return_result=True)
    assert r.interrupted and r.stop_signal == "SIGTERM" and r.stats["phase"] == "normalisation"
    assert r.image.mean() == pytest.approx(reference_mean, rel=0.04)


def test_stop_before_any_pass_still_stops(monkeypatch):
    # nothing rendered yet (mmlt's direct image comes first): the stop goes on up, and the
    # CLI says nothing was written (tests/scale/test_signals.py)
    def add(self, pass_, unit, raw):
        raise Stopped(signal.SIGTERM)
    monkeypatch.setattr(units._State, "add", add)
    with pytest.raises(Stopped):
        mltcl.render(_scene(), integrator="mmlt", spp=64, seed=1, return_result=True)


def test_a_finished_render_says_render():
    r = mltcl.render(_scene(), integrator="path", spp=2, seed=1, return_result=True)
    assert r.stats["phase"] == "render" and r.stats["interrupted"] is False
