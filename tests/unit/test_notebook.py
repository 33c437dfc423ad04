"""Notebooks: a RenderResult shows itself, mltcl.show, and examples/quickstart.ipynb runs
from start to end (nbclient and ipykernel are in the [test] extra)."""
import base64
import os

import numpy as np
import OpenImageIO as oiio
import pytest

import mltcl
from mltcl.tonemap import display

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TINY = os.path.join(ROOT, "tests", "data", "scenes", "tiny.xml")
NOTEBOOK = os.path.join(ROOT, "examples", "quickstart.ipynb")


def decode_png(data: bytes, tmp_path) -> np.ndarray:
    p = tmp_path / "x.png"
    p.write_bytes(data)
    inp = oiio.ImageInput.open(str(p))
    px = inp.read_image(0, 0, 0, 3, oiio.UINT8)
    inp.close()
    return np.asarray(px)


@pytest.fixture(scope="module")
def result():
    return mltcl.render(mltcl.load_scene(TINY, res=12), spp=2, seed=1, return_result=True)


def test_result_shows_itself(result, tmp_path):
    png = result._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_array_equal(decode_png(png, tmp_path), np.rint(display(result.image) * 255))
    h = result._repr_html_()
    assert base64.b64encode(png).decode()[:40] in h
    for key in ("integrator", "spp", "seconds", "samples_per_s", "device"):
        assert f">{key}<" in h


def test_show_arrays_paths_and_results(result, tmp_path):
    a = mltcl.show(result)
    b = mltcl.show(result.image, exposure=1.0, tonemap="filmic", caption="bright")
    mltcl.write_image(tmp_path / "r.exr", result.image)
    c = mltcl.show(tmp_path / "r.exr")
    assert a._repr_png_() == c._repr_png_() == result._repr_png_()
    np.testing.assert_array_equal(decode_png(b._repr_png_(), tmp_path),
                                  np.rint(display(result.image, 1.0, "filmic") * 255))
    assert "bright" in b._repr_html_()
    with pytest.raises(mltcl.ParameterError, match="tonemap"):
        mltcl.show(result.image, tonemap="nope")


def test_example_notebook_runs():
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    pytest.importorskip("matplotlib")           # its last cell plots
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": os.path.dirname(NOTEBOOK)}})
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    shown = [o for o in outputs if o.output_type in ("execute_result", "display_data")]
    assert sum("image/png" in o.data for o in shown) >= 4          # two results, a show(), a plot
    assert any("samples_per_s" in o.data.get("text/html", "") for o in shown)
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "relMSE" in text
