"""Top-level scene elements (as Nodes) -> :class:`~mltcl.scene.types.Scene`.

:class:`SceneLoader` walks the elements of ``<scene>`` (from ``xml_reader`` or
``dict_form``), keeps the ids a ``<ref>`` can name, and hands every plugin element to
the builder registered for its (tag, type) (``registry.py``; the builders live in the
``build_*.py`` modules, one per plugin kind). Order of work, fixed because it decides
which error a broken scene reports first:

1. every top-level element: a known tag, ids unique and only on referenceable plugins;
2. the ``<sensor>`` (the shutter interval is needed to check shape animations);
3. the ``<integrator>`` and the plugins, in file order. A plugin with an id is built
   once, on first use: when a ``<ref>`` names it or when its turn comes.
"""
from __future__ import annotations

import warnings
from typing import Dict, List, Optional

from ..errors import SceneError, SceneWarning
from .nodes import Node, scene_error
from .props import Props
from .registry import UNSUPPORTED_ELEMENTS, builder_of, plugin_type
from .types import Bsdf, Camera, Emitter, Scene
# the builder modules register themselves on import
from . import (build_bsdf, build_emitter, build_integrator,  # noqa: F401
               build_sensor, build_shape, build_texture)

#: what <scene> may hold (default/include are gone once the XML reader has expanded them)
SCENE_CHILDREN = ("default", "include", "integrator", "sensor", "bsdf", "texture", "shape",
                  "emitter")
#: plugins that may carry an id, and so be named by a <ref>
REFERENCEABLE_TAGS = ("bsdf", "texture", "shape", "emitter")


def skip_integrator(scene: Scene, chosen: str) -> None:
    """Render ``scene`` with the integrator ``chosen`` by the caller: its unreadable
    ``<integrator>`` (``scene.integrator_error``) is skipped with a warning naming it."""
    e, scene.integrator_error = scene.integrator_error, None
    scene.defaults.integrator = chosen
    note = f'{e}\n    the scene\'s <integrator> is ignored: rendering with "{chosen}" as chosen'
    scene.ignored.append(note)
    warnings.warn(note, SceneWarning, stacklevel=3)


