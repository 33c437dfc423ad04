"""``<integrator>``: which integrator renders the scene by default, and its depths.

The values land in ``Scene.defaults`` (:class:`~mltcl.scene.types.RenderDefaults`,
which also holds their defaults); the render call and the CLI may override them.
"""
from __future__ import annotations

from .registry import builder


@builder("integrator", "path", "bdpt", "pssmlt", "mlt", props=("max_depth", "rr_depth", "hide_emitters"))
def build_integrator(ld, node, p):
    d = ld.scene.defaults
    d.integrator = node.attrs["type"]
    d.max_depth = p.int("max_depth", d.max_depth, minimum=-1)
    d.rr_depth = p.int("rr_depth", d.rr_depth, minimum=1)
    d.hide_emitters = p.bool("hide_emitters", d.hide_emitters)
    p.check()
