"""A Dask LocalCluster of 2 worker processes renders the image of one process (bit for
bit: the same units on the same kind of device, merged in index order), also when a
worker is killed mid-render (Dask reruns its tasks elsewhere; nothing counted twice)."""
import os
import signal

import numpy as np
import pytest

import mltcl
from mltcl.cli import main
from mltcl.imageio import read_image
from scale_helpers import TINY

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    from mltcl import cluster
    c = cluster.connect("local:2")
    yield c
    cluster.close(c)


@pytest.mark.parametrize("integrator", ["path", "bdpt"])
def test_local_cluster_renders_the_one_process_image(client, integrator):
    sc = mltcl.load_scene(TINY, res=24)
    one = mltcl.render(sc, integrator=integrator, spp=150, seed=3)
    res = mltcl.render(sc, integrator=integrator, spp=150, seed=3, client=client, return_result=True)
    assert np.array_equal(res.image, one)
    share = res.stats["device_share"]
    assert sum(d["units"] for d in share) == res.stats["units"] and len(share) == 2


def test_killed_worker_still_gives_the_complete_image(client):
    sc = mltcl.load_scene(TINY, res=32)
    spp = 3000
    one = mltcl.render(sc, integrator="path", spp=spp, seed=8)
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    killed = []

    def progress(fraction, rate, eta, unit):
        if fraction > 0.1 and not killed:      # some units merged, most still to come
            os.kill(victim, signal.SIGKILL)
            killed.append(fraction)

    res = mltcl.render(sc, integrator="path", spp=spp, seed=8, client=client, progress=progress,
                       return_result=True)
    assert killed and killed[0] < 0.9
    assert res.stats["spp"] == spp and res.error is None
    assert np.array_equal(res.image, one)


def test_cli_cluster_local(tmp_path):
    out, ref = tmp_path / "c.exr", tmp_path / "r.exr"
    assert main(["render", TINY, "-D", "res=16", "--spp", "64", "--cluster", "local:2", "-q", "-o", str(out)]) == 0
    assert main(["render", TINY, "-D", "res=16", "--spp", "64", "-q", "-o", str(ref)]) == 0
    assert np.array_equal(read_image(str(out)), read_image(str(ref)))
    assert main(["render", TINY, "--spp", "1", "--cluster", "local:0", "-q", "-o", str(out)]) == 1
    assert main(["render", TINY, "--integrator", "pssmlt", "--spp", "1", "--cluster", "local:1", "-q",
                 "-o", str(out)]) == 1
