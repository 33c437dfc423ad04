"""Scaling out (mltcl/integrators/units.py, mltcl/cluster.py, mltcl/checkpoint.py), in one
run, each pair alternated over --rounds and reported as medians:

* devices: PoCL's CPU as two devices (POCL_DEVICES="pthread pthread", each in a child
  process, since PoCL reads it when it loads) against one device on all cores:
  ``ratio_two_over_one`` = samples/s of the two devices on one core each
  (POCL_MAX_PTHREAD_COUNT=1: the same cores, split) / samples/s of the one device (goal
  >= 0.9); ``ratio_two_shared_cores_over_one``: both devices on every core (oversubscribed);
* cluster: a Dask LocalCluster of 2 worker processes against this process alone:
  ``ratio_cluster_over_one`` (goal >= 0.8; the workers' one-time scene compile and kernel
  build are warmed up first); then pssmlt (``mlt``: --mlt-spp mutations per pixel, the
  bootstrap included) in the same way, ``mlt.ratio_cluster_over_one`` = mutations per
  second of the whole render (mltcl/cluster_mlt.py);
* checkpoint: a render checkpointing every second against one that does not; the cost of a
  checkpoint, and ``percent_at_default`` = that cost over the default interval (60 s)
  (goal < 2 %); also a checkpoint of a 1920 x 1080 film timed alone.

    python bench/bench_scale.py [--integrator path] [--res 128] [--spp 512] [--mlt-spp 128] [--rounds 3]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from common import REPO, emit, log  # noqa: F401  (puts the repo on sys.path)

import numpy as np  # noqa: E402

import mltcl  # noqa: E402
from mltcl.device import select_device, select_devices  # noqa: E402

SCENE = os.path.join(REPO, "scenes", "cbox.xml")


def scene(res):
    sc = mltcl.load_scene(SCENE)
    sc.camera.width = sc.camera.height = res
    return sc


def rate(sc, a, **kw):
    r = mltcl.render(sc, integrator=a.integrator, spp=a.spp, seed=1, return_result=True, **kw)
    return r.stats["samples_per_s"], r


def median(xs):
    return float(np.median(xs))


def child_render(a):
    """In a child process (its POCL_DEVICES): a warm-up render builds the programs, then
    one timed render on --devices; prints samples/s, the image's hash and the shares."""
    import hashlib
    sc = scene(a.res)
    devs = select_devices(a.devices)
    rate(sc, a, device=devs)
    r, res = rate(sc, a, device=devs)
    print(json.dumps({"samples_per_s": r, "image_sha": hashlib.sha256(res.image.tobytes()).hexdigest(),
                      "share": res.stats["device_share"]}))


#: the configurations compared: (name, POCL_DEVICES, POCL_MAX_PTHREAD_COUNT, --devices)
DEVICE_CONFIGS = (("one_device", "pthread", None, "0"),
                  ("two_devices_split_cores", "pthread pthread", "1", "all"),   # one core each
                  ("two_devices_shared_cores", "pthread pthread", None, "all"))  # both on every core


def devices(a):
    runs = {name: [] for name, *_ in DEVICE_CONFIGS}
    shas, shares = set(), {}
    for i in range(a.rounds):
        for name, pocl, threads, devs in DEVICE_CONFIGS:
            env = dict(os.environ, POCL_DEVICES=pocl)
            env.pop("MLTCL_DEVICE", None)
            env.pop("POCL_MAX_PTHREAD_COUNT", None)
            if threads:
                env["POCL_MAX_PTHREAD_COUNT"] = threads
            p = subprocess.run([sys.executable, __file__, "--child", "render", "--devices", devs,
                                "--integrator", a.integrator, "--res", str(a.res), "--spp", str(a.spp)],
                               capture_output=True, text=True, env=env)
            if p.returncode != 0:
                return {"error": p.stderr.strip().splitlines()[-1:]}
            doc = json.loads(p.stdout.strip().splitlines()[-1])
            runs[name].append(doc["samples_per_s"])
            shas.add(doc["image_sha"])
            shares[name] = doc["share"]
            log(f"devices round {i}: {name} {doc['samples_per_s'] / 1e6:.3f} M/s")
    med = {name: median(v) for name, v in runs.items()}
    return {"samples_per_s": med, "ratio_two_over_one": med["two_devices_split_cores"] / med["one_device"],
            "ratio_two_shared_cores_over_one": med["two_devices_shared_cores"] / med["one_device"],
            "images_equal": len(shas) == 1, "share": shares}


