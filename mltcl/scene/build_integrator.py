"""``<integrator>``: which integrator renders the scene by default, and the settings the
file gives it.

The properties an ``<integrator type=...>`` accepts are that integrator's declared
settings (declared in its module's SPEC with their types, ranges and defaults;
mltcl/integrators/registry.py hands them to this layer's table, integrator_settings.py); the values land in
``Scene.defaults.options``, and the render call and the CLI may override them.
"""
from __future__ import annotations

from . import integrator_settings
from .registry import Builder, builders_from


def build_integrator(ld, node, p):
    d = ld.scene.defaults
    t = node.attrs["type"]
    d.integrator = t
    read = {int: p.int, float: p.float, bool: p.bool, str: p.string}
    for s in integrator_settings.xml_settings(t):
        v = read[s.type](s.name, None)
        if v is not None:
            problem = s.problem(v)
            if problem is not None:
                raise p.error(s.name, f"{problem}, got {v}")
            d.options[s.name] = v
    p.check()


def _integrator_builders():
    return tuple(Builder("integrator", t, build_integrator, tuple(s.name for s in integrator_settings.xml_settings(t)))
                 for t in integrator_settings.types())


builders_from("integrator", _integrator_builders)
