"""Work units: the schedule depends only on the budget and the film, a unit's result only
on (scene, seed, unit), units go to whichever lane is free, and memory is planned."""
import os
import threading
import time

import numpy as np
import pytest

import mltcl
from mltcl.integrators import registry, units
from mltcl.integrators.spec import resolve
from mltcl.integrators.path import PathPass
from mltcl.memory import MemoryPlanError
from mltcl.render import RenderContext

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _scene(res=24):
    sc = mltcl.load_scene(os.path.join(ROOT, "scenes", "cbox.xml"))
    sc.camera.width = sc.camera.height = res
    return sc


def _all(schedule):
    out = []
    while (u := schedule.next()) is not None:
        out.append(u)
    return out


def test_schedule_doubles_to_the_cap_and_cuts_the_last_unit():
    us = _all(units.Schedule(cap=16, total_spp=100))
    assert [u.spp for u in us] == [1, 2, 4, 8, 16, 16, 16, 16, 16, 5]
    assert [u.index for u in us] == list(range(10))
    assert all(a.sample_base + a.spp == b.sample_base for a, b in zip(us, us[1:]))
    # resumed part-way, with unit 7 already merged past a gap: the same units, 7 skipped
    rest = _all(units.Schedule(16, 100, next_index=5, next_base=31, skip=[(7, 63, 16)]))
    assert rest == [u for u in us if u.index >= 5 and u.index != 7]


