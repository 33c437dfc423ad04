"""`mltcl toy` from the command line: both toys run, write their pictures, print results."""
import OpenImageIO as oiio

from mltcl.cli import main


def test_toy_1d_cli(tmp_path, capsys):
    out = tmp_path / "toy1d.png"
    assert main(["toy", "1d", "-o", str(out), "--chains", "512", "--iterations", "64"]) == 0
    text = capsys.readouterr().out
    assert "walk" in text and "mixture" in text and "chi2" in text
    assert oiio.ImageInput.open(str(out)) is not None


def test_toy_image_cli(tmp_path, capsys):
    out = tmp_path / "toy.exr"
    assert main(["toy", "image", "-o", str(out), "--width", "32", "--height", "24", "--mpp", "16",
                 "--chains", "256"]) == 0
    assert "quadrature" in capsys.readouterr().out
    inp = oiio.ImageInput.open(str(out))
    assert inp.spec().width == 2 * 32 + 4 and inp.spec().height == 24


def test_toy_bad_expression_is_a_clean_error(tmp_path, capsys):
    assert main(["toy", "image", "-o", str(tmp_path / "x.png"), "--expr", "x; }"]) == 1
    assert "Traceback" not in capsys.readouterr().err


def test_toy_expression_that_does_not_compile(tmp_path, capsys):
    assert main(["toy", "image", "-o", str(tmp_path / "x.png"), "--expr", "undefined_fn(x)",
                 "--width", "8", "--height", "8", "--mpp", "1", "--chains", "16"]) == 1
    err = capsys.readouterr().err
    assert "kernel build failed" in err.lower() or "build" in err.lower()
    assert "Traceback" not in err
