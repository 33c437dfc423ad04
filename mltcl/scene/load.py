"""The scene loading entry points (re-exported by ``mltcl.scene``).

``load_xml(path, **params) -> Scene``   read a Mitsuba XML file (``$name`` overrides).
``load_string(text, path='<string>', **params) -> Scene``   same, from a string.
``load_dict(d) -> Scene``   Mitsuba-style nested dict (``{"type": "scene", ...}``).
``load_scene(path_or_dict, **params) -> Scene``   dispatches on the argument type.

Every problem raises :class:`mltcl.errors.SceneError` with the file:line of the culprit
element (the included file's own line for errors inside an ``<include>``d file).

The pipeline: ``xml_reader`` (or ``dict_form``) -> top-level ``Node``s -> ``loader``,
which hands each plugin to its builder (``build_*.py``, registered in ``registry``).
"""
from __future__ import annotations

import os

from ..errors import SceneError
from .dict_form import DICT_FILE, dict_scene_elements
from .loader import SceneLoader
from .types import Scene
from .xml_reader import parse_xml_file, parse_xml_text, read_scene_elements


def load_xml(path, **params) -> Scene:
    """Read a Mitsuba 3 XML scene; keyword arguments override ``<default>`` values. An
    ``<integrator>`` mltcl cannot read is an error here (:func:`load_scene` keeps it for the
    render, which may choose another integrator)."""
    return _strict(_load_xml(path, params, None))


def _strict(scene: Scene) -> Scene:
    if scene.integrator_error is not None:
        raise scene.integrator_error
    return scene


def _load_xml(path, params, chosen_integrator) -> Scene:
    path = os.fspath(path)
    root = parse_xml_file(path)
    return SceneLoader(read_scene_elements(root, params), path, chosen_integrator).run()


def load_string(text: str, path: str = "<string>", **params) -> Scene:
    """Read a Mitsuba XML scene from a string (relative filenames resolve against the
    directory of ``path``)."""
    data = text.encode("utf-8") if isinstance(text, str) else text
    root = parse_xml_text(data, path)
    return _strict(SceneLoader(read_scene_elements(root, params), path).run())


def load_dict(d: dict) -> Scene:
    """Mitsuba ``load_dict``-style scene description -> Scene.

    Top-level keys name plugins (they become their ids); nested dicts with a "type" are
    nested plugins; ``{"type": "ref", "id": ...}`` references a top-level plugin; colours
    are ``{"type": "rgb", "value": [...]}``, a list or a number; ``to_world`` a 4x4 array.
    """
    return SceneLoader(dict_scene_elements(d), DICT_FILE).run()


def load_scene(src, **params) -> Scene:
    """Load a scene from an XML path (with ``$name`` overrides) or a dict."""
    return load_scene_to_render(src, params, None)


def load_scene_to_render(src, params=None, integrator=None) -> Scene:
    """:func:`load_scene` for a render with the integrator the caller chose (None: the
    scene's). With a choice, the scene's ``<integrator>`` only gives settings: one mltcl
    does not have (sppm, vcm, ...), or one whose properties it does not know, is skipped
    with a :class:`~mltcl.errors.SceneWarning` naming it (and its file:line). Without one,
    such an ``<integrator>`` is kept as ``Scene.integrator_error``: ``render(scene)`` raises
    it, ``render(scene, integrator=NAME)`` skips it with the warning."""
    params = dict(params or {})
    if isinstance(src, dict):
        if params:
            raise SceneError("load_scene: parameters are only supported for XML files")
        return SceneLoader(dict_scene_elements(src), DICT_FILE, integrator).run()
    scene = _load_xml(src, params, integrator)
    scene.params = params     # the $name values it was loaded with (a checkpoint loads it again)
    return scene
