"""Where the kernel sources are: the program builder (program.py) reads them, and the
declarations (layout.py, constants.py, kernel_args.py) write their generated headers there.
No pyopencl here."""
from __future__ import annotations

import os
from pathlib import Path


def find_kernels_dir() -> Path:
    """``$MLTCL_KERNELS_DIR``, else ``<package>/kernels`` (wheel), else ``<repo>/kernels``."""
    env = os.environ.get("MLTCL_KERNELS_DIR")
    if env:
        return Path(env).expanduser().resolve()
    pkg = Path(__file__).resolve().parent.parent  # .../mltcl
    installed = pkg / "kernels"
    if installed.is_dir():
        return installed
    return (pkg.parent / "kernels").resolve()


KERNELS_DIR: Path = find_kernels_dir()


def kernels_dir() -> Path:
    """The kernels folder, honouring a ``MLTCL_KERNELS_DIR`` set after import."""
    return find_kernels_dir() if os.environ.get("MLTCL_KERNELS_DIR") else KERNELS_DIR
