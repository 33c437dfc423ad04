"""Shared fixtures for the mltcl test suite.

``device``: a session-scoped :class:`mltcl.device.Device` from ``select_device()`` (honours
``MLTCL_DEVICE``). With ``MLTCL_TEST_DEVICES="0,gpu"`` (comma-separated device specs) every
device-dependent test runs once per listed device. Without any OpenCL platform the tests
that need a device are skipped with the reason.

Under pytest-xdist (the README's ``-n 2``) a test marked ``exclusive`` (one that times the
machine's cores) runs while no other worker runs a test: every test holds a shared flock on
a file of this run, an exclusive one holds it exclusively, and a turnstile lock taken
first keeps the other workers from starting tests while an exclusive one waits.
"""
from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np
import pytest

_SPECS = [s.strip() for s in os.environ.get("MLTCL_TEST_DEVICES", "").split(",") if s.strip()] or [None]


def _open(spec):
    try:
        from mltcl.device import select_device
        from mltcl.errors import DeviceError
    except ImportError as e:  # pragma: no cover - pyopencl missing
        pytest.skip(f"pyopencl / mltcl.device not importable: {e}")
    try:
        return select_device(spec)
    except DeviceError as e:
        pytest.skip(f"no usable OpenCL device ({'default' if spec is None else spec!r}): {e}")


@pytest.fixture(scope="session", params=_SPECS, ids=lambda s: "default-device" if s is None else f"device={s}")
def device(request):
    return _open(request.param)


@pytest.fixture
def fresh_kernel_cache(tmp_path, monkeypatch):
    """An empty kernel cache of the test's own, caching on: $MLTCL_CACHE_DIR is
    tmp_path/cache, $MLTCL_NO_CACHE unset. Returns the cache's folder."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("MLTCL_CACHE_DIR", str(cache))
    monkeypatch.delenv("MLTCL_NO_CACHE", raising=False)
    return cache


@pytest.fixture(scope="session")
def rng_np():
    return np.random.default_rng(12345)


def build_test_program(device, entry, prefix=""):
    """Build a kernels/ entry file for ``device`` (memoized by the Device)."""
    return device.build([entry], prefix=prefix)


@contextlib.contextmanager
def _flock(path, mode):
    import fcntl
    with open(path, "a+b") as f:
        fcntl.flock(f.fileno(), mode)
        try:
            yield
        finally:
            fcntl.flock(f.fileno(), fcntl.LOCK_UN)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """Under xdist, a test's setup, call and teardown (module fixtures set up for it
    included) hold this run's lock: shared, or exclusive for ``@pytest.mark.exclusive``."""
    uid = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if not uid:
        yield
        return
    import fcntl
    base = os.path.join(tempfile.gettempdir(), f"mltcl-tests-{uid}")
    if item.get_closest_marker("exclusive") is not None:
        with _flock(base + ".turnstile", fcntl.LOCK_EX), _flock(base + ".run", fcntl.LOCK_EX):
            yield
    else:
        with _flock(base + ".turnstile", fcntl.LOCK_EX):
            pass
        with _flock(base + ".run", fcntl.LOCK_SH):
            yield
