"""Checkpoint and resume: a path render killed with SIGKILL and resumed equals the
uninterrupted render bit for bit; bdpt extends a finished render to more samples exactly;
a checkpoint of another scene or settings, or a corrupted or truncated one, is a clear
error."""
import os
import signal

import numpy as np
import pytest

import mltcl
from mltcl.checkpoint import CheckpointError, load
from mltcl.cli import main
from mltcl.imageio import read_image
from scale_helpers import TINY, constant_scene, start, wait_for


def _samples_in(path):
    try:
        return load(str(path)).header["n_samples"]
    except (CheckpointError, KeyError):
        return 0


def test_path_killed_and_resumed_equals_uninterrupted(tmp_path, device):
    ck, part, out = tmp_path / "r.ckpt", tmp_path / "part.exr", tmp_path / "resumed.exr"
    spp = 2500
    p = start("render", TINY, "-D", "res=32", "--spp", spp, "--seed", 9, "--device", device.info.index,
              "--checkpoint", ck, "--checkpoint-every", "0.1", "-q", "-o", part)
    assert wait_for(lambda: _samples_in(ck) > 0, proc=p), p.communicate()
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    done = _samples_in(ck)
    assert 0 < done < spp, "the render finished before it was killed: make it longer"
    assert not part.exists()
    code = main(["render", "--resume", str(ck), "--device", str(device.info.index), "-q", "-o", str(out), "--stats"])
    assert code == 0
    ref = mltcl.render(TINY_SCENE(), integrator="path", spp=spp, seed=9, device=device)
    img = read_image(str(out))
    assert np.array_equal(img, ref)
    st = load(str(ck)).header
    assert st["n_samples"] == spp and not os.path.exists(str(ck) + ".tmp")


def TINY_SCENE():
    return mltcl.load_scene(TINY, res=32)


def test_bdpt_extends_a_finished_render_exactly(tmp_path, device):
    ck = tmp_path / "b.ckpt"
    sc = mltcl.load_scene(TINY, res=16)
    # 63 spp = units of 1 + 2 + ... + 32 spp: the schedule is not cut, so more units follow
    # exactly as in a render of 200 spp from the start
    first = mltcl.render(sc, integrator="bdpt", spp=63, seed=2, device=device, checkpoint=ck, return_result=True)
    assert first.stats["checkpoint"] == str(ck)
    more = mltcl.render(None, spp=200, device=device, resume=ck, return_result=True)
    ref = mltcl.render(sc, integrator="bdpt", spp=200, seed=2, device=device)
    assert more.stats["spp"] == 200 and more.stats["resumed_from_spp"] == 63
    assert np.array_equal(more.image, ref)


def test_mismatched_resume_is_an_error(tmp_path, device, capsys):
    ck = tmp_path / "m.ckpt"
    mltcl.render(mltcl.load_scene(TINY, res=16), integrator="path", spp=4, seed=1, device=device, checkpoint=ck)
    with pytest.raises(CheckpointError, match="seed = 1"):
        mltcl.render(mltcl.load_scene(TINY, res=16), spp=8, seed=2, device=device, resume=ck)
    with pytest.raises(CheckpointError, match="another scene"):
        mltcl.render(mltcl.load_scene(TINY, res=20), spp=8, device=device, resume=ck)
    with pytest.raises(CheckpointError, match="is a path render, not bdpt"):
        mltcl.render(None, integrator="bdpt", spp=8, device=device, resume=ck)
    code = main(["render", TINY, "-D", "res=20", "--resume", str(ck), "-q", "-o", str(tmp_path / "x.exr")])
    err = capsys.readouterr().err
    assert code == 1 and "another scene" in err and "Traceback" not in err


