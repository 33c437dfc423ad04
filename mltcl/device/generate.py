"""Write every generated kernel header from its host declaration:

    kernels/common/types.h       structs            mltcl/device/layout.py
    kernels/common/constants.h   enums, constants   mltcl/device/constants.py
    kernels/common/kernel_args.h      kernel parameter lists    mltcl/device/kernel_args.py
    kernels/geometry/scene_params.h   SceneData + its params    mltcl/device/kernel_args.py

    python -m mltcl.device.generate

tests/unit/test_constants.py fails when a checked-in header differs from what this writes.
"""
from __future__ import annotations

import os
from typing import Dict

from mltcl.device import constants, kernel_args, layout
from mltcl.device.paths import KERNELS_DIR


def generated_headers() -> Dict[str, str]:
    """kernels-relative path -> text."""
    return {"common/types.h": layout.generate_header(),
            constants.HEADER: constants.generate_header(),
            kernel_args.HEADER: kernel_args.generate_header(),
            kernel_args.SCENE_HEADER: kernel_args.generate_scene_header()}


def write_all() -> list:
    written = []
    for rel, text in generated_headers().items():
        path = os.path.join(KERNELS_DIR, *rel.split("/"))
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
        written.append(path)
    return written


if __name__ == "__main__":
    for p in write_all():
        print("wrote", p)
