"""The integrator registry: it collects the ``SPEC`` (mltcl/integrators/spec.py
IntegratorSpec) that each integrator module declares beside its run function, and gives
everything else its view of them:

* ``mltcl.render(**kw)``: :func:`get` (the keywords, defaults and checks: spec.py resolve);
* the ``<integrator type=...>`` element of a scene: importing this module hands the scene
  layer's table (mltcl/scene/integrator_settings.py) every integrator's settings, so that
  the scene layer imports no integrator code;
* ``mltcl render`` flags (:func:`add_cli_arguments` / :func:`cli_options`, mltcl/cli.py),
  their help with each integrator's default;
* the README's settings table (:func:`settings_table`; ``python -m mltcl.integrators``
  writes it into README.md, tests/unit/test_registry.py checks it is current).

Adding an integrator: a module ``mltcl/integrators/<name>.py`` with its run function and a
module-level ``SPEC = IntegratorSpec(...)``; the registry finds it (every module of this
package is looked at). See docs/developers.md, "Adding an integrator".
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
from pathlib import Path
from typing import Any, Dict, Iterable, List, Sequence, Tuple

from mltcl import integrators as _package
from mltcl.errors import ParameterError
from mltcl.integrators.spec import COMMON, IntegratorSpec, Setting
from mltcl.scene import integrator_settings

#: the integrator a RenderDefaults naming no declared one takes its defaults from
FALLBACK = "path"


def collect() -> Dict[str, IntegratorSpec]:
    """name -> SPEC of every module of the package mltcl.integrators that declares one, in
    (rank, name) order."""
    specs: List[IntegratorSpec] = []
    for m in pkgutil.iter_modules(_package.__path__, _package.__name__ + "."):
        if m.name != __name__ and not m.name.rpartition(".")[2].startswith("_"):
            spec = getattr(importlib.import_module(m.name), "SPEC", None)
            if isinstance(spec, IntegratorSpec):
                specs.append(spec)
    out: Dict[str, IntegratorSpec] = {}
    for spec in sorted(specs, key=lambda s: (s.rank, s.name)):
        if spec.name in out:
            raise AssertionError(f"two integrators named {spec.name!r}")
        out[spec.name] = spec
    return out


#: name -> spec, one entry per integrator module
INTEGRATORS: Dict[str, IntegratorSpec] = collect()
integrator_settings.declare(lambda: {name: spec.settings for name, spec in INTEGRATORS.items()},
                            fallback=FALLBACK)


# ============================================================================ queries
def get(name: str, from_scene: bool = False) -> IntegratorSpec:
    if name not in INTEGRATORS:
        where = (f" (the scene's <integrator type=\"{name}\">; override with --integrator or integrator=)"
                 if from_scene else "")
        raise ParameterError(f"integrator {name!r} is not available{where}; "
                             f"available: {', '.join(sorted(INTEGRATORS))}")
    return INTEGRATORS[name]


# ============================================================================ CLI
def cli_settings(with_common: bool = False, flagged: bool = True) -> List[Tuple[Setting, List[str]]]:
    """(setting, integrators declaring it) for every non-common setting (with_common: every
    setting) with a flag (flagged False: with or without), in registry order; a setting
    several integrators share appears once."""
    out: Dict[str, Tuple[Setting, List[str]]] = {}
    for spec in INTEGRATORS.values():
        for s in spec.settings if with_common else spec.own_settings:
            if flagged and s.cli_flag is None:
                continue
            if s.name in out:
                if out[s.name][0].type is not s.type:
                    raise AssertionError(f"setting {s.name!r} has different types in {out[s.name][1]} and {spec.name}")
                out[s.name][1].append(spec.name)
            else:
                out[s.name] = (s, [spec.name])
    return list(out.values())


def per_owner(texts: Sequence[tuple], sep: str) -> str:
    """One text when every owner's (owner, text) agrees, else each distinct text once after
    the owners that share it, in the owners' order ("path, bdpt: a; mlt: b" with sep ": ")."""
    groups: dict = {}
    for o, t in texts:
        groups.setdefault(t, []).append(o)
    if len(groups) == 1:
        return texts[0][1]
    return "; ".join(f"{', '.join(os)}{sep}{t}" for t, os in groups.items())


def default_text(name: str, owners: Sequence[str]) -> str:
    """Setting ``name``'s default in words across the integrators ``owners``: one text when
    they agree, else each one's ("pssmlt 0.3; mmlt 0.1")."""
    return per_owner([(o, INTEGRATORS[o].setting(name).default_text) for o in owners], " ")


def flag_help(s: Setting, owners: Sequence[str]) -> str:
    """The CLI help of setting ``s``: its help, then its default (each owner's)."""
    return f"{s.help} (default: {default_text(s.name, owners)})"


