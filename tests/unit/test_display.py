"""Display output: exposure, the clamp and filmic tone curves, 16-bit PNG, and the EXR
header as other tools read it (OpenImageIO's own reader, as `iinfo -v` / `oiiotool --info`)."""
import os

import numpy as np
import OpenImageIO as oiio
import pytest

import mltcl
from mltcl.cli import main
from mltcl.errors import ParameterError
from mltcl.tonemap import linear_to_srgb
from mltcl.tonemap import aces_filmic, display

HERE = os.path.dirname(os.path.abspath(__file__))
TINY_ARGS = [os.path.join(HERE, "..", "data", "scenes", "tiny.xml"), "--spp", "2", "-D", "res=16", "-q"]


def test_clamp_is_srgb_of_the_clipped_radiance_and_exposure_scales():
    x = np.array([[[0.0, 0.05, 0.5], [1.0, 3.0, -1.0]]])
    np.testing.assert_allclose(display(x), linear_to_srgb(np.clip(x, 0, 1)), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(display(x, exposure=1.0), display(2.0 * x))
    np.testing.assert_array_equal(display(x, exposure=-2.0), display(0.25 * x))


def test_filmic_curve():
    x = np.array([0.0, 0.18, 1.0, 4.0, 7.0, 100.0])
    y = aces_filmic(x)
    assert y[0] == 0.0 and np.all(np.diff(y) > 0) and y[-1] == 1.0
    assert y[1] == pytest.approx(0.18 * (2.51 * 0.18 + 0.03) / (0.18 * (2.43 * 0.18 + 0.59) + 0.14))
    assert y[4] < 1.0           # highlights roll off: still below 1 at 7x the white point
    img = np.full((1, 1, 3), 4.0)
    assert display(img, tonemap="filmic")[0, 0, 0] < 0.99 < display(img)[0, 0, 0]


def test_bad_display_arguments():
    with pytest.raises(ParameterError, match="tonemap"):
        display(np.zeros((1, 1, 3)), tonemap="reinhard")
    with pytest.raises(ParameterError, match="exposure"):
        display(np.zeros((1, 1, 3)), exposure=float("nan"))


def test_png_16_bit(tmp_path):
    img = np.linspace(0.0, 1.0, 48).reshape(4, 4, 3).astype(np.float32)
    p = str(tmp_path / "a.png")
    mltcl.write_image(p, img, bits=16, tonemap="filmic", exposure=0.5)
    inp = oiio.ImageInput.open(p)
    assert inp.spec().format == oiio.TypeDesc(oiio.UINT16)
    raw = inp.read_image(0, 0, 0, 3, oiio.UINT16)
    inp.close()
    np.testing.assert_array_equal(raw, np.rint(display(img, 0.5, "filmic") * 65535).astype(np.uint16))
    with pytest.raises(ParameterError, match="16"):
        mltcl.write_image(str(tmp_path / "a.jpg"), img, bits=16)


def test_cli_display_flags(tmp_path, capsys):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", *TINY_ARGS, "-o", str(a)]) == 0
    assert main(["render", *TINY_ARGS, "-o", str(b), "--exposure", "-1", "--tonemap", "filmic",
                 "--png-bits", "16", "--stats"]) == 0
    exr = tmp_path / "c.exr"
    assert main(["render", *TINY_ARGS, "-o", str(exr)]) == 0
    lin = mltcl.read_image(exr)
    inp = oiio.ImageInput.open(str(b))
    assert inp.spec().format == oiio.TypeDesc(oiio.UINT16)
    assert inp.spec().getattribute("tonemap") == "filmic"
    inp.close()
    np.testing.assert_allclose(mltcl.read_image(b), display(lin, -1.0, "filmic"), atol=0.6 / 65535)
    np.testing.assert_allclose(mltcl.read_image(a), display(lin), atol=0.6 / 255)
    assert main(["render", *TINY_ARGS, "-o", str(tmp_path / "x.jpg"), "--png-bits", "16"]) == 1
    assert "--png-bits 16 needs a .png" in capsys.readouterr().err
    assert main(["render", *TINY_ARGS, "-o", str(a), "--tonemap", "reinhard"]) == 2


def test_exr_header_has_typed_statistics_for_other_tools(tmp_path):
    out = tmp_path / "h.exr"
    assert main(["render", *TINY_ARGS, "-o", str(out), "--seed", "3"]) == 0
    inp = oiio.ImageInput.open(str(out))
    spec = inp.spec()
    inp.close()
    assert spec.getattribute("spp") == 2 and spec.getattribute("seed") == 3
    assert spec.getattribute("integrator") == "path"
    assert isinstance(spec.getattribute("seconds"), float) and spec.getattribute("seconds") > 0
    assert spec.getattribute("samples_per_s") > 0
    assert spec.getattribute("Software") == f"mltcl {mltcl.__version__}"
    names = {a.name for a in spec.extra_attribs}
    assert {"max_depth", "rr_depth", "device", "scene", "nonfinite_samples"} <= names
