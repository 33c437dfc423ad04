"""The package's imports point one way.

Every ``import`` / ``from ... import`` of mltcl/, at module level and inside functions (read
with ast, nothing imported), is an edge from the importing module to the mltcl module it
names (``from package import name`` names the submodule when there is one). The tests fail on

* an import cycle, function-level imports included, so that no local import can hide one;
* an import from a layer into a higher one (LAYERS, lowest first: a module imports only
  modules of its own layer or of lower ones);
* a function-local import of an mltcl module (an optional third-party package, e.g.
  distributed, matplotlib, pyoidn, mitsuba, may still be imported where it is used), except
  in ENGINE_MODULES, the Metropolis engine files being restructured for issue 22;
* an import of one integrator module by another (integrator modules: those of the run
  functions of the SPECs the registry collects; issue 22: integrators are siblings, what they share lives
  in modules below them, e.g. mltcl/integrators/passes.py, normalisation.py, chain_setup.py).
"""
from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set, Tuple

import pytest

import mltcl
from mltcl.integrators import registry
from mltcl.scene import integrator_settings
from mltcl.scene.types import RenderDefaults

PACKAGE = Path(mltcl.__file__).resolve().parent

#: layers, lowest first: (name, module-name prefixes). A prefix names a module and, for a
#: package, everything in it.
LAYERS: Tuple[Tuple[str, Tuple[str, ...]], ...] = (
    ("base", ("mltcl.errors", "mltcl.stats", "mltcl.signals", "mltcl.progress")),
    ("images", ("mltcl.tonemap", "mltcl.imageio", "mltcl.metrics", "mltcl.notebook", "mltcl.plots",
                "mltcl.diagnostics", "mltcl.denoise")),
    ("device", ("mltcl.device",)),
    ("accel", ("mltcl.accel",)),
    ("scene", ("mltcl.scene",)),
    ("film", ("mltcl.film",)),
    ("compiled scene", ("mltcl.compile", "mltcl.memory", "mltcl.checkpoint", "mltcl.render_context", "mltcl.phases")),
    ("integrators", ("mltcl.integrators", "mltcl.cluster", "mltcl.cluster_mlt")),
    ("render", ("mltcl.render", "mltcl.aov", "mltcl.toy")),
    ("front ends", ("mltcl.cli_extras", "mltcl.cli", "mltcl.__main__", "mltcl")),
)

#: the Metropolis engine's modules (issue 22, being restructured): their function-local
#: imports are left to that work
ENGINE_MODULES = frozenset(f"mltcl.integrators.{m}" for m in ("primary_sample", "mlt", "pssmlt", "mmlt", "mlt_multi",
                                                              "units")) | {"mltcl.cluster_mlt"}

class Import:
    """One import edge: where (file:line), whether inside a function, what it names."""

    def __init__(self, source: str, target: str, path: Path, line: int, local: bool):
        self.source, self.target, self.path, self.line, self.local = source, target, path, line, local

    def __repr__(self) -> str:
        where = "function-level" if self.local else "module-level"
        return f"{self.path.relative_to(PACKAGE.parent)}:{self.line}: {self.source} -> {self.target} ({where})"


