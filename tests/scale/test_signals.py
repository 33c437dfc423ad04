"""SIGTERM and SIGHUP stop a render like Ctrl-C: the partial image and statistics are
written, the statistics say interrupted and by which signal, the exit code is 128 + signal."""
import json
import signal

import numpy as np
import pytest

from mltcl.checkpoint import load
from mltcl.imageio import read_image_with_meta
from scale_helpers import TINY, start


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_stop_signal_writes_partial_image(tmp_path, sig):
    out = tmp_path / "part.exr"
    # a long time budget; the progress line at 10 % (2 s in) says samples are being rendered
    ck = tmp_path / "part.ckpt"
    p = start("render", TINY, "-D", "res=16", "--time", "20", "-o", out, "--stats", "--checkpoint", ck)
    first = p.stderr.readline()
    assert first, p.communicate()
    p.send_signal(sig)
    so, se = p.communicate(timeout=60)
    assert p.returncode == 128 + int(sig), (first, so, se)
    assert "Traceback" not in se and f"stopped by {sig.name}" in se
    img, meta = read_image_with_meta(str(out))
    assert img.shape == (16, 16, 3) and np.isfinite(img).all() and img.mean() > 0
    doc = json.loads((tmp_path / "part.exr.json").read_text())
    assert doc["interrupted"] is True and doc["signal"] == sig.name
    assert 0 < doc["spp"] and doc["seconds"] < 15
    # and a final checkpoint of exactly what the image holds
    assert load(str(ck)).header["n_samples"] == doc["spp"]
