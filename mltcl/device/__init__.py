"""OpenCL device selection, program assembly/building and launch helpers.

The pure declarations (``layout``, ``constants``, ``kernel_args``) import no pyopencl; the
names below load ``context``/``program`` (and so pyopencl) on first use, so that the
compiler (mltcl/compile.py) and the integrator registry can read the declarations without
a device stack."""
from __future__ import annotations

import importlib
from typing import Any

_LAZY = {"Device": "context", "DeviceInfo": "context", "describe_devices": "context",
         "list_devices": "context", "select_device": "context", "select_devices": "context",
         "KERNELS_DIR": "program", "BuildInfo": "program", "assemble": "program", "build": "program",
         "build_source": "program", "launch": "program", "make_options": "program"}

__all__ = list(_LAZY)


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'mltcl.device' has no attribute {name!r}")
    return getattr(importlib.import_module(f"mltcl.device.{mod}"), name)
