"""The settings each integrator type takes in a scene file: a table the scene layer reads and
the integrator registry provides.

The scene layer imports no integrator code. mltcl/integrators/registry.py, which collects
every integrator's settings (name, type, allowed values, default; declared once, in its
module's SPEC), hands this module a function giving them (:func:`declare`) when it is imported (``import mltcl``
imports it). build_integrator.py reads the properties of ``<integrator type=t>`` by t's
entry, and RenderDefaults (types.py) takes the defaults of the settings a scene file leaves
out from it.
"""
from __future__ import annotations

from typing import Any, Callable, Mapping, Optional, Sequence, Tuple

SettingsTable = Mapping[str, Sequence[Any]]

_table: Optional[Callable[[], SettingsTable]] = None
_fallback = ""


def declare(table: Callable[[], SettingsTable], fallback: str) -> None:
    """Let ``table()`` give, at every lookup, integrator type -> its settings, each with
    ``name``, ``type`` (int, float, bool or str), ``default``, ``xml`` (whether it is an
    ``<integrator>`` property) and ``problem(value)`` (None, or what the value must be), as
    mltcl.integrators.spec.Setting has them. ``fallback``: the type whose defaults a
    RenderDefaults naming no declared type takes."""
    global _table, _fallback
    if fallback not in table():
        raise ValueError(f"fallback integrator {fallback!r} is not among {sorted(table())}")
    _table, _fallback = table, fallback


def _settings() -> SettingsTable:
    if _table is None:
        raise LookupError("no integrator settings declared: mltcl.integrators.registry declares them when "
                          "imported")
    return _table()


def types() -> Tuple[str, ...]:
    """The declared integrator types, in declaration order."""
    return tuple(_settings())


def xml_settings(integrator: str) -> Tuple[Any, ...]:
    """The ``<integrator type=integrator>`` properties."""
    return tuple(s for s in _settings()[integrator] if s.xml)


def default(integrator: str, name: str) -> Any:
    """The declared default of setting ``name`` of ``integrator`` (of the fallback type's
    for an undeclared one)."""
    table = _settings()
    for s in table.get(integrator, table[_fallback]):
        if s.name == name:
            return s.default
    raise KeyError(name)
