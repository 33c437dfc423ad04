"""A Dask LocalCluster of 2 worker processes renders the image of one process (bit for
bit: path/bdpt: the same units on the same kind of device, merged in index order;
pssmlt/mmlt/mlt: bootstrap ranges merged in index order, chain blocks whose records are
concatenated in chain order each round; mmlt/mlt: the BDPT normalisation passes' chunks
merged in sample order), also when a worker is killed mid-render (Dask reruns its tasks
elsewhere; nothing counted twice)."""
import os
import signal

import numpy as np
import pytest

import mltcl
from mltcl.cli import main
from mltcl.imageio import read_image
from scale_helpers import TINY, constant_scene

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


MLT_KW = dict(spp=100, seed=5, chains=512, bootstrap=8192)


def _length_tokens(client) -> dict:
    """Per worker: the token of the normalisation passes (length_means) it last ran tasks of.
    (A closure: pickled by value, as _kill_once's plugin.)"""
    def token():
        from mltcl import cluster
        return sorted(t for _, store in cluster.worker_cache.values() if (t := store.get("lengths_token")))
    return client.run(token)


@pytest.mark.parametrize("integrator", ["pssmlt", "mmlt"])
def test_local_cluster_renders_the_one_process_mlt_image(client, integrator):
    sc = mltcl.load_scene(TINY, res=24)
    one = mltcl.render(sc, integrator=integrator, return_result=True, **MLT_KW)
    before = _length_tokens(client)
    res = mltcl.render(sc, integrator=integrator, client=client, return_result=True, **MLT_KW)
    assert np.array_equal(res.image, one.image)
    # mmlt's BDPT normalisation passes ran as tasks on the workers (length_means)
    assert (_length_tokens(client) != before) == (integrator == "mmlt")
    for k in ("b", "mutations", "accepted_small", "accepted_large", "proposed_large"):
        assert res.stats[k] == one.stats[k], k
    share = res.stats["device_share"]
    # both workers ran chain rounds; pssmlt's bootstrap ranges too (mmlt's candidate pool is
    # rendered on this process's device, mltcl/integrators/mmlt.py CandidatePool)
    assert len(share) == 2 and all(d["units"] > d["bootstrap_ranges"] for d in share), share
    assert all((d["bootstrap_ranges"] > 0) == (integrator == "pssmlt") for d in share), share


