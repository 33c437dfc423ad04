"""The BSDF plug-ins, one module each (builder + declaration, see ``bsdf_plugin.py``);
importing this package imports every module in its folder and lets kernel programs
include the dispatch generated from their declarations (``scene/bsdf_dispatch.h``)."""
from __future__ import annotations

import importlib
import pkgutil

from mltcl.device.program import generated_include

from ..bsdf_plugin import BSDF_PLUGINS, dispatch_header

for _m in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    importlib.import_module(f"{__name__}.{_m}")

generated_include("scene/bsdf_dispatch.h", dispatch_header)

__all__ = ["BSDF_PLUGINS"]
