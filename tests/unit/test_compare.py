"""mltcl.compare / `mltcl compare`: compare.py's metrics and the false-colour error image."""
import json

import numpy as np
import pytest

import mltcl
from mltcl.cli import main
from mltcl.errors import ParameterError


def _pair():
    rng = np.random.default_rng(1)
    r = rng.uniform(0.0, 2.0, (6, 5, 3))
    x = r * 1.1
    x[0, 0, 0] = r[0, 0, 0] + 1.0
    return x, r


def test_metrics_follow_their_definitions():
    x, r = _pair()
    m = mltcl.compare(x, r)
    d = x - r
    assert m["relmse"] == pytest.approx(np.mean(d ** 2 / (r ** 2 + 1e-2)), rel=1e-12)
    assert m["mse"] == pytest.approx(np.mean(d ** 2), rel=1e-12)
    assert m["rmse"] == pytest.approx(np.sqrt(np.mean(d ** 2)), rel=1e-12)
    assert m["mae"] == pytest.approx(np.mean(np.abs(d)), rel=1e-12)
    assert m["bias"] == pytest.approx(x.mean() / r.mean() - 1, rel=1e-12)
    np.testing.assert_allclose(m["bias_rgb"], x.reshape(-1, 3).mean(0) / r.reshape(-1, 3).mean(0) - 1)
    same = mltcl.compare(r, r)
    assert same["relmse"] == same["mse"] == same["bias"] == 0.0


def test_nonfinite_values_count_as_zero():
    x, r = _pair()
    x[1, 1] = np.nan
    m = mltcl.compare(x, r)
    assert m["nonfinite"] == 3
    x[1, 1] = 0.0
    assert mltcl.compare(x, r)["relmse"] == m["relmse"]


def test_paths_crop_and_error_image(tmp_path):
    x, r = _pair()
    mltcl.write_image(tmp_path / "x.exr", x.astype(np.float32))
    mltcl.write_image(tmp_path / "r.exr", r.astype(np.float32))
    m = mltcl.compare(tmp_path / "x.exr", tmp_path / "r.exr", error_png=tmp_path / "e.png", crop=(1, 1, 5, 6))
    xc, rc = x[1:6, 1:5].astype(np.float32), r[1:6, 1:5].astype(np.float32)
    assert m["relmse"] == pytest.approx(mltcl.compare(xc, rc)["relmse"], rel=1e-6)
    err = mltcl.read_image(tmp_path / "e.png")
    assert err.shape == (5 + 1 + 4, 4, 3)                  # image, black line, colour bar
    assert err[5].max() == 0.0
    # colour bar: dark on the left (1e-4), bright on the right (1)
    assert err[-1, 0].sum() < 0.1 and err[-1, -1].sum() > 2.0
    with pytest.raises(ParameterError, match="not inside"):
        mltcl.compare(x, r, crop=(0, 0, 9, 9))


def test_size_mismatch_is_a_parameter_error():
    with pytest.raises(ParameterError, match="differ in size"):
        mltcl.compare(np.zeros((4, 4, 3)), np.zeros((4, 5, 3)))


def test_cli(tmp_path, capsys):
    x, r = _pair()
    mltcl.write_image(tmp_path / "x.exr", x.astype(np.float32))
    mltcl.write_image(tmp_path / "r.exr", r.astype(np.float32))
    assert main(["compare", str(tmp_path / "x.exr"), str(tmp_path / "r.exr"), "-o", str(tmp_path / "e.png")]) == 0
    out = capsys.readouterr().out
    assert "relMSE" in out and "MSE" in out and "mean bias" in out and (tmp_path / "e.png").exists()
    assert main(["compare", str(tmp_path / "x.exr"), str(tmp_path / "r.exr"), "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["relmse"] == pytest.approx(mltcl.compare(x.astype(np.float32), r.astype(np.float32))["relmse"])
    assert main(["compare", str(tmp_path / "missing.exr"), str(tmp_path / "r.exr")]) == 1
    assert "Traceback" not in capsys.readouterr().err
    mltcl.write_image(tmp_path / "small.exr", np.zeros((2, 2, 3), np.float32))
    assert main(["compare", str(tmp_path / "small.exr"), str(tmp_path / "r.exr")]) == 1
    assert "differ in size" in capsys.readouterr().err

