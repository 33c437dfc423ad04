"""Shared fixtures for the mltcl test suite.

``device``: a session-scoped :class:`mltcl.device.Device` from ``select_device()`` (honours
``MLTCL_DEVICE``). With ``MLTCL_TEST_DEVICES="0,gpu"`` (comma-separated device specs) every
device-dependent test runs once per listed device. Without any OpenCL platform the tests
that need a device are skipped with the reason.
"""
from __future__ import annotations

import os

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


@pytest.fixture(scope="session")
def rng_np():
    return np.random.default_rng(12345)


def build_test_program(device, entry, prefix=""):
    """Build a kernels/ entry file for ``device`` (memoized by the Device)."""
    return device.build([entry], prefix=prefix)
