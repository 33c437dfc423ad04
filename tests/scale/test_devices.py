"""Several devices in one process (PoCL's two-device configurations, set in a subprocess
since PoCL reads POCL_DEVICES when it loads): the image equals the one-device image bit
for bit (path/bdpt: units are pure functions of their index, merged in index order;
pssmlt/mmlt/mlt: one bootstrap split over the devices, chains in blocks whose records are
concatenated in chain order), and both devices take work."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from mltcl.imageio import read_image
from scale_helpers import CONSTANT, TINY, mltcl_cmd

SNIPPET = r"""
import json, sys, numpy as np, mltcl, mltcl.device
sc = mltcl.load_scene(sys.argv[1], res=32)
sc_camera = mltcl.load_scene(sys.argv[2])     # boot_camera: most chains start from the camera pool
sc_camera.camera.width = sc_camera.camera.height = 32
out = {}
devices = mltcl.device.select_devices("all")
for integ, spp in (("path", 1024), ("bdpt", 256)):
    mltcl.render(sc, integrator=integ, spp=1, device=devices)     # both devices build their programs
    one = mltcl.render(sc, integrator=integ, spp=spp, seed=4, device=devices[:1])
    both = mltcl.render(sc, integrator=integ, spp=spp, seed=4, device=devices, return_result=True)
    out[integ] = {"equal": bool(np.array_equal(one, both.image)),
                  "units": [d["units"] for d in both.stats["device_share"]],
                  "devices": len(devices)}
for name in ("pssmlt", "mmlt", "mlt", "mlt_boot_camera"):
    integ = name.split("_")[0]
    kw = dict(integrator=integ, spp=20, seed=2, chains=512, bootstrap=8192, return_result=True)
    if integ == "mmlt":       # its chains restart in place on each device
        kw["rounds"] = 3
    if integ == "mlt":        # all chains start again from a new bootstrap every 8 mutations
        kw["restart"] = 8
    if name == "mlt_boot_camera":     # half of each bootstrap (restarts' too) from the camera pool
        kw["boot_camera"] = 0.5
    scene = sc_camera if "boot_camera" in kw else sc
    one = mltcl.render(scene, device=devices[:1], **kw)
    both = mltcl.render(scene, device="all", **kw)
    same = ("mutation_kinds", "restarts", "start_failures") if integ == "mlt" else ("accepted_small",)
    out[name] = {"equal": bool(np.array_equal(one.image, both.image)) and one.stats["b"] == both.stats["b"]
                 and all(one.stats[k] == both.stats[k] for k in same),
                 "units": [d["chains"] for d in both.stats["device_share"]], "devices": len(devices)}
# a pssmlt checkpoint of one device resumed on both continues the same chains
import tempfile, os
ck = os.path.join(tempfile.mkdtemp(), "c.ckpt")
kw = dict(integrator="pssmlt", seed=2, chains=1024, bootstrap=8192)   # 1024 pixels: launches end at 28, 124 spp
mltcl.render(sc, spp=28, device=devices[:1], checkpoint=ck, **kw)
resumed = mltcl.render(sc, spp=124, device="all", resume=ck, **kw)
out["pssmlt_resume_on_two"] = {"equal": bool(np.array_equal(resumed, mltcl.render(sc, spp=124, device=devices[:1], **kw))),
                               "units": [1, 1], "devices": 2}
# an mlt checkpoint of both devices resumes on one as on both (the same chains; with the
# camera pool, restarts before and after the checkpoint)
for name, extra in (("mlt_resume_on_one", {}), ("mlt_boot_camera_resume_on_one", dict(boot_camera=0.5, restart=8))):
    ck = os.path.join(tempfile.mkdtemp(), "m.ckpt")
    kw = dict(integrator="mlt", seed=3, chains=512, bootstrap=8192, **extra)
    mltcl.render(sc, spp=8, device="all", checkpoint=ck, **kw)
    on_one = mltcl.render(sc, spp=24, device=devices[:1], resume=ck, **kw)
    out[name] = {"equal": bool(np.array_equal(on_one, mltcl.render(sc, spp=24, device="all", resume=ck, **kw))),
                 "units": [1, 1], "devices": 2}
