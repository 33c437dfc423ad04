"""pssmlt's time series (history, bootstrap_history) and the diagnostics plots of
`mltcl render --plot`, `mltcl plot STATS.json` and mltcl.plot_stats."""
import json
import os

import numpy as np
import pytest

import mltcl
from mltcl.cli import main

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")
MLT = ["--integrator", "pssmlt", "--chains", "256", "--bootstrap", "4096", "--spp", "16", "-D", "res=16", "-q"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "ref.exr"
    mltcl.write_image(path, mltcl.render(mltcl.load_scene(TINY, res=16), spp=64, seed=9))
    return str(path)


@pytest.fixture(scope="module")
def result(reference):
    return mltcl.render(mltcl.load_scene(TINY, res=16), integrator="pssmlt", spp=16, chains=256,
                        bootstrap=4096, seed=2, reference=reference, return_result=True)


def test_history_adds_up_to_the_final_statistics(result, reference):
    st, h = result.stats, result.stats["history"]
    assert len(h) >= 2
    assert np.all(np.diff([r["mutations"] for r in h]) > 0) and np.all(np.diff([r["seconds"] for r in h]) > 0)
    last = h[-1]
    assert last["mutations"] == st["mutations"]
    for k in ("proposed_large", "accepted_large", "proposed_small", "accepted_small"):
        assert last[k] == st[k]
    assert (last["b"], last["b_samples"]) == (st["b"], st["b_samples"])
    # the last relMSE is that of the final image
    assert last["relmse"] == pytest.approx(mltcl.compare(result.image, reference)["relmse"], rel=1e-9)
    assert h[0]["relmse"] > last["relmse"]


def test_bootstrap_history_ends_at_the_bootstrap_b(result):
    bh = result.stats["bootstrap_history"]
    assert [r["samples"] for r in bh] == [64, 128, 256, 512, 1024, 2048, 4096]
    assert bh[-1]["b"] == pytest.approx(result.stats["b_bootstrap"], rel=1e-12)
    assert bh[-1]["b_se"] == pytest.approx(result.stats["b_bootstrap_se"], rel=1e-9)


def test_reference_of_another_size_is_an_error(tmp_path):
    mltcl.write_image(tmp_path / "r.exr", np.zeros((5, 5, 3), np.float32))
    with pytest.raises(mltcl.ParameterError, match="5 x 5, the film 16 x 16"):
        mltcl.render(mltcl.load_scene(TINY, res=16), integrator="pssmlt", spp=1, chains=64, bootstrap=256,
                     reference=str(tmp_path / "r.exr"))


def test_plots(result, reference, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    import OpenImageIO as oiio
    p = mltcl.plot_stats(result, tmp_path / "d.png")
    assert oiio.ImageInput.open(str(p)).spec().width > 300
    out = tmp_path / "m.exr"
    assert main(["render", TINY, *MLT, "--reference", reference, "--plot", str(tmp_path / "r.svg"),
                 "--stats", "-o", str(out)]) == 0
    assert (tmp_path / "r.svg").read_text().lstrip().startswith("<?xml")
    assert "relmse" in json.loads((tmp_path / "m.exr.json").read_text())["history"][-1]
    assert main(["plot", str(tmp_path / "m.exr.json"), "-o", str(tmp_path / "j.pdf")]) == 0
    assert (tmp_path / "j.pdf").read_bytes()[:4] == b"%PDF"
    capsys.readouterr()
    # the path tracer records no time series: said before rendering
    assert main(["render", TINY, "--spp", "1", "-D", "res=8", "-q", "--plot", str(tmp_path / "x.png"),
                 "-o", str(tmp_path / "x.exr")]) == 1
    err = capsys.readouterr().err
    assert "no time series" in err and "pssmlt" in err and not (tmp_path / "x.exr").exists()
    with pytest.raises(mltcl.ParameterError, match="no time series"):
        mltcl.plot_stats({"integrator": "path", "spp": 1})
    (tmp_path / "bad.json").write_text("{nope")
    assert main(["plot", str(tmp_path / "bad.json")]) == 1
    assert "not a statistics JSON" in capsys.readouterr().err