def _kill_once(marker, flag):
    """A worker plugin: the first worker to start executing a task whose key contains
    ``marker`` kills its own process (SIGKILL: mid-task, no result); ``flag`` (a file made
    with O_EXCL) keeps the restarted worker alive. (Defined here so that it is pickled by
    value: workers cannot import this module.)"""

    class KillOnce(distributed.WorkerPlugin):
        def transition(self, key, start, finish, **kwargs):
            if finish == "executing" and marker in str(key):
                try:
                    os.close(os.open(flag, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
                except FileExistsError:
                    return
                os.kill(os.getpid(), signal.SIGKILL)
    return KillOnce()


def test_killed_worker_mid_round_still_gives_the_complete_mlt_image(client, tmp_path):
    sc = mltcl.load_scene(TINY, res=24)
    one = mltcl.render(sc, integrator="pssmlt", return_result=True, **MLT_KW)
    flag = str(tmp_path / "killed")
    register = getattr(client, "register_plugin", None) or client.register_worker_plugin
    register(_kill_once("-round2-", flag), name="mltcl-kill-once")     # the 3rd of 5 rounds
    try:
        res = mltcl.render(sc, integrator="pssmlt", client=client, return_result=True, **MLT_KW)
    finally:
        client.unregister_worker_plugin("mltcl-kill-once")
    assert os.path.exists(flag), "no worker was killed"
    assert res.error is None and res.stats["mutations"] == one.stats["mutations"] >= MLT_KW["spp"] * 24 * 24
    assert np.array_equal(res.image, one.image) and res.stats["b"] == one.stats["b"]


def test_killed_worker_in_the_normalisation_passes_still_gives_the_complete_mmlt_image(client, tmp_path):
    # a worker killed while it runs a chunk of mmlt's BDPT normalisation passes: the chunk
    # runs again elsewhere, the passes merge the same sums in sample order
    sc = mltcl.load_scene(TINY, res=24)
    one = mltcl.render(sc, integrator="mmlt", return_result=True, **MLT_KW)
    flag = str(tmp_path / "killed")
    register = getattr(client, "register_plugin", None) or client.register_worker_plugin
    register(_kill_once("mltcl-lengths-", flag), name="mltcl-kill-once")
    try:
        res = mltcl.render(sc, integrator="mmlt", client=client, return_result=True, **MLT_KW)
    finally:
        client.unregister_worker_plugin("mltcl-kill-once")
    assert os.path.exists(flag), "no worker was killed"
    assert res.error is None and res.stats["b"] == one.stats["b"]
    assert np.array_equal(res.image, one.image)


MLT_PATH_KW = dict(integrator="mlt", spp=24, seed=5, chains=512, bootstrap=8192, restart=8)
MLT_PATH_SAME = ("b", "mutations", "mutation_kinds", "restarts", "start_failures")


@pytest.mark.parametrize("boot_camera", [0.0, 0.5])
def test_local_cluster_renders_the_one_process_path_space_image(client, boot_camera):
    # path-space chains: bootstrap checks as tasks, starts and restarts (every 8 mutations)
    # as tasks per block, the failed starts replaced over all chains here; with boot_camera,
    # half of every bootstrap (the restarts' too) from the camera pool (indices with bit 31),
    # on a scene where most chains start from it
    sc = constant_scene(24) if boot_camera else mltcl.load_scene(TINY, res=24)
    kw = dict(MLT_PATH_KW, boot_camera=boot_camera)
    one = mltcl.render(sc, return_result=True, **kw)
    before = _length_tokens(client)
    res = mltcl.render(sc, client=client, return_result=True, **kw)
    assert np.array_equal(res.image, one.image)
    assert _length_tokens(client) != before       # b's BDPT passes ran as tasks on the workers
    for k in MLT_PATH_SAME:
        assert res.stats[k] == one.stats[k], k
    assert res.stats["restarts"] >= 2
    # (a worker killed by the test before may still be restarting: one or both ran tasks)
    share = res.stats["device_share"]
    assert 1 <= len(share) <= 2 and all(d["units"] > d["bootstrap_ranges"] > 0 for d in share), share


def test_killed_worker_mid_round_still_gives_the_complete_path_space_image(client, tmp_path):
    sc = mltcl.load_scene(TINY, res=24)
    one = mltcl.render(sc, return_result=True, **MLT_PATH_KW)
    flag = str(tmp_path / "killed")
    register = getattr(client, "register_plugin", None) or client.register_worker_plugin
    register(_kill_once("-round", flag), name="mltcl-kill-once")     # the first round
    try:
        res = mltcl.render(sc, client=client, return_result=True, **MLT_PATH_KW)
    finally:
        client.unregister_worker_plugin("mltcl-kill-once")
    assert os.path.exists(flag), "no worker was killed"
    assert res.error is None and np.array_equal(res.image, one.image)
    for k in MLT_PATH_SAME:
        assert res.stats[k] == one.stats[k], k


def test_cluster_mlt_checkpoint_resumes_in_one_process(client, tmp_path):
    sc = mltcl.load_scene(TINY, res=32)
    ck = str(tmp_path / "c.ckpt")
    kw = dict(integrator="pssmlt", seed=2, chains=1024, bootstrap=8192)   # 1024 pixels: launches end at 28, 124 spp
    mltcl.render(sc, spp=28, client=client, checkpoint=ck, **kw)
    resumed = mltcl.render(sc, spp=124, resume=ck, **kw)
    assert np.array_equal(resumed, mltcl.render(sc, spp=124, **kw))


def test_cli_cluster_local(tmp_path):
    out, ref = tmp_path / "c.exr", tmp_path / "r.exr"
    assert main(["render", TINY, "-D", "res=16", "--spp", "64", "--cluster", "local:2", "-q", "-o", str(out)]) == 0
    assert main(["render", TINY, "-D", "res=16", "--spp", "64", "-q", "-o", str(ref)]) == 0
    assert np.array_equal(read_image(str(out)), read_image(str(ref)))
    assert main(["render", TINY, "--spp", "1", "--cluster", "local:0", "-q", "-o", str(out)]) == 1
    args = [TINY, "-D", "res=16", "--integrator", "pssmlt", "--spp", "8", "--chains", "256", "--bootstrap", "4096",
            "-q"]
    assert main(["render", *args, "--cluster", "local:1", "-o", str(out)]) == 0
    assert main(["render", *args, "-o", str(ref)]) == 0
    assert np.array_equal(read_image(str(out)), read_image(str(ref)))


def test_a_metropolis_integrator_without_a_cluster_engine_says_so():
    from types import SimpleNamespace

    from mltcl.errors import ParameterError
    from mltcl.integrators import units
    from mltcl.integrators.chain_setup import chain_job
    ctx = SimpleNamespace(job=units.Job(client=object()))
    assert chain_job(ctx, "pssmlt", cluster=True) is ctx.job
    with pytest.raises(ParameterError, match="devices of one process"):
        chain_job(ctx, "other")


def test_a_scattered_object_the_cluster_lost_is_scattered_again(client):
    """A worker that dies can take the only replica of the scene (Dask's memory manager
    drops the others): the tasks resubmitted after it get the scene scattered anew, once."""
    from mltcl.cluster import Shared
    shared = Shared(client, np.arange(5))
    used = shared.future()
    client.cancel(used)                       # as the scheduler does with data it lost
    with pytest.raises(Exception):
        client.submit(np.sum, used).result(timeout=30)
    fresh = shared.renew(used)
    assert fresh is not used and shared.renew(used) is fresh and shared.future() is fresh
    assert client.submit(np.sum, fresh).result(timeout=30) == 10