def test_unit_shape_follows_the_film_not_the_device():
    assert units.unit_shape(128 * 128, 64) == (128 * 128, 16)
    assert units.unit_shape(24 * 24, 64) == (24 * 24, 64)
    # a film larger than a unit: tiles of 1-spp units
    assert units.unit_shape(1 << 20, 64) == (units.UNIT_SAMPLES, 1)
    # records: at most MAX_RECORD_BYTES per unit, no buffer above the max allocation
    assert units.unit_shape(1 << 20, 64, sample_bytes=1000) == (units.MAX_RECORD_BYTES // 1000, 1)
    assert units.unit_shape(1000, 64, 20, 20, max_alloc=20 * 3000) == (1000, 3)
    assert units.unit_shape(1000, 64, launch_bytes=16, max_alloc=16 * 300) == (300, 1)


def test_tiled_schedule_covers_every_pixel_once_per_sample():
    sched = units.Schedule(1, 3, n_pixels=10, tile=4)
    us = _all(sched)
    assert [(u.sample_base, u.pixel_base, u.pixel_count) for u in us] == [
        (k, p, n) for k in range(3) for p, n in ((0, 4), (4, 4), (8, 2))]
    assert [u.index for u in us] == list(range(9))


def test_unit_result_is_a_pure_function_of_the_unit(device):
    sc = _scene()
    ctx = RenderContext(sc, device)
    settings = resolve(registry.get("path"), {"spp": 40, "seed": 5}, sc.defaults.options)
    p = PathPass(ctx, settings)
    st = p.prepare(ctx)
    u = units.Unit(3, 7, 8, 0, p.n_pixels)
    a = p.run_unit(st, u)["out"]
    p.run_unit(st, units.Unit(0, 0, 1, 0, p.n_pixels))           # other work between
    b = p.run_unit(st, u)["out"]
    assert np.array_equal(a, b)
    # the render merges units in index order: running them in reverse order and merging
    # them in index order gives the render's image bit for bit
    todo = _all(units.Schedule(p.spp_cap, 40, n_pixels=p.n_pixels, tile=p.tile))
    raws = {x.index: (x, p.run_unit(st, x)) for x in reversed(todo)}
    film = p.new_film()
    for i in sorted(raws):
        p.merge(film, raws[i][1], raws[i][0])
    img = mltcl.render(sc, integrator="path", spp=40, seed=5, device=device)
    assert np.array_equal(p.image(film, 40), img)


class _SlowPass:
    """A pass whose units take a lane-dependent time (no device): lane 'slow' 10x slower."""
    n_pixels, spp_cap, tile = 1, 1, 1

    def plan(self, devices):
        return []

    def new_film(self):
        return {"sum": 0.0}

    def prepare(self, ctx):
        return ctx

    def run_unit(self, ctx, unit):
        time.sleep(0.05 if ctx.name == "slow" else 0.005)
        return {"value": float(unit.index), "nonfinite": 0, "lane": threading.current_thread().name}

    def merge(self, film, raw, unit):
        film["sum"] = film["sum"] * 0.5 + raw["value"]      # order-dependent on purpose

    def image(self, film, n):
        return np.array([film["sum"]])

    def stats(self, n, s):
        return {"spp": n, "seconds": s}


class _FakeCtx:
    def __init__(self, name):
        self.name = name
        self.device = type("D", (), {"name": name, "info": None, "max_alloc_mib": 1e9,
                                     "global_mem_mib": 1e9})()


class _Budget:
    def __init__(self, spp):
        self.spp, self.time = spp, None


def test_faster_lane_takes_more_units_and_merge_order_is_fixed():
    job = units.Job(contexts=[_FakeCtx("slow"), _FakeCtx("fast")])
    r = units.run_units(_SlowPass(), _Budget(60), None, job)
    share = {d["device"]: d["units"] for d in r.stats["device_share"]}
    assert share["fast"] + share["slow"] == 60 and share["fast"] > 3 * share["slow"]
    one = units.run_units(_SlowPass(), _Budget(60), None, units.Job(contexts=[_FakeCtx("fast")]))
    assert np.array_equal(r.image, one.image)


def test_film_too_large_for_host_memory_is_planned(device, monkeypatch):
    monkeypatch.setenv("MLTCL_HOST_MEMORY_MIB", "32")
    with pytest.raises(MemoryPlanError, match=r"needs [0-9.]+ MiB of host memory.*smaller film"):
        mltcl.render(_scene(1024), integrator="path", spp=1, device=device)


def test_units_fit_the_max_allocation(device, monkeypatch):
    sc = _scene(64)
    full = mltcl.render(sc, integrator="bdpt", spp=3, seed=1, device=device, return_result=True)
    # a device with a small CL_DEVICE_MAX_MEM_ALLOC_SIZE gets 1-spp units (a unit's light
    # splats: 64 x 64 x max_depth records of 20 bytes per spp): the same samples, so the
    # same image up to the float64 order of addition
    per_spp_mib = 20 * 64 * 64 * full.stats["max_depth_effective"] / 2 ** 20
    monkeypatch.setattr(device, "max_alloc_mib", 1.5 * per_spp_mib)
    small = mltcl.render(sc, integrator="bdpt", spp=3, seed=1, device=device, return_result=True)
    assert small.stats["units"] == 3 and full.stats["units"] == 2
    np.testing.assert_allclose(small.image, full.image, rtol=1e-5, atol=1e-6)
    # below one spp's buffer: units of 1 spp of part of the film
    monkeypatch.setattr(device, "max_alloc_mib", 0.5 * per_spp_mib)
    tiled = mltcl.render(sc, integrator="bdpt", spp=3, seed=1, device=device, return_result=True)
    assert tiled.stats["units"] == 3 * 2          # 3 spp x 2 halves of the film
    np.testing.assert_allclose(tiled.image, full.image, rtol=1e-5, atol=1e-6)


def test_scene_too_large_for_device_memory_is_planned(device, monkeypatch):
    monkeypatch.setattr(device, "global_mem_mib", 0.001)
    with pytest.raises(MemoryPlanError, match=r"needs .* of memory on .*scene buffer .*fewer triangles"):
        mltcl.render(_scene(16), integrator="path", spp=1, device=device)


@pytest.mark.parametrize("integrator", ["path", "bdpt"])
def test_tiled_units_render_the_same_image(device, monkeypatch, integrator):
    # a film larger than a unit is cut into pixel ranges (here: units of 100 pixels of a
    # 24 x 24 film); the same samples, so the same image up to float64 rounding
    sc = _scene(24)
    whole = mltcl.render(sc, integrator=integrator, spp=6, seed=4, device=device, return_result=True)
    monkeypatch.setattr(units, "UNIT_SAMPLES", 100)
    tiled = mltcl.render(sc, integrator=integrator, spp=6, seed=4, device=device, return_result=True)
    assert tiled.stats["units"] == 6 * 6 and tiled.stats["spp"] == 6
    np.testing.assert_allclose(tiled.image, whole.image, rtol=1e-5, atol=1e-6)


def test_chain_state_too_large_is_planned(device, monkeypatch):
    sc = _scene(16)
    monkeypatch.setattr(device, "max_alloc_mib", 1.0)       # the scene's buffers fit, 2^16 chains' vectors not
    with pytest.raises(MemoryPlanError, match=r"65536 chains' primary-sample vectors .*CL_DEVICE_MAX_MEM_ALLOC_SIZE.*fewer chains"):
        mltcl.render(sc, integrator="pssmlt", spp=1, chains=65536, device=device)
    monkeypatch.setenv("MLTCL_HOST_MEMORY_MIB", "1")
    monkeypatch.setattr(device, "max_alloc_mib", 1e6)
    with pytest.raises(MemoryPlanError, match=r"host memory.*bootstrap samples.*fewer bootstrap samples"):
        mltcl.render(sc, integrator="pssmlt", spp=1, chains=64, bootstrap=1 << 20, device=device)