def _modules() -> Dict[str, Path]:
    out = {}
    for p in sorted(PACKAGE.rglob("*.py")):
        parts = list(p.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = p
    return out


MODULES = _modules()


def _targets(module: str, is_package: bool, node) -> List[str]:
    """The mltcl modules an import statement names."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        if node.level:
            base = module.split(".")[:len(module.split(".")) - node.level + (1 if is_package else 0)]
            base_name = ".".join(base + ([node.module] if node.module else []))
        else:
            base_name = node.module
        names = [f"{base_name}.{a.name}" if f"{base_name}.{a.name}" in MODULES else base_name
                 for a in node.names]
    return [n for n in dict.fromkeys(names) if n == "mltcl" or n.startswith("mltcl.")]


def _imports() -> List[Import]:
    out = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))

        def visit(node, local: bool):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    for t in _targets(module, path.name == "__init__.py", child):
                        out.append(Import(module, t, path, child.lineno, local))
                visit(child, local or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

        visit(tree, False)
    return out


IMPORTS = _imports()


def _layer(module: str) -> int:
    best, rank = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, rank = len(p), i
    if rank is None:
        raise AssertionError(f"module {module} is in no layer: add it to LAYERS in {__file__}")
    return rank


def test_every_import_is_resolved():
    unknown = [i for i in IMPORTS if i.target not in MODULES]
    assert not unknown, f"imports of modules that do not exist: {unknown}"


def _cycles(graph: Dict[str, Set[str]]) -> List[List[str]]:
    """The strongly connected components of more than one module (Tarjan, iteratively)."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    cycles: List[List[str]] = []
    for root in graph:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        work = [(root, iter(sorted(graph[root])))]
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    cycles.append(sorted(comp))
    return cycles


def test_no_import_cycle():
    graph: Dict[str, Set[str]] = {m: set() for m in MODULES}
    for i in IMPORTS:
        if i.target != i.source:
            graph[i.source].add(i.target)
    cycles = _cycles(graph)
    edges = [i for i in IMPORTS if any(i.source in c and i.target in c for c in cycles)]
    assert not cycles, f"import cycles {cycles}, through: " + "; ".join(map(repr, edges))


def test_layers_point_down():
    up = [i for i in IMPORTS if _layer(i.target) > _layer(i.source)]
    assert not up, "imports into a higher layer (LAYERS in tests/unit/test_layers.py): " + \
        "; ".join(f"{i!r} [{LAYERS[_layer(i.source)][0]} -> {LAYERS[_layer(i.target)][0]}]" for i in up)


def test_lower_layers_never_import_higher_ones():
    """REVIEW.md's own statement of the rule, independent of the exact order in LAYERS."""
    lower = ("mltcl.scene", "mltcl.accel", "mltcl.device", "mltcl.film", "mltcl.imageio")
    higher = ("mltcl.integrators", "mltcl.render", "mltcl.cli", "mltcl.cluster", "mltcl.cluster_mlt")

    def within(m, prefixes):
        return any(m == p or m.startswith(p + ".") for p in prefixes)

    bad = [i for i in IMPORTS if within(i.source, lower) and within(i.target, higher)]
    assert not bad, "; ".join(map(repr, bad))


def test_no_function_local_mltcl_import():
    local = [i for i in IMPORTS if i.local and i.source not in ENGINE_MODULES]
    assert not local, "import these at module level: " + "; ".join(map(repr, local))


def _integrator_imports() -> Set[Tuple[str, str]]:
    modules = {spec.run.__module__ for spec in registry.INTEGRATORS.values()}
    assert modules <= set(MODULES), modules - set(MODULES)
    return {(i.source, i.target) for i in IMPORTS if i.source in modules and i.target in modules
            and i.source != i.target}


def test_integrators_are_siblings():
    """Issue 22: no integrator module imports another."""
    assert not _integrator_imports(), "an integrator module imports another (issue 22: integrators are siblings): " \
        f"{sorted(_integrator_imports())}"


def test_the_walker_and_the_cycle_finder():
    """Relative and function-level imports resolve; a cycle through a local import is found."""
    tree = ast.parse("from .registry import Builder\n\ndef f():\n    from ..integrators import registry\n")
    assert _targets("mltcl.scene.x", False, tree.body[0]) == ["mltcl.scene.registry"]
    assert _targets("mltcl.scene.x", False, tree.body[1].body[0]) == ["mltcl.integrators.registry"]
    assert _targets("mltcl.scene", True, tree.body[0]) == ["mltcl.scene.registry"]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []
    assert _layer("mltcl.integrators.registry") > _layer("mltcl.scene.types")


def test_the_scene_layer_reads_the_registry_settings():
    """The table the registry hands the scene layer is the registry's, live."""
    assert integrator_settings.types() == tuple(registry.INTEGRATORS)
    assert RenderDefaults(integrator="mmlt").setting("p_large") == registry.INTEGRATORS["mmlt"].setting("p_large").default != \
        registry.INTEGRATORS["pssmlt"].setting("p_large").default
    assert RenderDefaults(integrator="not-declared").rr_depth == registry.INTEGRATORS["path"].setting("rr_depth").default
    assert [s.name for s in integrator_settings.xml_settings("bdpt")] == \
        [s.name for s in registry.INTEGRATORS["bdpt"].settings if s.xml]


def _private_uses(root: Path) -> List[str]:
    """``from mltcl... import _name`` and ``module._name`` (module an imported mltcl module) in
    the Python files under root: a private name used outside its module."""
    out = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        modules = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("mltcl")):
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        out.append(f"{path}:{node.lineno}: imports {a.name}")
                    modules.add(a.asname or a.name)
            elif isinstance(node, ast.Import):
                modules.update(a.asname or a.name.split(".")[0] for a in node.names if a.name.startswith("mltcl"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__") \
                    and isinstance(node.value, ast.Name) and node.value.id in modules:
                out.append(f"{path}:{node.lineno}: uses {node.value.id}.{node.attr}")
    return out


def test_no_private_name_is_used_across_modules():
    """Issue 22: a name another module (a test, a benchmark) needs is public."""
    root = PACKAGE.parent
    uses = [u for d in (PACKAGE, root / "tests", root / "bench") for u in _private_uses(d)]
    assert not uses, "private names used outside their module: " + "; ".join(uses)
