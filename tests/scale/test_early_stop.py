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
from types import SimpleNamespace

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


def _stop_in(step, nth, stop):
    """A hook that raises ``stop`` at its nth call in ``step`` (1: as the step begins; 2:
    after its first batch, or the whole step, is recorded)."""
    seen = [0]

    def hook(ph):
        if ph.step == step:
            seen[0] += 1
            if seen[0] == nth:
                raise stop
    return hook


# (integrator, step, nth hook call, the statistic "phase", whether an image exists by then)
CASES = [
    ("pssmlt", "bootstrap", 1, "bootstrap", False),     # before its first launch: nothing yet
    ("pssmlt", "bootstrap", 2, "bootstrap", True),      # after the first of two launches: half the samples
    ("pssmlt", "start", 1, "start", True),              # all of the bootstrap's image
    ("mmlt", "direct", 2, "direct", False),             # its direct image done, nothing of the full image
    ("mmlt", "pool", 1, "pool", False),                 # the direct image kept in the checkpoint
    ("mmlt", "pool", 2, "pool", True),                  # the first pool's first launch, with the direct image
    ("mmlt", "pool", 4, "pool", True),                  # its third launch: the one-round pool grows past n_boot
    ("mmlt", "normalisation_1", 2, "normalisation", True),   # the pool's and the first BDPT pass's images
    ("mmlt", "normalisation_2", 1, "normalisation", True),
    ("mmlt", "rounds", 2, "pool", True),                # the rounds' starts, after the first round
    ("mmlt", "start", 1, "start", True),
    ("mlt", "normalisation", 2, "normalisation", True),
    ("mlt", "side", 1, "side", True),
    ("mlt", "bootstrap", 2, "bootstrap", True),
    ("mlt", "start", 1, "start", True),
]


def _parts(ck):
    """The stopped image's parts, rebuilt from the checkpoint: name -> (image, spp)."""
    img = phases.PhaseImage(SimpleNamespace(packed=SimpleNamespace(width=RES, height=RES), rfilter="box",
                                            rfilter_radius=None, rfilter_stddev=0.5))
    img.load_state(ckm.load(ck).arrays)
    return {name: (img._part_image(p), p[2]) for name, p in img.parts.items()}


def _check_parts(integrator, step, r, ck, reference_mean):
    """The stopped image is its parts weighted by their spp, and each part's scale is right
    where it is known exactly (a mean of BDPT samples has heavy tails: at 512 spp seeds 1-4
    give 0.972-1.008 of the reference, too loose a check alone): the normalisation passes'
    part is BDPT's render of their seed and samples (mlt: the render's seed; mmlt's first
    half: its own); the luminance of pssmlt's bootstrap part, averaged over the film, is the
    mean I of its samples; that of mmlt's pool part, the pool's b (the sum over the lengths
    of the mean g of their points) plus its direct image's. The mean is within 4% of the
    reference; an image with mmlt's pool part within 15%: its direct image (length 1, BDPT's
    (0, 2) strategy at 16 spp) is noisy on a 16 x 16 film (0.057 against 0.076 path-traced
    at 256 spp), and so is mmlt's own finished image (0.123 against BDPT's 0.141)."""
    arrays = ckm.load(ck).arrays
    parts = _parts(ck)
    total = sum(spp for _, spp in parts.values())
    assert np.allclose(r.image, sum(img * (spp / total) for img, spp in parts.values()), rtol=1e-5, atol=1e-7)
    if "bdpt" in parts and (integrator == "mlt" or step == "normalisation_1"):
        seed = SEED if integrator == "mlt" else u32_key(SEED, RNG_BOOTSTRAP + 16) & 0x7FFFFFFF
        img, spp = parts["bdpt"]
        assert np.allclose(img, mltcl.render(_scene(), integrator="bdpt", spp=int(spp), seed=seed),
                           rtol=1e-4, atol=1e-6)
    if "bootstrap" in parts:
        I = arrays["phase.bootstrap.I"].astype(np.float64)
        assert luminance(parts["bootstrap"][0]).mean() == pytest.approx(I.mean(), rel=1e-4)
    if "pool" in parts:
        g = arrays["phase.pool.g"].astype(np.float64)
        depths = 2 + np.arange(len(g)) % 3          # tiny.xml: max_depth 4, lengths 2 .. 4
        b = sum(g[depths == k].mean() for k in (2, 3, 4))
        direct = luminance(arrays["phase.direct.image"].astype(np.float64)).mean()
        assert luminance(parts["pool"][0]).mean() == pytest.approx(b + direct, rel=1e-4)
    assert r.image.mean() == pytest.approx(reference_mean, rel=0.15 if "pool" in parts else 0.04)


