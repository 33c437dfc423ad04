"""Scene loading: Mitsuba 3 XML subset and the dict form -> ``mltcl.scene.types.Scene``.

Modules, in the order a scene passes through them:

``xml_reader``  XML -> Node trees: includes, defaults, ``$param`` substitution, file:line
``dict_form``   the ``load_dict`` form -> the same Node trees
``nodes``       the Node and ``scene_error`` (errors with file:line and the source line)
``loader``      top-level elements, ids and ``<ref>``s; hands plugins to their builders
``registry``    builders registered by (tag, type), each declaring the properties it reads
``props``       typed property access; undeclared properties are errors
``values``      number lists, 3-vectors, transforms (``look_at``)
``tables``      named IORs and conductors
``images``      bitmap/envmap pixels in linear RGB
``integrator_settings``  the integrators' settings, handed down by mltcl/integrators/registry.py
``build_integrator``, ``build_sensor`` (film, rfilter, sampler), ``build_texture``,
``build_bsdf``, ``build_emitter``, ``build_shape``: one module per plugin kind
``shapes``      object-space shape geometry, mesh files, transforms
``types``       the host Scene dataclasses
``load``        the entry points below
"""
from .load import load_dict, load_scene, load_string, load_xml  # noqa: F401
from .types import (Bsdf, Camera, Emitter, Loc, Mesh, RenderDefaults, Scene,  # noqa: F401
                    Sphere, Texture)