def cluster(a):
    try:
        from mltcl import cluster as cl
        client = cl.connect("local:2")
    except mltcl.MltclError as e:
        return {"error": str(e)}
    try:
        sc = scene(a.res)
        dev = select_device()
        rate(sc, a, device=dev)
        rate(sc, a, client=client)          # each worker compiles the scene and builds its kernels
        one, two, equal = [], [], True
        for i in range(a.rounds):
            r1, img1 = rate(sc, a, device=dev)
            t = time.perf_counter()
            r2, img2 = rate(sc, a, client=client)
            wall2 = time.perf_counter() - t
            one.append(r1)
            two.append(r2)
            equal &= bool(np.array_equal(img1.image, img2.image))
            log(f"cluster round {i}: one process {r1 / 1e6:.3f} M/s, 2 workers {r2 / 1e6:.3f} M/s ({wall2:.2f} s)")
        return {"one_process_samples_per_s": median(one), "cluster_samples_per_s": median(two),
                "ratio_cluster_over_one": median(two) / median(one), "images_equal": equal, "workers": 2,
                "mlt": cluster_mlt(a, sc, dev, client)}
    finally:
        cl.close(client)


def mlt_rate(sc, a, **kw):
    """pssmlt's mutations per second over the whole render (bootstrap included)."""
    r = mltcl.render(sc, integrator="pssmlt", spp=a.mlt_spp, seed=1, return_result=True, **kw)
    return r.stats["mutations"] / r.stats["seconds"], r


def cluster_mlt(a, sc, dev, client):
    mlt_rate(sc, a, device=dev)
    mlt_rate(sc, a, client=client)
    one, two, equal = [], [], True
    for i in range(a.rounds):
        r1, img1 = mlt_rate(sc, a, device=dev)
        r2, img2 = mlt_rate(sc, a, client=client)
        one.append(r1)
        two.append(r2)
        equal &= bool(np.array_equal(img1.image, img2.image))
        log(f"cluster pssmlt round {i}: one process {r1 / 1e6:.3f} M mutations/s, 2 workers {r2 / 1e6:.3f} M/s")
    return {"integrator": "pssmlt", "mutations_per_pixel": a.mlt_spp, "one_process_mutations_per_s": median(one),
            "cluster_mutations_per_s": median(two), "ratio_cluster_over_one": median(two) / median(one),
            "images_equal": equal}


def checkpoint(a):
    from mltcl import checkpoint as ck
    sc = scene(a.res)
    dev = select_device()
    rate(sc, a, device=dev)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "b.ckpt")
        plain, with_ck, n_ck = [], [], []
        for i in range(a.rounds):
            t = time.perf_counter()
            mltcl.render(sc, integrator=a.integrator, spp=a.spp, seed=1, device=dev)
            plain.append(time.perf_counter() - t)
            saves = []
            real_write = ck.write

            def counted(*args, **kw):
                t0 = time.perf_counter()
                real_write(*args, **kw)
                saves.append(time.perf_counter() - t0)
            ck.write = counted
            try:
                t = time.perf_counter()
                mltcl.render(sc, integrator=a.integrator, spp=a.spp, seed=1, device=dev, checkpoint=path,
                             checkpoint_every=1.0)
                with_ck.append(time.perf_counter() - t)
            finally:
                ck.write = real_write
            n_ck.append(saves)
            log(f"checkpoint round {i}: {plain[-1]:.2f} s plain, {with_ck[-1]:.2f} s with {len(saves)} checkpoints "
                f"({1e3 * np.mean(saves):.1f} ms each)")
        per_save = median([np.mean(s) for s in n_ck])
        # a 1920 x 1080 box-filtered film's state, written alone
        from mltcl.film import Film
        big = Film(1920, 1080)
        fs = big.state()
        t = time.perf_counter()
        ck.write(os.path.join(tmp, "hd.ckpt"), {"bench": True},
                 {"film_acc": fs["acc"], "film_spl": fs["spl"], "film_counts": fs["counts"]})
        hd_s = time.perf_counter() - t
        size = os.path.getsize(os.path.join(tmp, "hd.ckpt"))
    return {"render_s_plain": median(plain), "render_s_checkpoint_every_1s": median(with_ck),
            "checkpoints_per_render": median([len(s) for s in n_ck]), "seconds_per_checkpoint": per_save,
            "overhead_percent_every_1s": 100 * (median(with_ck) - median(plain)) / median(plain),
            "percent_at_default": 100 * per_save / 60.0,
            "hd_film_checkpoint_s": hd_s, "hd_film_checkpoint_mib": size / 2 ** 20,
            "hd_percent_at_default": 100 * hd_s / 60.0}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--integrator", default="path", choices=["path", "bdpt"])
    ap.add_argument("--res", type=int, default=128)
    ap.add_argument("--spp", type=int, default=512)
    ap.add_argument("--mlt-spp", type=int, default=128, help="pssmlt mutations per pixel on the cluster")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", nargs="*", default=["devices", "cluster", "checkpoint"])
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--devices", default="0", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child == "render":
        return child_render(a)
    figures = {"integrator": a.integrator, "res": a.res, "spp": a.spp, "mlt_spp": a.mlt_spp, "rounds": a.rounds}
    for name, fn in (("devices", devices), ("cluster", cluster), ("checkpoint", checkpoint)):
        if name in a.only:
            log(f"== {name}")
            figures[name] = fn(a)
    emit("scale", figures)


if __name__ == "__main__":
    main()
