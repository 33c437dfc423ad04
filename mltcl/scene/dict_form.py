"""Mitsuba's ``load_dict`` form -> the same :class:`Node` trees the XML reader makes.

A plugin is a dict with a ``"type"``; its tag (bsdf, shape, ...) follows from the type
(``registry.tag_of_type``). Other entries are properties (a ``_py`` node holding the
Python value, read by ``Props`` like the XML value text) or nested plugins. Colours are
``{"type": "rgb", "value": [...]}``, ``{"type": "spectrum", "value": x}`` (x a number,
three numbers or (wavelength, value) pairs), ``{"type": "blackbody", "temperature": T}``, a
list or a number; ``{"type": "ref", "id": ...}`` names a top-level plugin.
Nodes of the dict form have the location ``<dict>`` (line 0).
"""
from __future__ import annotations

from typing import List

import numpy as np

from ..errors import SceneError
from .loader import REFERENCEABLE_TAGS
from .nodes import PY_VALUE_TAG, Node
from .registry import tag_of_type
from .types import Loc

DICT_FILE = "<dict>"


def _dict_node(key, d, where, tags) -> Node:
    """Turn one dict entry into a Node (plugins recursively, values as '_py' props)."""
    loc = Loc(DICT_FILE, 0)
    if isinstance(d, dict):
        t = d.get("type")
        if not isinstance(t, str):
            raise SceneError(f'{where}: dict entry "{key}" has no "type"', loc=loc)
        if t in ("rgb", "spectrum", "blackbody"):
            keys = {"type", "temperature", "scale"} if t == "blackbody" else {"type", "value"}
            extra = set(d) - keys
            if extra:
                raise SceneError(f'{where}: "{key}" ({t}): unknown key "{sorted(extra)[0]}"', loc=loc)
            if t == "rgb":
                return Node(PY_VALUE_TAG, {"name": key}, DICT_FILE, 0, py=d.get("value"))
            return Node(t, dict(_spectrum_attrs(d, where, key, loc), name=key), DICT_FILE, 0)
        if t == "ref":
            return Node("ref", {"name": key, "id": str(d.get("id", ""))}, DICT_FILE, 0)
        tag = tags.get(t)
        if tag is None:
            raise SceneError(f'{where}: "{key}": unknown plugin type "{t}"', loc=loc)
        attrs = {"type": t, "name": key}
        if "id" in d:
            attrs["id"] = str(d["id"])
        n = Node(tag, attrs, DICT_FILE, 0)
        for k, v in d.items():
            if k in ("type", "id"):
                continue
            n.children.append(_dict_node(k, v, f"{where}.{key}", tags))
        return n
    return Node(PY_VALUE_TAG, {"name": key}, DICT_FILE, 0, py=d)


def _spectrum_attrs(d, where, key, loc) -> dict:
    """The XML attributes of a dict-form spectrum: ``value`` a number, three numbers or
    (wavelength, value) pairs; a blackbody's ``temperature`` (and ``scale``)."""
    if d["type"] == "blackbody":
        return {k: str(d[k]) for k in ("temperature", "scale") if k in d}
    v = d.get("value")
    try:
        if np.ndim(v) == 2:
            return {"value": ", ".join(f"{float(w)!r}:{float(x)!r}" for w, x in v)}
        return {"value": ", ".join(repr(float(x)) for x in np.asarray(v, np.float64).reshape(-1))}
    except (TypeError, ValueError):
        raise SceneError(f'{where}: "{key}" (spectrum): expected a number, three numbers or '
                         f'(wavelength, value) pairs, got {v!r}', loc=loc)


def dict_scene_elements(d: dict) -> List[Node]:
    """The top-level elements of a ``{"type": "scene", ...}`` dict. Top-level keys name
    their plugins: they become the ids of referenceable ones."""
    if not isinstance(d, dict) or d.get("type") != "scene":
        raise SceneError('load_dict: the top-level dict must have "type": "scene"', loc=Loc(DICT_FILE, 0))
    tags = tag_of_type()
    top = []
    for k, v in d.items():
        if k == "type":
            continue
        if not isinstance(v, dict):
            raise SceneError(f'load_dict: top-level entry "{k}" must be a plugin dict', loc=Loc(DICT_FILE, 0))
        n = _dict_node(k, v, "scene", tags)
        if n.tag in REFERENCEABLE_TAGS:
            n.attrs.setdefault("id", k)
        n.attrs.pop("name", None)
        top.append(n)
    return top
