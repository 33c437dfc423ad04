"""Published Mitsuba scene files (tests/data/published, sources in SOURCES.md) keep loading
and rendering: each with stand-in assets of the formats it names (tests/data/published/
assets.py), its integrator overridden by the caller (as `mltcl render --integrator path`
does), rendered at 8 x 6 with 1 spp. Files naming third-party plugins give a plain
SceneError naming the plugin. The whole table is bench/published_trial.py's."""
import glob
import os
import sys
import warnings

import numpy as np
import pytest

import mltcl
from mltcl.errors import SceneError
from mltcl.scene.load import load_scene_to_render

HERE = os.path.dirname(os.path.abspath(__file__))
PUBLISHED = os.path.join(HERE, "..", "data", "published")
sys.path.insert(0, PUBLISHED)
from assets import make_assets  # noqa: E402


def _files(kind):
    return sorted(glob.glob(os.path.join(PUBLISHED, kind, "*.xml")))


def _id(path):
    return os.path.basename(path)[:-4]


def _load(xml, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # the file's own integrator, when unknown
        return load_scene_to_render(make_assets(xml, str(tmp_path)), {}, "path")


#: the files that do not render, and what their plain error says (docs/published-scenes.md)
EXPECTED_ERRORS = {
    "tcc2-matpreview": 'unsupported bsdf type "roughconductor_heitz"',
    "mitsuba06-blender-matpreview": '<scene> has no "version" attribute',
    "mitsuba3-notebook-plane": '<scene> has no "version" attribute',
    "mitsuba3-mphys-two-mirrors": 'unsupported emitter type "photon"',
    "mitsuba06-test-bidir-0": 'a <sensor> attached to a shape ("irradiancemeter"',
    "aguridi-glass-medium": "<matrix>: expected 16 (or 9) values, got 1",   # its $rot_matrix default "0"
    "mitsuba06-test-luminaire": 'unsupported scene version "0.3.0" (the Mitsuba 0.3 format',
    "mitsuba06-test-phase": 'unsupported scene version "0.3.0" (the Mitsuba 0.3 format',
}
ALL = _files("v3") + _files("v06") + _files("other")


@pytest.mark.parametrize("xml", [f for f in ALL if _id(f) not in EXPECTED_ERRORS], ids=_id)
def test_published_file_renders(xml, tmp_path, device):
    scene = _load(xml, tmp_path)
    scene.camera.width, scene.camera.height = 8, 6
    img = mltcl.render(scene, integrator="path", spp=1, seed=1, device=device)
    assert img.shape == (6, 8, 3)
    assert np.all(np.isfinite(img))


@pytest.mark.parametrize("xml", [f for f in ALL if _id(f) in EXPECTED_ERRORS], ids=_id)
def test_what_does_not_render_is_named(xml, tmp_path):
    with pytest.raises(SceneError) as e:
        _load(xml, tmp_path)
    msg = str(e.value)
    assert msg.startswith(os.path.basename(xml) + ":") or os.sep + os.path.basename(xml) + ":" in msg, msg
    assert EXPECTED_ERRORS[_id(xml)] in msg, msg


def test_the_collection_holds_both_formats():
    assert len(_files("v3")) >= 18 and len(_files("v06")) >= 31