print(json.dumps(out))
"""


def _env(pocl_devices):
    env = dict(os.environ, POCL_DEVICES=pocl_devices)
    env.pop("MLTCL_DEVICE", None)
    return env


@pytest.mark.parametrize("pocl_devices", ["pthread pthread", "pthread basic"])
def test_two_devices_render_the_one_device_image(pocl_devices):
    p = subprocess.run([sys.executable, "-c", SNIPPET, TINY, CONSTANT], capture_output=True, text=True,
                       env=_env(pocl_devices), timeout=600)
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.strip().splitlines()[-1])
    for integ, r in res.items():
        assert r["devices"] == 2
        # pthread and basic compile the same kernels for the same CPU: bit-exact too
        assert r["equal"], (integ, r)
        assert min(r["units"]) >= 1, (integ, r)
        if integ in ("path", "bdpt"):
            assert sum(r["units"]) >= 7, (integ, r)


def _render_device_indices(env):
    """Global indices of the devices `--device all` uses (Oclgrind, where installed, is
    listed too, often first, but never taken by 'all')."""
    code = ("import json, mltcl.device as d; "
            "print(json.dumps([i.index for i in d.list_devices() if 'oclgrind' not in i.platform.lower()]))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_cli_device_all_and_list(tmp_path):
    env = _env("pthread pthread")
    first, second = _render_device_indices(env)[:2]
    outs = {}
    for dev in (f"{first}", "all", f"{first},{second}"):
        out = tmp_path / f"d{dev.replace(',', '_')}.exr"
        p = subprocess.run(mltcl_cmd("render", TINY, "-D", "res=16", "--spp", "64", "--device", dev,
                                     "-o", out, "--stats"), capture_output=True, text=True, env=env, timeout=600)
        assert p.returncode == 0, p.stderr
        # the progress line shows each device's share of the units (the summary too)
        last = p.stderr.strip().splitlines()[-1]
        one = dev == f"{first}"
        assert (f"([{first}] " in last and f"%, [{second}] " in last) == (not one), last
        outs[dev] = read_image(str(out))
        share = json.loads(open(str(out) + ".json").read())["device_share"]
        assert len(share) == (1 if one else 2)
    assert all(np.array_equal(outs[f"{first}"], img) for img in outs.values())
    p = subprocess.run(mltcl_cmd("render", TINY, "--spp", "1", "--device", f"{first},{first}", "-q",
                                 "-o", tmp_path / "x.exr"),
                       capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 1 and "names a device twice" in p.stderr and "Traceback" not in p.stderr


SPEED_SNIPPET = r"""
import json, sys, time, mltcl, mltcl.device
sc = mltcl.load_scene(sys.argv[1], res=64)
devices = mltcl.device.select_devices("all")
# path with the megakernel: the wavefront's many short launches, each waited for, do not
# keep their solo speeds when the two devices share the cores (measured: pthread 0.63 s
# and basic 0.91 s alone, 10 and 12 units together), and the scheduler is what this checks
mltcl.render(sc, integrator="path", spp=1, device=devices, wavefront="off")     # both build their programs
mltcl.render(sc, integrator="pssmlt", spp=1, chains=64, bootstrap=4096, device=devices)
solo = {d.name: 0.0 for d in devices}
for _ in range(2):                                              # interleaved: the same load for both
    for d in devices:
        t = time.perf_counter()
        mltcl.render(sc, integrator="path", spp=128, seed=1, device=[d], wavefront="off")
        solo[d.name] += time.perf_counter() - t
both = mltcl.render(sc, integrator="path", spp=1024, seed=1, device=devices, wavefront="off", return_result=True)
shares = []
for _ in range(3):
    mlt = mltcl.render(sc, integrator="pssmlt", spp=1, seed=1, chains=1024, bootstrap=1 << 20, device=devices,
                       return_result=True)
    shares.append({d["device"]: (d["chains"], d["bootstrap_share"]) for d in mlt.stats["device_share"]})
print(json.dumps({"solo_s": solo, "units": {d["device"]: d["units"] for d in both.stats["device_share"]},
                  "chains": shares}))
"""


@pytest.mark.exclusive
def test_pthread_basic_the_faster_device_does_most_units():
    """POCL_DEVICES="pthread basic": a device on every core and one on a single thread. Units
    go to whichever device is free, so the faster one does most of them (path), and the
    bootstrap ranges, which size each device's block of chains (pssmlt), too. That needs
    every device's thread to run while another one's kernel does: PoCL's basic device runs
    a kernel inside the enqueue call (mltcl/device/nogil.py releases the GIL there; before,
    the basic device did most units). The faster device is measured alone first: on a
    machine whose cores are all busy with other work, the pthread device is no faster, and
    the check cannot tell anything. The pssmlt bootstrap is 2^20 samples, so that its ranges
    (n / 32 samples) take more than a launch's overhead: with 2^17 (4096-sample ranges) the
    basic device, which runs a kernel inside the enqueue call, measured faster on them and
    got more chains (quiet 2-core machine: 611 against 413, while path's units went to the
    pthread device as they should)."""
    p = subprocess.run([sys.executable, "-c", SPEED_SNIPPET, TINY], capture_output=True, text=True,
                       env=_env("pthread basic"), timeout=600)
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.strip().splitlines()[-1])
    solo = res["solo_s"]
    fast = min(solo, key=solo.get)
    slow = max(solo, key=solo.get)
    if solo[slow] < 1.25 * solo[fast]:
        pytest.skip(f"no device is clearly faster alone on this machine now: {solo}")
    assert "pthread" in fast, solo
    units = {name.split("] ", 1)[1]: n for name, n in res["units"].items()}
    assert units[fast] > units[slow], (units, solo)
    runs = [{name.split("] ", 1)[1]: v for name, v in run.items()} for run in res["chains"]]
    for run in runs:        # every split follows that render's measured bootstrap speeds
        for chains, share in run.values():
            assert abs(chains - share * 1024) <= 2, run
    # the bootstrap's speeds are measured with both devices running, so one render can land
    # on a moment the machine gives the pthread device's threads less (CI once: 503 chains
    # against 521, with the pthread device 1.7x faster alone); a split that ignored or
    # inverted the speeds fails all three renders (a quiet machine: 590-630 against 390-440)
    assert any(run[fast][0] > run[slow][0] for run in runs), (runs, solo)
