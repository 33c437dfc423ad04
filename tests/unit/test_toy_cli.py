"""`mltcl toy` from the command line: both toys run, write their pictures, print results."""
import OpenImageIO as oiio
import pytest

from mltcl.cli import main


def test_toy_1d_cli(tmp_path, capsys):
    pytest.importorskip("matplotlib")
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


def test_toy_plot_without_matplotlib_names_the_extra(tmp_path, capsys, monkeypatch):
    import sys
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)      # import matplotlib -> ImportError
    assert main(["toy", "1d", "-o", str(tmp_path / "t.png"), "--chains", "64", "--iterations", "2"]) == 1
    err = capsys.readouterr().err
    assert "pip install 'mltcl[plot]'" in err and "Traceback" not in err
