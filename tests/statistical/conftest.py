"""Make the helpers in this folder (stats.py) importable as top-level modules."""
import os
import sys

_here = os.path.dirname(os.path.abspath(__file__))
if _here not in sys.path:
    sys.path.insert(0, _here)


import pytest  # noqa: E402


@pytest.fixture(scope="module")
def cbox_ref64():
    """The cbox reference box-filtered to 64 x 64 (an exact downsample of the 256 x 256 one)."""
    from mltcl.imageio import read_image
    from stats import REFS, block_mean
    return block_mean(read_image(os.path.join(REFS, "cbox.exr")), 4)
