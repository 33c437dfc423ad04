"""OpenCL device selection, program assembly/building and launch helpers."""
from mltcl.device.context import (Device, DeviceInfo, describe_devices, list_devices,
                                  select_device)
from mltcl.device.program import (KERNELS_DIR, BuildInfo, assemble, build, build_source,
                                  launch, make_options)

__all__ = ["Device", "DeviceInfo", "describe_devices", "list_devices", "select_device",
           "KERNELS_DIR", "BuildInfo", "assemble", "build", "build_source", "launch",
           "make_options"]
