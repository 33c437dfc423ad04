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
from dataclasses import dataclass
from typing import Optional

from ..errors import SceneError
from .dict_form import DICT_FILE, dict_scene_elements
from .loader import SceneLoader
from .types import Camera, Scene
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


#: bytes per triangle of a mesh file whose header does not give its triangle count (a
#: binary STL's 50; OBJ text and compressed formats need more or fewer): outline()'s guess
BYTES_PER_TRIANGLE_GUESS = 50


@dataclass
class Outline:
    """What a scene file says about the render before any shape is built."""
    integrator: Optional[str]   # the <integrator>'s type (None: none in the file)
    triangles: int              # mesh-file triangles: exact for PLY (its header), else a guess from the size
    animated: bool              # a shape with an <animation> (moving geometry: MLT_HAS_MOTION)
    pixels: int = 0             # the film's width x height
    rfilter: str = ""           # the film's reconstruction filter
    types: frozenset = frozenset()      # (tag, type) of every element with a type: ("bsdf", "diffuse"), ...
    emitter_shapes: tuple = ()          # the type of every shape holding an emitter


def outline(path, params=None) -> Outline:
    """:class:`Outline` of the XML scene at ``path`` (parsed, not built: milliseconds, so a
    render can start its kernel builds while the scene loads). Errors are the loader's."""
    top = read_scene_elements(parse_xml_file(os.fspath(path)), dict(params or {}))
    integrator = next((c.attrs.get("type") for c in top if c.tag == "integrator"), None)
    triangles, animated, types, emitter_shapes = 0, False, set(), []
    stack = [(c, False) for c in top]      # (node, inside a shape)
    while stack:
        node, in_shape = stack.pop()
        in_shape |= node.tag == "shape"
        animated |= in_shape and node.tag == "animation"
        stack.extend((c, in_shape) for c in node.children)
        if "type" in node.attrs:
            types.add((node.tag, node.attrs["type"]))
        if node.tag == "shape":
            if any(c.tag == "emitter" for c in node.children):
                emitter_shapes.append(node.attrs.get("type", ""))
            for c in node.children:
                if c.tag == "string" and c.attrs.get("name") == "filename":
                    triangles += _triangles_hint(node.path_of(c.attrs.get("value", "")))
    cam = Camera()
    film = next((f for c in top if c.tag == "sensor" for f in c.children if f.tag == "film"), None)
    size = {"width": cam.width, "height": cam.height}
    rfilter = cam.rfilter
    for c in film.children if film is not None else ():
        if c.tag == "integer" and c.attrs.get("name") in size:
            try:
                size[c.attrs["name"]] = int(c.attrs.get("value", ""))
            except ValueError:
                pass            # the loader reports it
        elif c.tag == "rfilter":
            rfilter = c.attrs.get("type", rfilter)
    return Outline(integrator, triangles, animated, size["width"] * size["height"], rfilter, frozenset(types),
                   tuple(emitter_shapes))


def _triangles_hint(path: str) -> int:
    """A mesh file's triangle count: a PLY header's face count (polygons count once), else
    its size / BYTES_PER_TRIANGLE_GUESS; 0 for a file that is not there."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
            size = os.fstat(fh.fileno()).st_size
    except OSError:
        return 0
    if head.startswith(b"ply"):
        for line in head.split(b"\n"):
            words = line.split()
            if words[:2] == [b"element", b"face"] and len(words) == 3 and words[2].isdigit():
                return int(words[2])
            if words[:1] == [b"end_header"]:
                break
    return size // BYTES_PER_TRIANGLE_GUESS