def test_corrupted_or_truncated_checkpoint_is_an_error(tmp_path, device, capsys):
    ck = tmp_path / "c.ckpt"
    mltcl.render(mltcl.load_scene(TINY, res=16), integrator="path", spp=4, device=device, checkpoint=ck)
    data = ck.read_bytes()
    bad = tmp_path / "bad.ckpt"
    for blob in (data[: len(data) // 2], data[:-30], data[:200] + bytes(64) + data[264:], b"not a zip"):
        bad.write_bytes(blob)
        with pytest.raises(CheckpointError, match="corrupted or truncated|not an mltcl checkpoint"):
            mltcl.render(None, device=device, resume=bad)
        code = main(["render", "--resume", str(bad), "-q", "-o", str(tmp_path / "x.exr")])
        err = capsys.readouterr().err
        assert code == 1 and str(bad) in err and "Traceback" not in err
    with open(bad, "wb") as fh:          # a numpy archive, but not a checkpoint
        np.savez(fh, other=np.zeros(3))
    with pytest.raises(CheckpointError, match="not an mltcl checkpoint"):
        load(str(bad))
    with pytest.raises(CheckpointError, match="does not exist"):
        load(str(tmp_path / "missing.ckpt"))


def test_time_budget_resume_adds_time(tmp_path, device):
    ck = tmp_path / "t.ckpt"
    a = mltcl.render(mltcl.load_scene(TINY, res=16), integrator="path", time=0.3, device=device, checkpoint=ck,
                     return_result=True)
    b = mltcl.render(None, time=0.3, device=device, resume=ck, return_result=True)
    assert b.stats["spp"] > a.stats["spp"] and b.stats["seconds"] >= a.stats["seconds"] + 0.25


@pytest.mark.parametrize("integrator", ["pssmlt", "mmlt"])
def test_metropolis_resume_continues_the_same_chains(tmp_path, device, integrator):
    sc = mltcl.load_scene(TINY, res=16)
    kw = dict(integrator=integrator, seed=5, device=device, chains=256, bootstrap=4096, return_result=True)
    if integrator == "mmlt":      # a render's rounds are planned from its own budget (and kept on resume)
        kw["rounds"] = 1
    ck, ref_ck = tmp_path / "a.ckpt", tmp_path / "ref.ckpt"
    # 256 chains on 256 pixels: spp = iterations per chain; launches of 4, 8, 16, 32, 64
    # iterations, so 28 spp ends a launch and 124 spp continues the same schedule
    first = mltcl.render(sc, spp=28, checkpoint=ck, **kw)
    assert first.stats["spp"] == 28
    more = mltcl.render(sc, spp=124, resume=ck, checkpoint=tmp_path / "b.ckpt", **kw)
    ref = mltcl.render(sc, spp=124, checkpoint=ref_ck, **kw)
    a, b = load(str(tmp_path / "b.ckpt")).arrays, load(str(ref_ck)).arrays
    for name in ("eng_buf_u_buf", "eng_buf_I_buf", "eng_buf_cnt_buf", "eng_buf_norm_buf", "eng_host_large_sum"):
        assert np.array_equal(a[name], b[name]), name
    assert more.stats["mutations"] == ref.stats["mutations"] and more.stats["b"] == ref.stats["b"]
    assert more.stats["resumed_from_spp"] == 28
    assert np.array_equal(more.image, ref.image)
    with pytest.raises(CheckpointError, match="chains = 256"):
        mltcl.render(sc, spp=200, resume=ck, **dict(kw, chains=128))


def test_mmlt_resume_keeps_its_rounds(tmp_path, device):
    """A resumed mmlt render goes on with the rounds planned at its start: the chains restart
    from the checkpoint's start indices."""
    sc = mltcl.load_scene(TINY, res=16)
    kw = dict(integrator="mmlt", seed=5, device=device, chains=256, bootstrap=4096, return_result=True, rounds=3)
    ck = tmp_path / "a.ckpt"
    first = mltcl.render(sc, spp=12, checkpoint=ck, **kw)       # rounds of 4 iterations
    assert first.stats["rounds"] == 3 and first.stats["round_iterations"] == 4
    more = mltcl.render(sc, spp=40, resume=ck, checkpoint=tmp_path / "b.ckpt", **kw)
    assert more.stats["rounds"] == 3 and more.stats["round_iterations"] == 4 and more.stats["mutations"] == 40 * 256
    starts = load(str(ck)).arrays["extra_round_starts"]
    assert starts.shape == (3, 256)
    assert np.array_equal(load(str(tmp_path / "b.ckpt")).arrays["eng_host_boot_index"],
                          np.where(starts[2] == 0xFFFFFFFF, starts[1], starts[2]))
    assert np.isfinite(more.image).all() and more.image.mean() > 0


@pytest.mark.parametrize("target,extra", [("luminance", {}), ("relative", {}),
                                          ("luminance", dict(boot_camera=0.5, restart=8))])
def test_mlt_resume_continues_the_same_chains(tmp_path, device, target, extra):
    """A resumed mlt render goes on from the checkpoint's paths with its b, its bootstrap
    and (target relative) its importance image: the image of 28 + 96 mutations per pixel is
    the uninterrupted 124's, bit for bit. With boot_camera and restarts (every 8 mutations per
    chain, checked after each launch: 2 before the checkpoint, 4 in all), every epoch's
    bootstrap half from the camera pool (on a scene where most chains start from it)."""
    sc = constant_scene(16) if extra else mltcl.load_scene(TINY, res=16)
    kw = dict(integrator="mlt", seed=5, device=device, chains=256, bootstrap=4096, target=target,
              return_result=True, **extra)
    ck = tmp_path / "a.ckpt"
    first = mltcl.render(sc, spp=28, checkpoint=ck, **kw)
    assert first.stats["spp"] == 28
    more = mltcl.render(sc, spp=124, resume=ck, **kw)
    ref = mltcl.render(sc, spp=124, **kw)
    assert more.stats["resumed_from_spp"] == 28 and more.stats["target"] == target
    assert more.stats["mutations"] == ref.stats["mutations"] and more.stats["b"] == ref.stats["b"]
    assert np.array_equal(more.image, ref.image)
    if extra:
        assert more.stats["restarts"] == ref.stats["restarts"] > first.stats["restarts"] >= 1
        assert more.stats["boot_camera"] == 0.5
