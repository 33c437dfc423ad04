"""Mitsuba 3 XML -> the flat list of top-level scene elements, as :class:`Node` trees.

What happens here, in order (:func:`read_scene_elements`):

1. expat parses the file; every element keeps its file and line (``nodes.Node``);
2. the root must be ``<scene version="2.x|3.x">`` (an included file may omit ``version``);
   a Mitsuba 0.5/0.6 file (``version="0.6.0"``) is upgraded in memory as Mitsuba 3 does
   (``upgrade.py``), each file by its own version;
3. ``<include filename="..."/>`` is replaced by the children of the included file (its
   nodes keep their own file:line), ``<default name value/>`` gives a ``$name`` a value
   unless the caller passed one;
4. ``$name`` in any attribute is replaced by its value; an unknown name is an error.

Nothing here knows what a bsdf or a shape is: that is the builders' job (``loader.py``).
"""
from __future__ import annotations

import os
import re
from typing import Dict, List, Optional
from xml.parsers import expat

import numpy as np

from ..errors import SceneError
from .nodes import Node, remember_source, scene_error
from .types import Loc
from .upgrade import UPGRADED_MINOR_VERSIONS, parse_version, upgrade_tree

#: scene format versions read here (Mitsuba 2 and 3 XML share the syntax; 0.5 and 0.6 are
#: upgraded first)
SUPPORTED_MAJOR_VERSIONS = (2, 3)
#: deeper nesting than this is taken for an include cycle
MAX_INCLUDE_DEPTH = 32
_SUPPORTED_TEXT = ", ".join([f"0.{minor}.x" for minor in UPGRADED_MINOR_VERSIONS]
                            + [f"{major}.x" for major in SUPPORTED_MAJOR_VERSIONS])  # "0.4.x, 0.5.x, 0.6.x, 2.x, 3.x"

_PARAM_RE = re.compile(r"\$([A-Za-z_][A-Za-z0-9_]*)")


def parse_xml_text(data, file: str) -> Node:
    """Parse one XML document (bytes) named ``file`` into a Node tree."""
    remember_source(file, data)
    p = expat.ParserCreate()
    stack: List[Node] = []
    root: List[Node] = []

    def start(tag, attrs):
        n = Node(tag, attrs, file, p.CurrentLineNumber)
        if stack:
            stack[-1].children.append(n)
        else:
            root.append(n)
        stack.append(n)

    def end(tag):
        stack.pop()

    p.StartElementHandler = start
    p.EndElementHandler = end
    try:
        p.Parse(data, True)
    except expat.ExpatError as e:
        raise scene_error(Loc(file, e.lineno), f"malformed XML: {expat.ErrorString(e.code)} "
                                               f"(column {e.offset + 1})")
    return root[0]


def parse_xml_file(path: str, from_node: Optional[Node] = None) -> Node:
    """Parse a scene file, or a file that ``from_node`` (an ``<include>``) names."""
    if not os.path.isfile(path):
        if from_node is not None:
            raise scene_error(from_node, f'included file not found: "{path}"')
        raise SceneError(f'scene file not found: "{path}"', loc=Loc(path, 0))
    with open(path, "rb") as fh:
        data = fh.read()
    return parse_xml_text(data, path)


def _check_version(root: Node, required=True):
    """Check the root element and its version; a 0.5/0.6 tree is upgraded in place."""
    if root.tag != "scene":
        raise scene_error(root, f'root element must be <scene>, found <{root.tag}>')
    ver = root.attrs.get("version")
    if ver is None:
        if required:
            raise scene_error(root, '<scene> has no "version" attribute; supported: ' + _SUPPORTED_TEXT)
        return
    try:
        major = int(ver.strip().split(".")[0])
    except ValueError:
        raise scene_error(root, f'bad scene version "{ver}"; supported: {_SUPPORTED_TEXT}')
    if major == 0:
        version = parse_version(root, ver.strip())
        if version[1] in UPGRADED_MINOR_VERSIONS:
            upgrade_tree(root, version)
            return
        if version[1] < min(UPGRADED_MINOR_VERSIONS):
            raise scene_error(root, f'unsupported scene version "{ver}" (the Mitsuba 0.3 format, which '
                                    'Mitsuba 0.6 upgrades on loading); supported: ' + _SUPPORTED_TEXT)
    if major not in SUPPORTED_MAJOR_VERSIONS:
        raise scene_error(root, f'unsupported scene version "{ver}" (Mitsuba {major}.x format); '
                                f'supported: {_SUPPORTED_TEXT} (Mitsuba 3 XML; 0.4-0.6 upgraded as Mitsuba 3 does)')


