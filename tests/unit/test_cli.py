"""The mltcl command line: exit codes, outputs and clean error messages (small renders)."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import mltcl
from mltcl.cli import Progress, main
from mltcl.imageio import read_image, read_image_with_meta

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")
TINY_ARGS = [TINY, "--spp", "1", "-D", "res=16", "-q"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_render_exr_with_metadata(tmp_path, capsys):
    out = tmp_path / "tiny.exr"
    code, so, se = run(capsys, "render", *TINY_ARGS, "--seed", "7", "-o", out)
    assert code == 0, se
    assert "Traceback" not in se
    img, meta = read_image_with_meta(str(out))
    assert img.shape == (16, 16, 3)
    assert np.all(np.isfinite(img)) and img.mean() > 0
    assert int(meta["spp"]) == 1 and int(meta["seed"]) == 7
    assert meta["integrator"] == "path" and meta["device"]
    # one summary line on stdout naming the scene, the budget and the output
    line = so.strip().splitlines()[-1]
    assert "tiny.xml" in line and "1 spp" in line and str(out) in line


def test_render_png_and_stats_sidecar(tmp_path, capsys):
    out = tmp_path / "tiny.png"
    code, so, se = run(capsys, "render", *TINY_ARGS, "-o", out, "--stats")
    assert code == 0, se
    img = read_image(str(out))
    assert img.shape[:2] == (16, 16)
    stats = json.loads((tmp_path / "tiny.png.json").read_text())
    assert stats["spp"] == 1 and stats["integrator"] == "path"


def test_progress_and_quiet(tmp_path, capsys):
    code, so, se = run(capsys, "render", TINY, "--spp", "2", "-D", "res=8", "-o", tmp_path / "a.exr")
    assert code == 0
    assert "%" in se and "samples/s" in se and len(se.strip().splitlines()) <= 12
    code, so, se = run(capsys, "render", *TINY_ARGS, "-o", tmp_path / "b.exr")
    assert code == 0 and se == ""


def test_progress_non_tty_at_most_about_ten_lines():
    class Sink:
        def __init__(self):
            self.text = ""

        def write(self, s):
            self.text += s

        def flush(self):
            pass

        def isatty(self):
            return False

    s = Sink()
    p = Progress(stream=s)
    for i in range(1, 1001):
        p(i / 1000, 1e6, 1.0, "samples/s")
    p.close()
    assert 1 <= len(s.text.splitlines()) <= 11
    assert "100.0%" in s.text


def test_devices(capsys):
    code, so, se = run(capsys, "devices")
    assert code == 0
    assert any(d.name in so for d in mltcl.devices())


def test_info_mentions_triangles(capsys):
    code, so, se = run(capsys, "info", TINY, "-D", "res=20")
    assert code == 0, se
    assert "triangles" in so and "20x20" in so and "area" in so


def test_malformed_xml(tmp_path, capsys):
    bad = tmp_path / "bad.xml"
    bad.write_text('<scene version="3.0.0">\n  <shape type="cube">\n</scene>\n')
    code, so, se = run(capsys, "render", bad, "-o", tmp_path / "x.exr")
    assert code == 1
    assert f"{bad}:3" in se and se.startswith("mltcl: error:")
    assert "Traceback" not in se
    code, so, se = run(capsys, "info", bad)
    assert code == 1 and f"{bad}:3" in se


def test_missing_scene(tmp_path, capsys):
    code, so, se = run(capsys, "render", tmp_path / "nope.xml", "-o", tmp_path / "x.exr")
    assert code == 1 and "not found" in se and "Traceback" not in se


@pytest.mark.parametrize("spp", ["0", "-1", "abc"])
def test_bad_spp(tmp_path, capsys, spp):
    code, so, se = run(capsys, "render", TINY, "--spp", spp, "-o", tmp_path / "x.exr")
    assert code == 2
    assert "--spp" in se and "Traceback" not in se
    assert not (tmp_path / "x.exr").exists()


def test_unknown_integrator(tmp_path, capsys):
    code, so, se = run(capsys, "render", *TINY_ARGS, "--integrator", "nosuch", "-o", tmp_path / "x.exr")
    assert code == 1 and "nosuch" in se and "Traceback" not in se


def test_pssmlt_options_rejected_for_path(tmp_path, capsys):
    code, so, se = run(capsys, "render", *TINY_ARGS, "--chains", "16", "-o", tmp_path / "x.exr")
    assert code == 1 and "--chains" in se


def test_output_folder_missing(tmp_path, capsys):
    code, so, se = run(capsys, "render", *TINY_ARGS, "-o", tmp_path / "no" / "such" / "x.exr")
    assert code == 1 and "does not exist" in se and "Traceback" not in se


def test_bad_define_and_usage(capsys):
    code, so, se = run(capsys, "render", TINY, "-D", "novalue")
    assert code == 2 and "name=value" in se
    code, so, se = run(capsys)
    assert code == 2
    code, so, se = run(capsys, "--help")
    assert code == 0 and "render" in so


def test_unknown_parameter_value(tmp_path, capsys):
    code, so, se = run(capsys, "render", TINY, "--spp", "1", "-D", "res=-3", "-o", tmp_path / "x.exr")
    assert code == 1 and "Traceback" not in se


def test_interrupted_render_writes_partial_image(tmp_path, capsys, monkeypatch):
    def fake_render(scene, progress=None, return_result=False, **kw):
        from mltcl.integrators.base import RenderResult
        progress(0.5, 1000.0, 1.0, "samples/s")
        return RenderResult(image=np.ones((4, 4, 3), np.float32),
                            stats={"integrator": "path", "spp": 3, "seconds": 0.1, "seed": 0,
                                   "device": "fake", "samples_per_s": np.float64(48.0)},
                            interrupted=True)

    monkeypatch.setattr(sys.modules["mltcl.cli"], "render", fake_render)
    out = tmp_path / "part.exr"
    code, so, se = run(capsys, "render", TINY, "-o", out, "--stats")
    assert code == 130
    assert out.exists() and "interrupted" in se
    assert json.loads((tmp_path / "part.exr.json").read_text())["samples_per_s"] == 48.0


def test_internal_error_is_reported_without_traceback(tmp_path, capsys, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(sys.modules["mltcl.cli"], "render", boom)
    monkeypatch.delenv("MLTCL_DEBUG", raising=False)
    code, so, se = run(capsys, "render", *TINY_ARGS, "-o", tmp_path / "x.exr")
    assert code == 3 and "internal error" in se and "MLTCL_DEBUG=1" in se
    assert "Traceback" not in se


def test_subprocess_exit_codes(tmp_path):
    """The real interpreter exit code via ``python -m mltcl``, and no tracebacks."""
    env = dict(os.environ)
    root = os.path.dirname(os.path.dirname(os.path.abspath(mltcl.__file__)))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("MLTCL_DEBUG", None)
    out = tmp_path / "sub.exr"
    p = subprocess.run([sys.executable, "-m", "mltcl", "render", *TINY_ARGS, "-o", str(out)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    assert out.exists() and "Traceback" not in p.stderr
    p = subprocess.run([sys.executable, "-m", "mltcl", "render", str(tmp_path / "missing.xml"),
                        "-o", str(tmp_path / "m.exr")], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 1
    assert p.stderr.startswith("mltcl: error:") and "Traceback" not in p.stderr


def test_every_command_prints_its_help(capsys):
    # argparse %-formats help texts: a setting's "10% of" once made `mltcl render --help`
    # an internal error (TypeError: %o format)
    from mltcl.cli import build_parser
    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    assert "render" in commands
    for name in [None, *commands]:
        code, out, err = run(capsys, *(["--help"] if name is None else [name, "--help"]))
        assert code == 0, (name, err)
        assert "usage:" in out and "internal error" not in out + err, (name, err)
