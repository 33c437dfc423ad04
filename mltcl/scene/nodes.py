"""The element tree both scene front ends produce, and errors that point into it.

The XML reader (``xml_reader.py``) turns every element into a :class:`Node`; the dict
form (``dict_form.py``) builds the same nodes from a Python dict, with ``tag="_py"`` for
a property whose value is already a Python object. Builders only ever see nodes, so one
set of builders serves both forms.

Every node remembers the file and 1-based line it came from (line 0 for the dict form).
:func:`scene_error` turns a node into a :class:`~mltcl.errors.SceneError` whose message
starts with that file:line and quotes the offending source line when it is known.
"""
from __future__ import annotations

import os
from typing import Dict, List

from ..errors import SceneError
from .types import Loc

#: tag of a dict-form property: its value is the Python object in ``Node.py``
PY_VALUE_TAG = "_py"


class Node:
    """One XML element (or a dict entry) with where it came from."""
    __slots__ = ("tag", "attrs", "children", "file", "line", "py", "legacy")

    def __init__(self, tag, attrs, file, line, py=None):
        self.tag = tag
        self.attrs = dict(attrs)
        self.children: List[Node] = []
        self.file = file
        self.line = line
        self.py = py  # dict form: the Python value of a property
        self.legacy = False  # read from a Mitsuba 0.5/0.6 file (upgrade.py)

    @property
    def loc(self) -> Loc:
        return Loc(self.file, self.line)

    @property
    def what(self) -> str:
        """How errors name this plugin: ``bsdf "floor" (roughconductor)``."""
        t = self.attrs.get("type", "?")
        i = self.attrs.get("id") or self.attrs.get("name")
        return f'{self.tag} "{i}" ({t})' if i else f"{self.tag} ({t})"

    def path_of(self, filename: str) -> str:
        """A filename property resolved against the directory of the file this node is in
        (as given for absolute names and for nodes of a string or dict, ``<...>``)."""
        if os.path.isabs(filename) or self.file.startswith("<"):
            return filename
        return os.path.join(os.path.dirname(self.file), filename)


# The text of every file read so far, by path: error messages quote the culprit line.
_SOURCE_LINES: Dict[str, List[str]] = {}


def remember_source(file: str, data) -> None:
    """Keep the lines of ``file`` for excerpts. ``data`` is what the parser reads: bytes,
    or any bytes-like object expat accepts (a memoryview has no ``decode``: its errors
    then come without an excerpt)."""
    try:
        _SOURCE_LINES[file] = data.decode("utf-8", errors="replace").splitlines()
    except AttributeError:
        pass


def _excerpt(file, line):
    lines = _SOURCE_LINES.get(file)
    if lines and 0 < line <= len(lines):
        return lines[line - 1]
    return None


def scene_error(node_or_loc, msg: str) -> SceneError:
    """A SceneError located at a node (or a Loc), quoting its source line when known."""
    loc = node_or_loc.loc if isinstance(node_or_loc, Node) else node_or_loc
    return SceneError(msg, loc=loc, excerpt=_excerpt(loc.file, loc.line))