def _expand(root: Node, params: Dict[str, str], overrides: set, depth=0) -> List[Node]:
    """Splice <include>s, collect <default>s; returns the flat top-level children."""
    if depth > MAX_INCLUDE_DEPTH:
        raise scene_error(root, "include nesting too deep (recursive include?)")
    out = []
    for c in root.children:
        if c.tag == "default":
            _default(c, params, overrides)
        elif c.tag == "include":
            fn = c.attrs.get("filename")
            if not fn:
                raise scene_error(c, '<include> needs a "filename" attribute')
            fn = _substitute(fn, params, c)
            path = fn if os.path.isabs(fn) else os.path.join(os.path.dirname(c.file), fn)
            sub = parse_xml_file(path, c)
            _check_version(sub, required=False)
            out.extend(_expand(sub, params, overrides, depth + 1))
        else:
            _nested_defaults(c, params, overrides)
            out.append(c)
    return out


def _default(c: Node, params, overrides) -> None:
    """``<default name value/>``: the value of ``$name`` unless the caller or an earlier
    default gave one."""
    name, value = c.attrs.get("name"), c.attrs.get("value")
    if not name or value is None:
        raise scene_error(c, '<default> needs "name" and "value" attributes')
    extra = set(c.attrs) - {"name", "value"}
    if extra:
        raise scene_error(c, f'<default>: unknown attribute "{sorted(extra)[0]}"')
    if name not in overrides and name not in params:
        params[name] = value


def _nested_defaults(node: Node, params, overrides) -> None:
    """The ``<default>``s inside an element (Mitsuba allows them in any element), in file
    order; they leave the tree."""
    for c in list(node.children):
        if c.tag == "default":
            _default(c, params, overrides)
            node.children.remove(c)
        else:
            _nested_defaults(c, params, overrides)


def _substitute(s: str, params, node):
    """``s`` with every ``$name`` replaced by its value."""
    def rep(m):
        k = m.group(1)
        if k not in params:
            raise scene_error(node, f'parameter "${k}" has no value: add <default name="{k}" '
                                    f'value="..."/> or pass {k}=... when loading')
        return str(params[k])
    return _PARAM_RE.sub(rep, s) if "$" in s else s


def _substitute_tree(node: Node, params):
    for k, v in node.attrs.items():
        if isinstance(v, str) and "$" in v:
            node.attrs[k] = _substitute(v, params, node)
    for c in node.children:
        _substitute_tree(c, params)


def _param_strings(params) -> Dict[str, str]:
    """Caller-given ``$name`` values as the strings XML would hold (True -> "true",
    a sequence -> "x, y, z")."""
    out = {}
    for k, v in params.items():
        if isinstance(v, bool):
            out[k] = "true" if v else "false"
        elif isinstance(v, (list, tuple, np.ndarray)):
            out[k] = ", ".join(repr(float(x)) for x in np.asarray(v).reshape(-1))
        else:
            out[k] = str(v)
    return out


def read_scene_elements(root: Node, params) -> List[Node]:
    """The top-level elements of a parsed scene, includes spliced in and ``$name``s
    replaced (``params`` override the file's ``<default>``s)."""
    _check_version(root)
    params = _param_strings(params)
    overrides = set(params)
    top = _expand(root, params, overrides)
    for c in top:
        _substitute_tree(c, params)
    return top
