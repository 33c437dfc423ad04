"""mltcl: an OpenCL Metropolis Light Transport renderer driven from Python.

    import mltcl
    scene = mltcl.load_scene("scenes/cbox.xml")
    image = mltcl.render(scene, integrator="path", spp=64, seed=0)
    mltcl.write_image("cbox.exr", image)
"""
from mltcl.errors import (BootstrapError, DeviceError, DeviceMemoryError, ImageIOError,
                          KernelBuildError, MltclError, ParameterError, SceneError)
from mltcl.imageio import read_image, write_image
from mltcl.metrics import compare
from mltcl.notebook import show
from mltcl.diagnostics import plot_stats
from mltcl.aov import render_aovs
from mltcl.denoise import denoise
from mltcl.device import list_devices
from mltcl.render import render
from mltcl.scene import load_scene
from mltcl.signals import stop_on_signals


def devices():
    """The OpenCL devices mltcl can use (list of DeviceInfo)."""
    return list_devices()


__version__ = "0.1.0"
__all__ = ["load_scene", "render", "write_image", "read_image", "compare", "show", "plot_stats", "render_aovs", "denoise", "devices", "MltclError",
           "SceneError", "ParameterError", "DeviceError", "KernelBuildError", "DeviceMemoryError",
           "BootstrapError", "ImageIOError", "stop_on_signals"]
