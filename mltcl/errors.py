"""Typed exceptions. Library code raises these; only ``mltcl.cli`` prints them and exits."""
from __future__ import annotations


class MltclError(Exception):
    """Base of every error mltcl raises on purpose (the CLI prints these without a traceback)."""


class SceneError(MltclError):
    """Malformed or unsupported scene input. ``loc`` (file:line) is part of the message."""

    def __init__(self, message: str, loc=None, excerpt: str | None = None):
        self.loc = loc
        self.excerpt = excerpt
        text = f"{loc}: {message}" if loc is not None and str(loc) else message
        if excerpt:
            text += "\n    " + excerpt.strip()
        super().__init__(text)


class SceneWarning(UserWarning):
    """Something in a scene that mltcl skips (the CLI prints it as ``mltcl: warning: ...``)."""


class ParameterError(MltclError):
    """A bad render parameter (negative time, p_large outside [0, 1], NaN, ...)."""


class DeviceError(MltclError):
    """No OpenCL platform/device, or a device that cannot be used."""


class KernelBuildError(MltclError):
    """An OpenCL program failed to build; the message has device, options and the log."""


class DeviceMemoryError(MltclError):
    """The device ran out of memory for a buffer or launch."""


class BootstrapError(MltclError):
    """The MLT bootstrap found no light-carrying path."""


class ImageIOError(MltclError):
    """An image could not be read or written."""


class MissingDependencyError(MltclError):
    """An optional feature's package is not installed (the message names the pip extra)."""


def require(module: str, feature: str, extra: str):
    """``import module``, or a MissingDependencyError saying which extra to install."""
    import importlib
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise MissingDependencyError(f"{feature} needs the {module.split('.')[0]} package: "
                                     f"pip install 'mltcl[{extra}]' ({e})") from None
