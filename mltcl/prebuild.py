"""Start a render's OpenCL program builds while its scene loads (the ``mltcl`` command).

Reading a large mesh file leaves the OpenCL compiler idle, and a cold start then compiles
the BVH builder and the integrator's kernels one after the other once the scene is
compiled. :func:`start` reads the scene file's outline (mltcl.scene.load.outline: the
integrator, the mesh files' triangle counts, whether geometry moves), predicts the
programs and their -D values the render will ask for, and builds them in a background
thread (mltcl.device.program.prebuild), so they are in the devices' programs and in the
kernel cache by the time the render asks for them. A wrong prediction costs only that
background build; the render builds what it needs as without it."""
from __future__ import annotations

from typing import Mapping, Optional, Sequence

from mltcl.accel import bvh_device
from mltcl.device import Device
from mltcl.device import program as P
from mltcl.errors import MltclError
from mltcl.integrators import registry
from mltcl.render_context import default_bvh_width
from mltcl.scene.load import outline


def start(devices: Sequence[Device], scene_path: str, params: Optional[Mapping] = None,
          integrator: Optional[str] = None, options: Optional[Mapping] = None) -> list:
    """Background builds on ``devices`` (their threads) for a render of the XML scene at
    ``scene_path`` with ``$name`` values ``params``, the ``integrator`` chosen (None: the
    scene's, else path) and the integrator settings ``options`` given; none when the
    scene file cannot be read (the scene load reports why)."""
    try:
        ol = outline(scene_path, params)
        choice = bvh_device.builder_choice()
    except (MltclError, OSError):
        return []
    spec = registry.INTEGRATORS.get(integrator or ol.integrator or registry.FALLBACK)
    threads = []
    for i, dev in enumerate(devices):
        programs = []
        # compile_scene builds the BVH on the first device (bvh_device.build_bvh_auto)
        if i == 0 and choice != "host" and (ol.triangles >= bvh_device.DEVICE_BUILD_MIN_PRIMS_UNCACHED or (
                ol.triangles >= bvh_device.DEVICE_BUILD_MIN_PRIMS and bvh_device.kernel_cached(dev))):
            programs.append(bvh_device.build_program())
        if spec is not None and spec.programs is not None:
            scene_defines = {"MLT_HAS_MOTION": int(ol.animated), "MLT_BVH_WIDTH": default_bvh_width(dev)}
            programs += [([entry], {**scene_defines, **defines}) for entry, defines in spec.programs(dict(options or {}))]
        if programs:
            threads.append(P.prebuild(dev, programs))
    return threads