class SceneLoader:
    """One load: the scene being built and the bookkeeping builders share."""

    def __init__(self, top: List[Node], base_file: str, chosen_integrator: Optional[str] = None):
        self.top = top
        self.chosen_integrator = chosen_integrator  # the caller's choice (None: the scene's)
        self.scene = Scene(camera=Camera(), path=base_file)
        self.ids: Dict[str, Node] = {}
        self.made: Dict[str, object] = {}  # id -> bsdf index / Texture / emitter index / True
        self.in_progress = set()
        self.sensor_seen = None
        self.integrator_seen = None
        # shape bookkeeping (build_shape.py): names given so far, the counter behind
        # generated names, the indices of the implicit default bsdfs by their id
        self.shape_names = set()
        self.unnamed_shapes = 0
        self.default_bsdfs: Dict[str, int] = {}
        self.serialized_files: Dict[str, object] = {}   # path -> serialized.SerializedFile

    # -- building
    def build(self, node: Node, *args):
        """Build one plugin element with its registered builder."""
        b = builder_of(node)
        p = Props(node, node.what, b.props, b.nested)
        value = b.build(self, node, p, *args)
        assert p.checked, f"builder of <{b.tag} type={b.type!r}> returned without p.check()"
        for c in p.unqueried:
            note = (f'{c.loc}: {node.what}: unknown property "{c.attrs["name"]}" ignored (as Mitsuba 0.6 '
                    f'ignores an unqueried attribute, with a warning)')
            self.scene.ignored.append(note)
            warnings.warn(note, SceneWarning, stacklevel=2)
        return value

    def resolve(self, ref: Node, want: tuple):
        """(value, element) of the plugin a ``<ref id=...>`` names, which must be one of
        the tags ``want``; builds it on first use."""
        rid = ref.attrs.get("id")
        if not rid:
            raise scene_error(ref, '<ref> needs an "id" attribute')
        target = self.ids.get(rid)
        if target is None:
            known = ", ".join(sorted(self.ids)) or "none"
            raise scene_error(ref, f'unknown reference id "{rid}"; defined ids: {known}')
        if target.tag not in want:
            raise scene_error(ref, f'reference "{rid}" is a <{target.tag}>, expected '
                                   + " or ".join(f"<{w}>" for w in want))
        return self.instantiate(target), target

    def instantiate(self, node: Node):
        """Build a plugin with an id once; later calls return the same value."""
        rid = node.attrs.get("id")
        if rid in self.made:
            return self.made[rid]
        if rid in self.in_progress:
            raise scene_error(node, f'circular reference to "{rid}"')
        self.in_progress.add(rid)
        val = self.build_referenceable(node)
        self.in_progress.discard(rid)
        self.made[rid] = val
        return val

    def build_referenceable(self, node: Node):
        """Build a top-level <bsdf>/<texture>/<shape>/<emitter>; returns what a <ref>
        to it stands for: a bsdf index, the Texture, True (a shape), an emitter index."""
        if node.tag == "bsdf":
            return self.add_bsdf(self.build(node))
        if node.tag == "texture":
            return self.build(node)
        if node.tag == "shape":
            self.build(node)
            return True
        return self.add_top_emitter(node)  # the last of REFERENCEABLE_TAGS

    def ignored(self, node: Node, what: str) -> None:
        """Note that the scene gives ``what`` at ``node`` and mltcl ignores it
        (``Scene.ignored``, listed by ``mltcl info``)."""
        self.scene.ignored.append(f"{node.loc}: {what}")

    def add_bsdf(self, b: Bsdf) -> int:
        self.scene.bsdfs.append(b)
        return len(self.scene.bsdfs) - 1

    def add_emitter(self, e: Emitter) -> int:
        self.scene.emitters.append(e)
        return len(self.scene.emitters) - 1

    def add_top_emitter(self, node: Node) -> int:
        """An emitter outside any shape (area emitters belong to their shape)."""
        if plugin_type(node) == "area":
            raise scene_error(node, 'an "area" emitter must be nested inside a <shape>')
        return self.add_emitter(self.build(node))

    def build_integrator(self, node: Node):
        """The scene's ``<integrator>``. When the caller chose the integrator, one that
        cannot be read (a type mltcl lacks, a property it does not know) is skipped with a
        warning: the render does not use it. Without a choice that is the error."""
        try:
            self.build(node)
        except SceneError as e:
            self.scene.defaults.options.clear()
            self.scene.integrator_error = e
            if self.chosen_integrator is not None:
                skip_integrator(self.scene, self.chosen_integrator)

    def _register_nested_ids(self, node: Node):
        """A ``<bsdf>`` or ``<texture>`` with an id inside another plugin can be named by a
        ``<ref>`` as a top-level one can (Mitsuba registers every id it reads; published
        0.5/0.6 files refer to the BSDF inside a ``bumpmap`` or ``twosided`` this way)."""
        for c in node.children:
            rid = c.attrs.get("id")
            if c.tag in ("bsdf", "texture") and rid is not None:
                if rid in self.ids and self.ids[rid] is not c:
                    prev = self.ids[rid]
                    raise scene_error(c, f'duplicate id "{rid}" (first defined at {prev.loc})')
                self.ids[rid] = c
            self._register_nested_ids(c)

    # -- top level
    def run(self) -> Scene:
        for c in self.top:
            if c.tag in UNSUPPORTED_ELEMENTS:
                raise scene_error(c, f"{UNSUPPORTED_ELEMENTS[c.tag]} (<{c.tag}>)")
            if c.tag not in SCENE_CHILDREN:
                raise scene_error(c, f"unknown element <{c.tag}> in <scene>; supported: "
                                     + ", ".join(SCENE_CHILDREN))
            rid = c.attrs.get("id")
            if rid is not None:     # on a sensor or integrator it only names it (a <ref> to it is an error)
                if rid in self.ids:
                    prev = self.ids[rid]
                    raise scene_error(c, f'duplicate id "{rid}" (first defined at {prev.loc})')
                self.ids[rid] = c
        for c in self.top:
            self._register_nested_ids(c)
        # sensor first: the shutter interval is needed to validate animations
        for c in self.top:
            if c.tag == "sensor":
                if self.sensor_seen is not None:
                    raise scene_error(c, f"only one <sensor> is supported (first at {self.sensor_seen.loc})")
                self.sensor_seen = c
                self.scene.camera, spp = self.build(c)
                if spp is not None:
                    self.scene.defaults.spp = spp
        for c in self.top:
            if c.tag == "integrator":
                if self.integrator_seen is not None:
                    raise scene_error(c, f"only one <integrator> is supported "
                                         f"(first at {self.integrator_seen.loc})")
                self.integrator_seen = c
                self.build_integrator(c)
            elif c.tag in REFERENCEABLE_TAGS:
                if c.attrs.get("id") is not None:
                    self.instantiate(c)
                else:
                    self.build_referenceable(c)
        return self.scene
