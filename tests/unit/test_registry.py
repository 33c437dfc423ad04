"""Integrators declare their settings and statistics once, in their module's SPEC
(mltcl/integrators/spec.py), which mltcl/integrators/registry.py collects; the API, the CLI
flags and their help, the XML <integrator> properties, the image header and the README's
settings table all follow from that declaration, and a new integrator is one module."""
import json
import os
import sys

import pytest

import mltcl
from mltcl import integrators as integrators_package
from mltcl.cli import build_parser, main
from mltcl.errors import ParameterError, SceneError
from mltcl.integrators import registry as R, spec as S
from mltcl.imageio import read_image_with_meta
from mltcl.scene.mitsuba_xml import load_string

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")
TINY_ARGS = [TINY, "--spp", "1", "-D", "res=8", "-q"]


def _load(text: str):
    """The scene of ``text``; its unreadable <integrator> raised, as render(scene) raises it."""
    sc = load_string(text)
    if sc.integrator_error is not None:
        raise sc.integrator_error
    return sc


def _xml(integrator: str) -> str:
    return f"""<scene version="3.0.0">{integrator}
      <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
        <integer name="height" value="4"/></film></sensor></scene>"""


def test_declarations_are_consistent():
    for spec in R.INTEGRATORS.values():
        names = [s.name for s in spec.settings]
        assert len(names) == len(set(names)), spec.name
        assert set(S.COMMON) <= set(spec.settings)
        for s in spec.settings:
            assert s.default is None or s.check(s.default) == s.default, (spec.name, s.name)
            assert s.help and (s.type is bool or s.must), (spec.name, s.name)
            assert "default" not in s.help, f"{spec.name}.{s.name}: say the default in default_words or chosen"
        stats = [st.name for st in spec.all_stats]
        assert len(stats) == len(set(stats)), spec.name
        settings = spec.settings_class()()
        assert all(getattr(settings, s.name) == s.default for s in spec.settings)


def test_one_check_for_max_depth_zero(capsys):
    # the API, the scene file and the command line reject max_depth = 0 alike
    with pytest.raises(ParameterError, match="max_depth must be an integer >= 1, or -1"):
        S.resolve(R.get("path"), {"max_depth": 0}, {})
    with pytest.raises(SceneError, match='"max_depth": must be an integer >= 1, or -1 for unbounded'):
        _load(_xml('<integrator type="path"><integer name="max_depth" value="0"/></integrator>'))
    assert main(["render", *TINY_ARGS, "--max-depth", "0", "-o", "never-written.exr"]) == 2
    assert "--max-depth" in capsys.readouterr().err


def test_scene_integrator_properties_come_from_the_declaration():
    sc = load_string(_xml('<integrator type="pssmlt"><float name="p_large" value="0.5"/>'
                          '<integer name="chains" value="32"/><boolean name="mis" value="true"/></integrator>'))
    assert sc.defaults.options == {"p_large": 0.5, "chains": 32, "mis": True}
    assert sc.defaults.max_depth == S.MAX_DEPTH.default and sc.defaults.rr_depth == S.RR_DEPTH.default
    s = S.resolve(R.get("pssmlt"), {"chains": 8}, sc.defaults.options)   # API over scene over default
    assert (s.chains, s.p_large, s.mis, s.step_s1) == (8, 0.5, True, R.get("pssmlt").setting("step_s1").default)
    with pytest.raises(SceneError, match='unknown property "chains"'):
        _load(_xml('<integrator type="path"><integer name="chains" value="32"/></integrator>'))
    with pytest.raises(SceneError, match='"p_large": must be in \\[0, 1\\]'):
        _load(_xml('<integrator type="pssmlt"><float name="p_large" value="2"/></integrator>'))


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
        S.check_stats(R.get("path"), {"typo": 1})


class _Device:
    def __init__(self, is_gpu):
        self.is_gpu = is_gpu


def test_chosen_defaults_are_resolved_by_the_spec():
    # chains and bootstrap not given: the spec's rules, from the device and the chains chosen
    for name, cpu, per_chain, least in (("pssmlt", 4096, 16, 1 << 17), ("mmlt", 16384, 8, 1 << 17),
                                        ("mlt", 8192, 64, 1 << 18)):
        spec = R.get(name)
        for gpu, chains in ((False, cpu), (True, 65536)):
            c = spec.choose(spec.settings_class()(), _Device(gpu))
            assert (c.chains, c.bootstrap) == (chains, max(per_chain * chains, least)), (name, gpu)
        c = spec.choose(spec.settings_class()(chains=100), _Device(False))
        assert (c.chains, c.bootstrap) == (100, least)
        c = spec.choose(spec.settings_class()(chains=5, bootstrap=7), _Device(True))
        assert (c.chains, c.bootstrap) == (5, 7)
    # the help says each integrator's default
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices["render"]
    chains = next(a for a in sub._actions if "--chains" in a.option_strings).help
    assert "pssmlt 4096 on a CPU, 65536 on a GPU; mmlt 16384 on a CPU" in chains
    p_large = next(a for a in sub._actions if "--p-large" in a.option_strings).help
    assert "default: pssmlt 0.3; mmlt 0.1" in p_large


def test_a_new_integrator_is_one_module(monkeypatch, tmp_path, capsys):
    # an integrator that runs the path tracer, with one setting and one statistic of its own,
    # declared by one module of the package alone: the registry finds its SPEC
    (tmp_path / "echo_integrator.py").write_text(
        "from mltcl.integrators.path import SPEC as PATH, run_path\n"
        "from mltcl.integrators.spec import COMMON, IntegratorSpec, Setting\n"
        "SPEC = IntegratorSpec('echo', 'test integrator', run_path, COMMON + (\n"
        "    Setting('gain', float, 1.0, 'a gain', minimum=0.0, open_minimum=True, must='a positive number',\n"
        "            metavar='G'),\n"
        "    Setting('label', str, None, 'a name', metavar='TEXT')), stats=PATH.stats)\n")
    monkeypatch.setattr(integrators_package, "__path__", list(integrators_package.__path__) + [str(tmp_path)])
    try:
        found = R.collect()
    finally:
        sys.modules.pop("mltcl.integrators.echo_integrator", None)
    assert list(found) == list(R.INTEGRATORS) + ["echo"]
    spec = found["echo"]
    monkeypatch.setattr(R, "INTEGRATORS", found)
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
    assert (S.resolve(spec, {}, sc.defaults.options).gain, sc.defaults.options["label"]) == (3.0, "y")
    with pytest.raises(ParameterError, match="gain must be a positive number"):
        S.resolve(spec, {"gain": -1.0}, {})
    assert "| `gain` | echo | 1 | a positive number: a gain | `--gain` |" in R.settings_table()


def test_readme_settings_table_is_the_generated_one():
    readme = open(os.path.join(HERE, "..", "..", "README.md"), encoding="utf-8").read()
    table = R.readme_table(readme)
    assert table, f"README.md: no settings table between {R.TABLE_BEGIN!r} and {R.TABLE_END!r}"
    assert table == R.settings_table(), \
        "README.md's settings table is not the specs' one: run python -m mltcl.integrators"
    for spec in R.INTEGRATORS.values():
        for s in spec.settings:
            assert f"| `{s.name}` |" in table, s.name