def _add_flag(p, s: Setting, help: str) -> None:
    help = help.replace("%", "%%")      # argparse %-formats help texts ("10% of" is no format)
    if s.type is bool:
        p.add_argument(s.cli_flag, dest=s.name, action="store_true", default=None, help=help)
        p.add_argument("--no-" + s.cli_flag[2:], dest=s.name, action="store_false", help="do not")
    else:
        p.add_argument(s.cli_flag, dest=s.name, type=s.parse_cli, default=None, metavar=s.metavar, help=help)


def add_common_cli_arguments(p: argparse.ArgumentParser, names: Sequence[str]) -> None:
    """The flags of the COMMON settings ``names`` (in that order), into parser ``p``."""
    groups: Dict[str, Any] = {}
    for n in names:
        s = next(c for c in COMMON if c.name == n)
        target = p
        if s.exclusive:
            if s.exclusive not in groups:
                groups[s.exclusive] = p.add_mutually_exclusive_group()
            target = groups[s.exclusive]
        _add_flag(target, s, flag_help(s, list(INTEGRATORS)))


def add_integrator_cli_arguments(p: argparse.ArgumentParser) -> None:
    """One argument group per integrator with the flags of its own settings."""
    groups: Dict[str, Any] = {}
    for s, owners in cli_settings():
        g = groups.get(owners[0])
        if g is None:
            g = groups[owners[0]] = p.add_argument_group(
                f"{owners[0]} options (passed to the integrator only when given)")
        _add_flag(g, s, flag_help(s, owners) + (f" ({', '.join(owners)})" if len(owners) > 1 else ""))


def cli_options(args: argparse.Namespace) -> Dict[str, Any]:
    """Integrator-specific options the user gave on the command line."""
    return {s.name: getattr(args, s.name) for s, _ in cli_settings() if getattr(args, s.name, None) is not None}


def reject_foreign_options(name: str, options: Iterable[str]) -> None:
    """A flag of another integrator given for ``name``: a ParameterError naming the flags."""
    spec = INTEGRATORS.get(name)
    mine = {s.name for s in spec.settings} if spec else set()
    foreign = [o for o in options if o not in mine]
    if not foreign:
        return
    owners = sorted({i for s, ow in cli_settings() if s.name in foreign for i in ow})
    flags = ", ".join(_flag_text(next(s for s, _ in cli_settings() if s.name == o)) for o in foreign)
    raise ParameterError(f"{flags}: only for --integrator {' or '.join(owners)} "
                         f"(the {name} integrator has no such options)")


def _flag_text(s: Setting) -> str:
    return f"{s.cli_flag}/--no-{s.cli_flag[2:]}" if s.type is bool else s.cli_flag


# ============================================================================ README
README = Path(__file__).resolve().parents[2] / "README.md"
TABLE_BEGIN = "<!-- settings table: generated from the integrators' SPECs by python -m mltcl.integrators -->"
TABLE_END = "<!-- end of the generated settings table -->"


def _meaning(s: Setting, owners: Sequence[str]) -> str:
    kind = "bool" if s.type is bool else s.must or "a string"
    where = " (not in a scene file)" if not s.xml else " (scene file and Python only)" if s.cli_flag is None else ""
    text = per_owner([(o, INTEGRATORS[o].setting(s.name).help) for o in owners], ": ")
    return f"{kind}: {text}{where}"


def settings_table() -> str:
    """The README's table of every integrator's settings (one row per setting name)."""
    rows = ["| setting | integrators | default | range and meaning | flag |", "|---|---|---|---|---|"]
    everyone = set(INTEGRATORS)
    for s, owners in cli_settings(with_common=True, flagged=False):
        who = "all" if set(owners) == everyone else ", ".join(owners)
        flag = f"`{_flag_text(s)}`".replace("/", "` / `") if s.cli_flag else "none"
        rows.append(f"| `{s.name}` | {who} | {default_text(s.name, owners)} | {_meaning(s, owners)} | {flag} |")
    return "\n".join(rows)


def readme_table(text: str) -> str:
    """The generated table as it stands in README text ``text`` ("" without the markers)."""
    if TABLE_BEGIN not in text or TABLE_END not in text:
        return ""
    return text.split(TABLE_BEGIN, 1)[1].split(TABLE_END, 1)[0].strip("\n")


def write_readme(path: Path = README) -> bool:
    """Put the current settings_table() between the markers of README ``path``; whether it changed."""
    text = path.read_text(encoding="utf-8")
    old = readme_table(text)
    if TABLE_BEGIN not in text:
        raise SystemExit(f"{path}: no line {TABLE_BEGIN!r} to put the settings table after")
    new = text.replace(f"{TABLE_BEGIN}\n{old}\n{TABLE_END}", f"{TABLE_BEGIN}\n{settings_table()}\n{TABLE_END}")
    path.write_text(new, encoding="utf-8")
    return new != text