@pytest.mark.parametrize("integrator,step,nth,phase,has_image", CASES)
def test_stop_in_each_phase_keeps_its_work_and_resumes(tmp_path, monkeypatch, reference_mean, integrator, step,
                                                        nth, phase, has_image):
    ck = str(tmp_path / "ck.npz")
    monkeypatch.setattr(phases, "HOOK", _stop_in(step, nth, Stopped(signal.SIGTERM)))
    if has_image:
        r = mltcl.render(_scene(), integrator=integrator, spp=SPP, seed=SEED, checkpoint=ck, return_result=True)
        assert r.interrupted and r.stop_signal == "SIGTERM"
        assert r.stats["interrupted"] is True and r.stats["phase"] == phase
        assert r.image.shape == (RES, RES, 3) and np.isfinite(r.image).all() and r.stats["spp"] > 0
        _check_parts(integrator, step, r, ck, reference_mean)
    else:
        with pytest.raises(Stopped) as e:
            mltcl.render(_scene(), integrator=integrator, spp=SPP, seed=SEED, checkpoint=ck, return_result=True)
        nothing = (integrator, step, nth) == ("pssmlt", "bootstrap", 1)    # stopped before any work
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
    r = mltcl.render(_scene(), integrator="mlt", spp=SPP, seed=SEED, return_result=True)
    assert r.interrupted and r.stats["phase"] == "normalisation"
    assert r.stop_signal == (None if stop == "SIGINT" else stop)
    # the first pass: NORM_SAMPLES BDPT samples over the 256 pixels
    assert r.stats["spp"] == 512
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


def test_a_checkpoint_keeps_the_whole_time_budget(tmp_path, monkeypatch):
    # the budget a checkpoint records is the render's whole one (every run's seconds plus
    # this run's time), so that a render stopped and resumed twice still ends at it
    ck = str(tmp_path / "ck.npz")
    monkeypatch.setattr(phases, "HOOK", _stop_in("normalisation", 2, Stopped(signal.SIGTERM)))
    mltcl.render(_scene(), integrator="mlt", time=30.0, seed=SEED, checkpoint=ck, chains=256, bootstrap=4096,
                 return_result=True)
    first = ckm.load(ck).header
    assert first["kind"] == "phases" and first["budget"] == {"spp": None, "time": 30.0}
    assert 0 < first["seconds"] < 30.0
    monkeypatch.setattr(phases, "HOOK", _stop_in("start", 1, Stopped(signal.SIGTERM)))
    mltcl.render(_scene(), resume=ck, checkpoint=ck, return_result=True)
    second = ckm.load(ck).header
    assert second["budget"] == {"spp": None, "time": pytest.approx(30.0)} and second["seconds"] > first["seconds"]


@pytest.mark.parametrize("integrator", ["pssmlt", "mlt"])
def test_chains_without_a_mutation_give_the_phases_image(monkeypatch, reference_mean, integrator):
    # a time budget spent before the chains (their run loop does nothing here) gives the
    # phases' image, not the chains' black one
    import importlib
    monkeypatch.setattr(importlib.import_module(f"mltcl.integrators.{integrator}"), "run_chains",
                        lambda *a, **k: None)
    r = mltcl.render(_scene(), integrator=integrator, spp=SPP, seed=SEED, return_result=True)
    assert r.stats["mutations"] == 0 and not r.interrupted
    assert r.stats["phase"] == "start" and r.stats["spp"] == 512
    assert r.image.mean() == pytest.approx(reference_mean, rel=0.04)


def test_mlt_with_a_camera_pool_resumes_its_bootstrap_bit_for_bit(tmp_path, monkeypatch):
    # boot_camera: the bootstrap's phase record keeps each sample's stream index (the camera
    # pool's carry PATH_SPACE_BOOT_CAMERA), so a render stopped after the first of its two
    # bootstrap batches resumes to the uninterrupted image exactly (without the indices the
    # resumed starts would be other samples' paths)
    kw = dict(integrator="mlt", spp=SPP, seed=SEED, boot_camera=0.5, bootstrap=1 << 19)
    full = mltcl.render(_scene(), **kw)
    ck = str(tmp_path / "ck.npz")
    monkeypatch.setattr(phases, "HOOK", _stop_in("bootstrap", 2, Stopped(signal.SIGTERM)))
    r = mltcl.render(_scene(), checkpoint=ck, return_result=True, **kw)
    assert r.interrupted and r.stats["phase"] == "bootstrap"
    monkeypatch.setattr(phases, "HOOK", None)
    resumed = mltcl.render(_scene(), spp=SPP, resume=ck, checkpoint=ck, return_result=True)
    assert resumed.stats["phase"] == "render" and resumed.stats["boot_camera"] == 0.5
    assert np.array_equal(resumed.image, full)
