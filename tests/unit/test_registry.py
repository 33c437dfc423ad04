"""Integrators declare their settings and statistics once (mltcl/integrators/registry.py);
the API, the CLI flags, the XML <integrator> properties and the image header all follow
from that declaration, and a new integrator is one registry entry."""
import json
import os

import pytest

import mltcl
from mltcl.cli import build_parser, main
from mltcl.errors import ParameterError, SceneError
from mltcl.integrators import registry as R
from mltcl.imageio import read_image_with_meta
from mltcl.scene.mitsuba_xml import load_string

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")
TINY_ARGS = [TINY, "--spp", "1", "-D", "res=8", "-q"]


def _xml(integrator: str) -> str:
    return f"""<scene version="3.0.0">{integrator}
      <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
        <integer name="height" value="4"/></film></sensor></scene>"""


def test_declarations_are_consistent():
    for spec in R.INTEGRATORS.values():
        names = [s.name for s in spec.settings]
        assert len(names) == len(set(names)), spec.name
        assert set(R.COMMON) <= set(spec.settings)
        for s in spec.settings:
            assert s.default is None or s.check(s.default) == s.default, (spec.name, s.name)
            assert s.help and (s.type is bool or s.must), (spec.name, s.name)
        stats = [st.name for st in spec.all_stats]
        assert len(stats) == len(set(stats)), spec.name
        settings = spec.settings_class()()
        assert all(getattr(settings, s.name) == s.default for s in spec.settings)


def test_one_check_for_max_depth_zero(capsys):
    # the API, the scene file and the command line reject max_depth = 0 alike
    with pytest.raises(ParameterError, match="max_depth must be an integer >= 1, or -1"):
        R.resolve(R.PATH, {"max_depth": 0}, {})
    with pytest.raises(SceneError, match='"max_depth": must be an integer >= 1, or -1 for unbounded'):
        load_string(_xml('<integrator type="path"><integer name="max_depth" value="0"/></integrator>'))
    assert main(["render", *TINY_ARGS, "--max-depth", "0", "-o", "never-written.exr"]) == 2
    assert "--max-depth" in capsys.readouterr().err


def test_scene_integrator_properties_come_from_the_declaration():
    sc = load_string(_xml('<integrator type="pssmlt"><float name="p_large" value="0.5"/>'
                          '<integer name="chains" value="32"/><boolean name="mis" value="true"/></integrator>'))
    assert sc.defaults.options == {"p_large": 0.5, "chains": 32, "mis": True}
    assert sc.defaults.max_depth == R.MAX_DEPTH.default and sc.defaults.rr_depth == R.RR_DEPTH.default
    s = R.resolve(R.PSSMLT, {"chains": 8}, sc.defaults.options)   # API over scene over default
    assert (s.chains, s.p_large, s.mis, s.step_s1) == (8, 0.5, True, R.PSSMLT.setting("step_s1").default)
    with pytest.raises(SceneError, match='unknown property "chains"'):
        load_string(_xml('<integrator type="path"><integer name="chains" value="32"/></integrator>'))
    with pytest.raises(SceneError, match='"p_large": must be in \\[0, 1\\]'):
        load_string(_xml('<integrator type="pssmlt"><float name="p_large" value="2"/></integrator>'))


def test_cli_flags_come_from_the_declaration():
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices["render"]
    flags = {o for a in sub._actions for o in a.option_strings}
    for spec in R.INTEGRATORS.values():
        for s in spec.settings:
            if s.cli_flag:
                assert s.cli_flag in flags, s.name
                if s.type is bool:
                    assert "--no-" + s.cli_flag[2:] in flags


def test_stats_are_declared(device, tmp_path):
    for name, kw in (("path", {}), ("pssmlt", dict(chains=16, bootstrap=256))):
        res = mltcl.render(TINY, integrator=name, spp=1, device=device, return_result=True, **kw)
        spec = R.INTEGRATORS[name]
        declared = {s.name for s in spec.all_stats} | {s.name for s in spec.settings}
        assert set(res.stats) <= declared
        assert {s.name for s in spec.all_stats} <= set(res.stats), name
    with pytest.raises(AssertionError, match="undeclared statistics: typo"):
        R.check_stats(R.PATH, {"typo": 1})


def test_a_new_integrator_is_one_registry_entry(monkeypatch, tmp_path, capsys):
    # an integrator that runs the path tracer, with one setting and one statistic of its own
    spec = R.IntegratorSpec("echo", "test integrator", "mltcl.integrators.path:run_path",
                            R.COMMON + (R.Setting("gain", float, 1.0, "a gain", minimum=0.0, open_minimum=True,
                                                  must="a positive number", metavar="G"),
                                        R.Setting("label", str, None, "a name", metavar="TEXT")),
                            stats=R.PATH.stats)
    monkeypatch.setitem(R.INTEGRATORS, "echo", spec)
    out = tmp_path / "e.exr"
    assert main(["render", *TINY_ARGS, "--integrator", "echo", "--gain", "2.5", "--label", "x",
                 "-o", str(out), "--stats"]) == 0
    _, meta = read_image_with_meta(str(out))
    assert float(meta["gain"]) == 2.5 and meta["label"] == "x" and meta["integrator"] == "echo"
    assert json.loads((tmp_path / "e.exr.json").read_text())["gain"] == 2.5
    assert main(["render", *TINY_ARGS, "--gain", "2", "-o", str(out)]) == 1
    assert "--gain: only for --integrator echo" in capsys.readouterr().err
    sc = load_string(_xml('<integrator type="echo"><float name="gain" value="3"/>'
                          '<string name="label" value="y"/></integrator>'))
    assert (R.resolve(spec, {}, sc.defaults.options).gain, sc.defaults.options["label"]) == (3.0, "y")
    with pytest.raises(ParameterError, match="gain must be a positive number"):
        R.resolve(spec, {"gain": -1.0}, {})


def test_readme_lists_every_setting():
    readme = open(os.path.join(HERE, "..", "..", "README.md"), encoding="utf-8").read()
    table = readme.split("## Integrator settings", 1)[1].split("### Adding an integrator", 1)[0]
    for spec in R.INTEGRATORS.values():
        for s in spec.settings:
            assert f"`{s.name}`" in table, f"README.md, Integrator settings: no row for {s.name}"
            if s.cli_flag:
                assert f"`{s.cli_flag}`" in table, f"README.md, Integrator settings: no flag {s.cli_flag}"
