"""A Metropolis render (pssmlt, mmlt, mlt) stopped before its chains run keeps its work
(mltcl/phases.py): the image of its phases so far (BDPT's normalisation passes, pssmlt's
bootstrap samples), flagged stats["phase"] and interrupted, and with a checkpoint file a
checkpoint of kind "phases" from which --resume finishes the same render. The stops are
made at a phase, not at a time: phases.HOOK raises the stop when a step begins or after
one of its batches is recorded (as the signal handler of mltcl/signals.py raises a signal
that came during the batch, at the end of its critical section). With an spp budget the
schedule does not depend on timing, so the resumed render must equal the uninterrupted one
bit for bit."""
import signal

import numpy as np
import pytest

import mltcl
import mltcl.integrators.units as units
import mltcl.phases as phases
from mltcl import checkpoint as ckm
from mltcl.integrators.chain_engine import RNG_BOOTSTRAP, u32_key
from mltcl.integrators.importance import luminance
from mltcl.signals import Stopped
from scale_helpers import TINY

RES = 16
SPP = 64
SEED = 1


def _scene():
    return mltcl.load_scene(TINY, res=RES)


@pytest.fixture(scope="module")
def reference_mean():
    """BDPT's image mean at 1024 spp (relative noise of the mean ~0.3%)."""
    return float(mltcl.render(_scene(), integrator="bdpt", spp=1024, seed=11).mean())


_full = {}


def _uninterrupted(integrator):
    if integrator not in _full:
        _full[integrator] = mltcl.render(_scene(), integrator=integrator, spp=SPP, seed=SEED)
    return _full[integrator]


def _stop_in(phase, nth, stop):
    """A hook that raises ``stop`` at its nth call in ``phase`` (1: as the phase's step
    begins; 2: after its first batch, or the whole step, is recorded)."""
    seen = [0]

    def hook(ph):
        if ph.current == phase:
            seen[0] += 1
            if seen[0] == nth:
                raise stop
    return hook


# (integrator, phase, nth hook call, whether an image exists by then)
CASES = [
    ("pssmlt", "bootstrap", 1, False),       # before its first launch: nothing yet
    ("pssmlt", "bootstrap", 2, True),        # after the first of two launches: half the samples
    ("pssmlt", "start", 1, True),            # all of the bootstrap's image
    ("mmlt", "direct", 2, False),            # its direct image done, nothing of the full image
    ("mmlt", "pool", 1, False),              # the direct image kept in the checkpoint
    ("mmlt", "normalisation", 2, True),      # the first BDPT pass
    ("mmlt", "normalisation", 4, True),      # as the second half begins
    ("mmlt", "pool", 4, True),               # the rounds' pools, after the first round
    ("mmlt", "start", 1, True),
    ("mlt", "normalisation", 2, True),
    ("mlt", "side", 1, True),
    ("mlt", "bootstrap", 2, True),
    ("mlt", "start", 1, True),
]


def _check_scale(integrator, phase, nth, r, ck):
    """The stopped image's scale, exactly where it is known (a BDPT sample's mean has heavy
    tails: at 512 spp seeds 1-4 give 0.972-1.008 of the reference, too loose a check alone):
    the normalisation passes' image is BDPT's render of their seed and samples; the luminance
    of pssmlt's bootstrap image, averaged over the film, is the mean I of its samples."""
    if phase == "normalisation" and integrator in ("mlt", "mmlt") and nth == 2:
        seed = SEED if integrator == "mlt" else u32_key(SEED, RNG_BOOTSTRAP + 16) & 0x7FFFFFFF
        bdpt = mltcl.render(_scene(), integrator="bdpt", spp=int(r.stats["spp"]), seed=seed)
        assert np.allclose(r.image, bdpt, rtol=1e-4, atol=1e-6)
    if integrator == "pssmlt":
        steps = ckm.load(ck).arrays
        I = steps["phase.bootstrap.I"].astype(np.float64)
        assert len(I) == r.stats["spp"] * RES * RES
        assert luminance(r.image.astype(np.float64)).mean() == pytest.approx(I.mean(), rel=1e-4)


