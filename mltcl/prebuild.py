"""Open the devices and start a render's OpenCL program builds while its scene loads (the
``mltcl`` command).

Reading a large mesh file leaves the OpenCL compiler idle, and a cold start then compiles
the BVH builder and the integrator's kernels one after the other once the scene is
compiled, and PoCL each kernel's work-group function at its first launch. :class:`Prebuild`
opens the devices in a background thread (with an empty kernel cache PoCL's first compile,
the device probe's, takes a second), reads the scene file's outline
(mltcl.scene.load.outline: the integrator, the mesh files' triangle counts, moving shapes,
the film), predicts the programs and -D values the render will ask for and builds them
there, each followed by a launch of the render's first shape (device.program.warm_launch).
A wrong prediction costs only that background work; the render builds what it needs as
without it."""
from __future__ import annotations

import os
import threading
from typing import Mapping, Optional

from mltcl.accel import bvh_device
from mltcl.device import program as P
from mltcl.device.context import select_devices
from mltcl.device.kernel_args import BVH_BUILD_LEVEL
from mltcl.errors import MltclError
from mltcl.integrators import registry
from mltcl.render_context import default_bvh_width
from mltcl.scene.load import outline


class Prebuild:
    """Devices opened and kernels built in a background thread for a render of the XML
    scene at ``scene_path`` with ``$name`` values ``params``, the ``integrator`` chosen
    (None: the scene's, else path) and the integrator settings ``options`` given, on the
    devices ``device_spec`` names (as select_devices takes it)."""

    def __init__(self, device_spec, scene_path: str, params: Optional[Mapping] = None,
                 integrator: Optional[str] = None, options: Optional[Mapping] = None):
        self._args = (scene_path, dict(params or {}), integrator, dict(options or {}))
        self._opened = threading.Event()
        self._devices = None
        self._error: Optional[BaseException] = None
        self._stop = threading.Event()
        # Oclgrind's uninitialised-value checker needs every host call in the context's
        # thread (Device.host_thread_only): then the devices open here, nothing is prebuilt
        if os.environ.get("OCLGRIND_UNINITIALIZED", "0") not in ("", "0"):
            self._devices = select_devices(device_spec)
            self._opened.set()
            self.thread = None
            return
        self.thread = threading.Thread(target=self._run, args=(device_spec,), name="mltcl-prebuild", daemon=True)
        self.thread.start()

    def close(self) -> None:
        """Stop the background work after what it is doing now and wait for it (before the
        process exits: a thread still inside the OpenCL driver crashes PoCL's teardown)."""
        self._stop.set()
        if self.thread is not None:
            self.thread.join()

    def devices(self) -> list:
        """The devices (waits until they are open; raises what opening them raised)."""
        self._opened.wait()
        if self._error is not None:
            raise self._error
        return self._devices

    def _run(self, device_spec) -> None:
        try:
            self._devices = select_devices(device_spec)
        except BaseException as e:  # noqa: BLE001 - raised in the main thread by devices()
            self._error = e
            self._opened.set()
            return
        try:
            jobs = [(d, P.claim_prebuilds(d, progs, threading.current_thread()))
                    for d, progs in zip(self._devices, self._programs())]
        except MltclError:
            jobs = []
        finally:
            self._opened.set()
        for d, dev_jobs in jobs:
            P.run_prebuilds(d, dev_jobs, self._stop)

    def _programs(self) -> list:
        """Per device, the (entry files, defines, launches) the render will build."""
        scene_path, params, integrator, options = self._args
        try:
            ol = outline(scene_path, params)
        except (MltclError, OSError):
            return [[] for _ in self._devices]
        spec = registry.INTEGRATORS.get(integrator or ol.integrator or registry.FALLBACK)
        out = []
        for i, dev in enumerate(self._devices):
            programs = []
            # compile_scene builds the BVH on the first device (bvh_device.build_bvh_auto)
            if i == 0 and bvh_device.device_builds(ol.triangles, dev):
                entry_files, defines = bvh_device.build_program()
                programs.append((entry_files, defines, [(BVH_BUILD_LEVEL, *bvh_device.launch_shape(1, dev))]))
            if spec is not None and spec.programs is not None:
                scene_defines = {"MLT_HAS_MOTION": int(ol.animated), "MLT_BVH_WIDTH": default_bvh_width(dev)}
                programs += [([entry], {**scene_defines, **defines}, launches)
                             for entry, defines, launches in spec.programs(options, ol, dev)]
            out.append(programs)
        return out