@pytest.mark.parametrize("integrator,phase,nth,has_image", CASES)
def test_stop_in_each_phase_keeps_its_work_and_resumes(tmp_path, monkeypatch, reference_mean, integrator, phase,
                                                        nth, has_image):
    ck = str(tmp_path / "ck.npz")
    monkeypatch.setattr(phases, "HOOK", _stop_in(phase, nth, Stopped(signal.SIGTERM)))
    if has_image:
        r = mltcl.render(_scene(), integrator=integrator, spp=SPP, seed=SEED, checkpoint=ck, return_result=True)
        assert r.interrupted and r.stop_signal == "SIGTERM"
        assert r.stats["interrupted"] is True and r.stats["phase"] == phase
        assert r.image.shape == (RES, RES, 3) and np.isfinite(r.image).all() and r.stats["spp"] > 0
        assert r.image.mean() == pytest.approx(reference_mean, rel=0.04)
        _check_scale(integrator, phase, nth, r, ck)
    else:
        with pytest.raises(Stopped) as e:
            mltcl.render(_scene(), integrator=integrator, spp=SPP, seed=SEED, checkpoint=ck, return_result=True)
        nothing = (integrator, phase, nth) == ("pssmlt", "bootstrap", 1)    # stopped before any work
        assert e.value.checkpoint == (None if nothing else ck)
        if nothing:
            return
    monkeypatch.setattr(phases, "HOOK", None)
    c = ckm.load(ck)
    assert c.header["kind"] == "phases" and c.header["phase"] == phase
    resumed = mltcl.render(_scene(), spp=SPP, resume=ck, checkpoint=ck, return_result=True)
    assert resumed.stats["phase"] == "render" and not resumed.interrupted
    assert np.array_equal(resumed.image, _uninterrupted(integrator))
    assert ckm.load(ck).header["kind"] == "chains"     # the chains' checkpoint from there on


def test_a_second_stop_before_the_chains_resumes_from_the_first(tmp_path, monkeypatch):
    # stopped after the normalisation passes' (one) pass, resumed and stopped again in the
    # bootstrap: the passes are not redone (their image is the first stop's) and the render
    # still ends the same
    ck = str(tmp_path / "ck.npz")
    monkeypatch.setattr(phases, "HOOK", _stop_in("normalisation", 2, Stopped(signal.SIGTERM)))
    first = mltcl.render(_scene(), integrator="mlt", spp=SPP, seed=SEED, checkpoint=ck, return_result=True)
    monkeypatch.setattr(phases, "HOOK", _stop_in("bootstrap", 2, Stopped(signal.SIGHUP)))
    second = mltcl.render(_scene(), spp=SPP, resume=ck, checkpoint=ck, return_result=True)
    assert second.stats["phase"] == "bootstrap" and second.stop_signal == "SIGHUP"
    assert second.stats["spp"] == first.stats["spp"]         # the passes were not redone
    monkeypatch.setattr(phases, "HOOK", None)
    final = mltcl.render(_scene(), spp=SPP, resume=ck, return_result=True)
    assert np.array_equal(final.image, _uninterrupted("mlt"))


@pytest.mark.parametrize("stop", ["SIGTERM", "SIGHUP", "SIGINT"])
def test_every_stop_keeps_the_normalisation_image(monkeypatch, reference_mean, stop):
    exc = KeyboardInterrupt() if stop == "SIGINT" else Stopped(getattr(signal, stop))
    monkeypatch.setattr(phases, "HOOK", _stop_in("normalisation", 2, exc))
    r = mltcl.render(_scene(), integrator="mmlt", spp=SPP, seed=SEED, return_result=True)
    assert r.interrupted and r.stats["phase"] == "normalisation"
    assert r.stop_signal == (None if stop == "SIGINT" else stop)
    # the first pass: NORM_SAMPLES / 2 BDPT samples over the 256 pixels
    assert r.stats["spp"] >= 256
    assert r.image.mean() == pytest.approx(reference_mean, rel=0.04)


def test_mlt_stopped_in_its_side_pass_keeps_the_normalisation_image(monkeypatch, reference_mean):
    # mlt's path-traced part (a side pass of units.run_units) runs after the normalisation
    # passes: a stop in its first unit ends the render with the passes' image
    real_add = units.RunState.add

    def add(self, pass_, unit, raw):
        if pass_.name == "path":
            raise Stopped(signal.SIGTERM)
        return real_add(self, pass_, unit, raw)
    monkeypatch.setattr(units.RunState, "add", add)
    r = mltcl.render(_scene(), integrator="mlt", spp=SPP, seed=SEED, return_result=True)
    assert r.interrupted and r.stop_signal == "SIGTERM" and r.stats["phase"] == "side"
    assert r.image.mean() == pytest.approx(reference_mean, rel=0.04)


def test_a_finished_render_says_render():
    r = mltcl.render(_scene(), integrator="path", spp=2, seed=1, return_result=True)
    assert r.stats["phase"] == "render" and r.stats["interrupted"] is False
