"""Mitsuba 3 XML scene reader (a documented subset) and the ``load_dict`` form.

Public API
----------
``load_xml(path, **params) -> Scene``   read a Mitsuba XML file (``$name`` overrides).
``load_string(text, path='<string>', **params) -> Scene``   same, from a string.
``load_dict(d) -> Scene``   Mitsuba-style nested dict (``{"type": "scene", ...}``).
``load_scene(path_or_dict, **params) -> Scene``   dispatches on the argument type.

Every problem raises :class:`mltcl.errors.SceneError` with the file:line of the culprit
element (the included file's own line for errors inside an ``<include>``d file).
"""
from __future__ import annotations

import math
import os
import re
from typing import Dict, List, Optional
from xml.parsers import expat

import numpy as np

from ..errors import SceneError
from ..integrators import registry as integrator_registry
from . import shapes as S
from .types import (Bsdf, Camera, Emitter, Loc, Mesh, Scene, Sphere,
                    Texture)

# ----------------------------------------------------------------------------- tables
# Mitsuba's named dielectric IORs (src/render/ior.h).
IOR_TABLE = {
    "vacuum": 1.0, "helium": 1.000036, "hydrogen": 1.000132, "air": 1.000277,
    "carbon dioxide": 1.00045, "water": 1.3330, "acetone": 1.36, "ethanol": 1.361,
    "carbon tetrachloride": 1.461, "glycerol": 1.4729, "benzene": 1.501,
    "silicone oil": 1.52045, "bromine": 1.661, "water ice": 1.31, "fused quartz": 1.458,
    "pyrex": 1.470, "acrylic glass": 1.49, "polypropylene": 1.49, "bk7": 1.5046,
    "sodium chloride": 1.544, "amber": 1.55, "pet": 1.5750, "diamond": 2.419,
}

# Conductor (eta, k) as linear RGB. Mitsuba 3's rgb variants integrate the spectral
# tables of data/ior/*.spd against the sRGB matching curves at load time; these are the
# well-known RGB integrations of the same (Mitsuba) spectral data (as shipped e.g. by
# Tungsten's ComplexIorData) -- not bit-identical to Mitsuba's own conversion.
CONDUCTOR_TABLE = {
    "none": ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),  # perfect mirror (Fresnel = 1)
    "Ag": ((0.1552646489, 0.1167232965, 0.1383806959), (4.8283433224, 3.1222459278, 2.1469504455)),
    "Al": ((1.6574599595, 0.8803689579, 0.5212287346), (9.2238691996, 6.2695232477, 4.8370012281)),
    "Au": ((0.1431189557, 0.3749570432, 1.4424785571), (3.9831604247, 2.3857207478, 1.6032152899)),
    "Cr": ((4.3696828663, 2.9167024892, 1.6547005413), (5.2064337956, 4.2313645277, 3.7549467933)),
    "Cu": ((0.2004376970, 0.9240334304, 1.1022119527), (3.9129485033, 2.4528477015, 2.1421879552)),
    "Hg": ((2.3989314904, 1.4400254917, 0.9095512090), (6.3276269444, 4.3719414152, 3.4217899270)),
}

PROP_TAGS = ("float", "integer", "boolean", "string", "rgb", "spectrum", "point", "vector",
             "transform", "animation")
PLUGIN_TAGS = ("bsdf", "emitter", "texture", "ref", "film", "sampler", "rfilter", "shape",
               "sensor", "integrator")
SCENE_CHILDREN = ("default", "include", "integrator", "sensor", "bsdf", "texture", "shape",
                  "emitter")
SHAPE_TYPES = ("obj", "ply", "stl", "off", "glb", "gltf", "rectangle", "cube", "disk", "sphere")
MESH_FILE_TYPES = ("obj", "ply", "stl", "off", "glb", "gltf")
BSDF_TYPES = ("diffuse", "dielectric", "conductor", "roughconductor", "plastic", "twosided")
EMITTER_TYPES = ("area", "point", "constant", "envmap")
TEXTURE_TYPES = ("bitmap", "checkerboard")
SENSOR_TYPES = ("perspective", "thinlens")
SAMPLER_TYPES = ("independent", "stratified", "multijitter", "orthogonal", "ldsampler")
RFILTER_TYPES = ("box", "tent", "gaussian")
INTEGRATOR_TYPES = integrator_registry.xml_types()
TRANSFORM_OPS = ("translate", "rotate", "scale", "matrix", "lookat")

_PARAM_RE = re.compile(r"\$([A-Za-z_][A-Za-z0-9_]*)")
_SPLIT_RE = re.compile(r"[,\s]+")


# ----------------------------------------------------------------------------- nodes
class Node:
    """One XML element (or a dict entry) with where it came from."""
    __slots__ = ("tag", "attrs", "children", "file", "line", "py")

    def __init__(self, tag, attrs, file, line, py=None):
        self.tag = tag
        self.attrs = dict(attrs)
        self.children: List[Node] = []
        self.file = file
        self.line = line
        self.py = py  # dict form: the Python value of a property

    @property
    def loc(self) -> Loc:
        return Loc(self.file, self.line)


_SOURCE_LINES: Dict[str, List[str]] = {}


def _excerpt(file, line):
    lines = _SOURCE_LINES.get(file)
    if lines and 0 < line <= len(lines):
        return lines[line - 1]
    return None


def _err(node_or_loc, msg):
    if isinstance(node_or_loc, Node):
        loc = node_or_loc.loc
    else:
        loc = node_or_loc
    return SceneError(msg, loc=loc, excerpt=_excerpt(loc.file, loc.line))


def _parse_xml_text(data: bytes, file: str) -> Node:
    try:
        _SOURCE_LINES[file] = data.decode("utf-8", errors="replace").splitlines()
    except Exception:
        pass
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
        raise _err(Loc(file, e.lineno), f"malformed XML: {expat.ErrorString(e.code)} "
                                        f"(column {e.offset + 1})")
    return root[0]


def _parse_xml_file(path: str, from_node: Optional[Node] = None) -> Node:
    if not os.path.isfile(path):
        if from_node is not None:
            raise _err(from_node, f'included file not found: "{path}"')
        raise SceneError(f'scene file not found: "{path}"', loc=Loc(path, 0))
    with open(path, "rb") as fh:
        data = fh.read()
    return _parse_xml_text(data, path)


def _check_version(root: Node, required=True):
    if root.tag != "scene":
        raise _err(root, f'root element must be <scene>, found <{root.tag}>')
    ver = root.attrs.get("version")
    if ver is None:
        if required:
            raise _err(root, '<scene> has no "version" attribute; supported: 2.x, 3.x')
        return
    try:
        major = int(ver.strip().split(".")[0])
    except ValueError:
        raise _err(root, f'bad scene version "{ver}"; supported: 2.x, 3.x')
    if major not in (2, 3):
        raise _err(root, f'unsupported scene version "{ver}" (Mitsuba {major}.x format); '
                         f'supported: 2.x, 3.x (Mitsuba 3 XML)')


def _expand(root: Node, params: Dict[str, str], overrides: set, depth=0) -> List[Node]:
    """Splice <include>s, collect <default>s; returns the flat top-level children."""
    if depth > 32:
        raise _err(root, "include nesting too deep (recursive include?)")
    out = []
    for c in root.children:
        if c.tag == "default":
            name, value = c.attrs.get("name"), c.attrs.get("value")
            if not name or value is None:
                raise _err(c, '<default> needs "name" and "value" attributes')
            extra = set(c.attrs) - {"name", "value"}
            if extra:
                raise _err(c, f'<default>: unknown attribute "{sorted(extra)[0]}"')
            if name not in overrides and name not in params:
                params[name] = value
        elif c.tag == "include":
            fn = c.attrs.get("filename")
            if not fn:
                raise _err(c, '<include> needs a "filename" attribute')
            fn = _subst_str(fn, params, c)
            path = fn if os.path.isabs(fn) else os.path.join(os.path.dirname(c.file), fn)
            sub = _parse_xml_file(path, c)
            _check_version(sub, required=False)
            out.extend(_expand(sub, params, overrides, depth + 1))
        else:
            out.append(c)
    return out


def _subst_str(s: str, params, node):
    def rep(m):
        k = m.group(1)
        if k not in params:
            raise _err(node, f'parameter "${k}" has no value: add <default name="{k}" '
                             f'value="..."/> or pass {k}=... when loading')
        return str(params[k])
    return _PARAM_RE.sub(rep, s) if "$" in s else s


def _subst_tree(node: Node, params):
    for k, v in node.attrs.items():
        if isinstance(v, str) and "$" in v:
            node.attrs[k] = _subst_str(v, params, node)
    for c in node.children:
        _subst_tree(c, params)


# ----------------------------------------------------------------------------- values
def _floats(node, s, what):
    try:
        vals = [float(x) for x in _SPLIT_RE.split(s.strip()) if x != ""]
    except ValueError:
        raise _err(node, f'{what}: cannot parse "{s}" as numbers')
    for v in vals:
        if not math.isfinite(v):
            raise _err(node, f'{what}: value "{s}" is not finite (NaN/inf)')
    return vals


def _attr(node, key, what):
    v = node.attrs.get(key)
    if v is None:
        raise _err(node, f'{what}: <{node.tag}> needs a "{key}" attribute')
    return v


def _vec3_attrs(node, what, default=0.0, allow_uniform=False):
    """x/y/z attributes or value="x, y, z" (or one value if allow_uniform)."""
    if "value" in node.attrs:
        vals = _floats(node, node.attrs["value"], what)
        if len(vals) == 1 and allow_uniform:
            vals = vals * 3
        if len(vals) != 3:
            raise _err(node, f'{what}: expected 3 values, got "{node.attrs["value"]}"')
        return np.array(vals, dtype=np.float64)
    out = []
    for k in "xyz":
        if k in node.attrs:
            out.append(_floats(node, node.attrs[k], f"{what} {k}")[0])
        else:
            out.append(default)
    return np.array(out, dtype=np.float64)


def _rotate(axis, angle_deg):
    a = np.asarray(axis, dtype=np.float64)
    n = np.linalg.norm(a)
    a = a / n
    t = math.radians(angle_deg)
    c, s = math.cos(t), math.sin(t)
    x, y, z = a
    R = np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                  [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                  [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])
    M = np.eye(4)
    M[:3, :3] = R
    return M


def look_at(origin, target, up):
    """Mitsuba's look_at: columns (left, up', dir, origin)."""
    origin, target, up = (np.asarray(x, dtype=np.float64) for x in (origin, target, up))
    d = target - origin
    if np.linalg.norm(d) == 0:
        return None
    d = d / np.linalg.norm(d)
    left = np.cross(up, d)
    if np.linalg.norm(left) < 1e-12:
        return None
    left /= np.linalg.norm(left)
    new_up = np.cross(d, left)
    M = np.eye(4)
    M[:3, 0], M[:3, 1], M[:3, 2], M[:3, 3] = left, new_up, d, origin
    return M


def _parse_transform_ops(node: Node, what) -> np.ndarray:
    M = np.eye(4)
    for op in node.children:
        w = f"{what}: <{op.tag}>"
        if op.tag == "translate":
            T = np.eye(4)
            T[:3, 3] = _vec3_attrs(op, w)
        elif op.tag == "scale":
            T = np.eye(4)
            T[:3, :3] = np.diag(_vec3_attrs(op, w, default=1.0, allow_uniform=True))
        elif op.tag == "rotate":
            ang = op.attrs.get("angle")
            if ang is None:
                raise _err(op, f'{w} needs an "angle" attribute (degrees)')
            axis = _vec3_attrs(op, w)
            if np.linalg.norm(axis) == 0:
                raise _err(op, f"{w}: rotation axis is zero (give x, y, z or value)")
            T = _rotate(axis, _floats(op, ang, w + " angle")[0])
        elif op.tag == "matrix":
            vals = _floats(op, _attr(op, "value", w), w)
            if len(vals) == 16:
                T = np.array(vals, dtype=np.float64).reshape(4, 4)
            elif len(vals) == 9:
                T = np.eye(4)
                T[:3, :3] = np.array(vals).reshape(3, 3)
            else:
                raise _err(op, f"{w}: expected 16 (or 9) values, got {len(vals)}")
        elif op.tag == "lookat":
            o = _floats(op, _attr(op, "origin", w), w + " origin")
            t = _floats(op, _attr(op, "target", w), w + " target")
            u = _floats(op, op.attrs.get("up", "0, 1, 0"), w + " up")
            if len(o) != 3 or len(t) != 3 or len(u) != 3:
                raise _err(op, f"{w}: origin, target and up need 3 values each")
            T = look_at(o, t, u)
            if T is None:
                raise _err(op, f"{w}: degenerate (origin == target or up parallel to the view direction)")
        else:
            raise _err(op, f'{what}: unknown transform operation <{op.tag}>; supported: '
                           + ", ".join(TRANSFORM_OPS))
        M = T @ M
    if not np.all(np.isfinite(M)):
        raise _err(node, f"{what}: transform is not finite")
    return M


def _py_matrix(node, v, what):
    try:
        M = np.asarray(v, dtype=np.float64)
    except Exception:
        M = None
    if M is None or M.shape not in ((4, 4), (3, 3)):
        if hasattr(v, "matrix"):  # mitsuba ScalarTransform4f
            return _py_matrix(node, np.asarray(v.matrix), what)
        raise _err(node, f"{what}: expected a 4x4 matrix")
    if M.shape == (3, 3):
        T = np.eye(4)
        T[:3, :3] = M
        M = T
    if not np.all(np.isfinite(M)):
        raise _err(node, f"{what}: matrix is not finite")
    return M


# ----------------------------------------------------------------------------- properties
class Props:
    """Properties and nested plugins of one plugin element; tracks which were read."""

    def __init__(self, node: Node, what: str):
        self.node = node
        self.what = what
        self.props: Dict[str, Node] = {}
        self.nested: List[Node] = []
        for c in node.children:
            if c.tag in PROP_TAGS or c.tag == "_py" or (c.tag in ("texture", "ref") and c.attrs.get("name")):
                name = c.attrs.get("name")
                if not name:
                    raise _err(c, f'{what}: <{c.tag}> needs a "name" attribute')
                if name in self.props:
                    raise _err(c, f'{what}: property "{name}" given twice')
                self.props[name] = c
            elif c.tag in PLUGIN_TAGS:
                self.nested.append(c)
            else:
                raise _err(c, f'{what}: unknown element <{c.tag}>; supported: '
                              + ", ".join(PROP_TAGS + PLUGIN_TAGS))

    def has(self, name):
        return name in self.props

    def node_of(self, name):
        return self.props.get(name, self.node)

    def check(self, known, nested_ok=()):
        for name, c in self.props.items():
            if name not in known:
                raise _err(c, f'{self.what}: unknown property "{name}"; known properties: '
                              + ", ".join(sorted(known)))
        for c in self.nested:
            if c.tag not in nested_ok:
                ok = ", ".join(f"<{t}>" for t in nested_ok) if nested_ok else "none"
                raise _err(c, f"{self.what}: unexpected nested <{c.tag}>; allowed here: {ok}")

    def _expect(self, c, tags):
        if c.tag not in tags and c.tag != "_py":
            raise _err(c, f'{self.what}: property "{c.attrs["name"]}" must be '
                          + " or ".join(f"<{t}>" for t in tags) + f", found <{c.tag}>")

    def _bad(self, c, msg):
        return _err(c, f'{self.what}: property "{c.attrs["name"]}": {msg}')

    def float(self, name, default, minimum=None, positive=False):
        c = self.props.get(name)
        if c is None:
            return default
        self._expect(c, ("float", "integer"))
        if c.tag == "_py":
            if isinstance(c.py, bool) or not isinstance(c.py, (int, float, np.floating, np.integer)):
                raise self._bad(c, f"expected a number, got {c.py!r}")
            v = float(c.py)
        else:
            s = _attr(c, "value", self.what)
            try:
                v = float(s)
            except ValueError:
                raise self._bad(c, f'cannot parse "{s}" as a number')
        if not math.isfinite(v):
            raise self._bad(c, f"value {v} is not finite (NaN/inf)")
        if positive and not v > 0:
            raise self._bad(c, f"must be > 0, got {v}")
        if minimum is not None and v < minimum:
            raise self._bad(c, f"must be >= {minimum}, got {v}")
        return v

    def int(self, name, default, minimum=None):
        c = self.props.get(name)
        if c is None:
            return default
        self._expect(c, ("integer",))
        if c.tag == "_py":
            if isinstance(c.py, bool) or not isinstance(c.py, (int, np.integer)):
                raise self._bad(c, f"expected an integer, got {c.py!r}")
            v = int(c.py)
        else:
            s = _attr(c, "value", self.what)
            try:
                v = int(s)
            except ValueError:
                raise self._bad(c, f'cannot parse "{s}" as an integer')
        if minimum is not None and v < minimum:
            raise self._bad(c, f"must be >= {minimum}, got {v}")
        return v

    def bool(self, name, default):
        c = self.props.get(name)
        if c is None:
            return default
        self._expect(c, ("boolean",))
        if c.tag == "_py":
            if not isinstance(c.py, (bool, np.bool_)):
                raise self._bad(c, f"expected a boolean, got {c.py!r}")
            return bool(c.py)
        s = _attr(c, "value", self.what).strip().lower()
        if s in ("true", "1", "yes"):
            return True
        if s in ("false", "0", "no"):
            return False
        raise self._bad(c, f'expected "true" or "false", got "{s}"')

    def string(self, name, default, choices=None):
        c = self.props.get(name)
        if c is None:
            return default
        self._expect(c, ("string",))
        if c.tag == "_py":
            if not isinstance(c.py, str):
                raise self._bad(c, f"expected a string, got {c.py!r}")
            v = c.py
        else:
            v = _attr(c, "value", self.what)
        if choices is not None and v not in choices:
            raise self._bad(c, f'"{v}" is not supported; supported: ' + ", ".join(choices))
        return v

    def point(self, name, default):
        c = self.props.get(name)
        if c is None:
            return None if default is None else np.array(default, dtype=np.float64)
        self._expect(c, ("point", "vector"))
        if c.tag == "_py":
            v = np.asarray(c.py, dtype=np.float64).reshape(-1)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise self._bad(c, f"expected 3 finite numbers, got {c.py!r}")
            return v
        return _vec3_attrs(c, f'{self.what}: property "{name}"')

    def color(self, name, default, nonneg=True):
        """rgb / float / uniform spectrum -> (3,) array."""
        c = self.props.get(name)
        if c is None:
            return None if default is None else np.array(
                [default] * 3 if np.isscalar(default) else default, dtype=np.float64)
        return self._color_node(c, nonneg)

    def _color_node(self, c, nonneg):
        name = c.attrs["name"]
        if c.tag == "_py":
            v = c.py
            if isinstance(v, dict):
                raise self._bad(c, f"expected a colour, got {v!r}")
            arr = np.asarray(v, dtype=np.float64).reshape(-1)
            if arr.size == 1:
                arr = np.repeat(arr, 3)
            if arr.shape != (3,):
                raise self._bad(c, f"expected 1 or 3 numbers, got {v!r}")
        elif c.tag in ("rgb", "float"):
            s = _attr(c, "value", self.what)
            vals = _floats(c, s, f'{self.what}: property "{name}"')
            if len(vals) == 1:
                vals = vals * 3
            if len(vals) != 3:
                raise self._bad(c, f'<{c.tag}> needs 1 or 3 values, got "{s}"')
            arr = np.array(vals, dtype=np.float64)
        elif c.tag == "spectrum":
            s = _attr(c, "value", self.what)
            if ":" in s or "filename" in c.attrs:
                raise self._bad(c, f'only a uniform <spectrum value="x"/> is supported, got "{s}"')
            vals = _floats(c, s, f'{self.what}: property "{name}"')
            if len(vals) != 1:
                raise self._bad(c, f'only a uniform <spectrum value="x"/> is supported, got "{s}"')
            arr = np.array(vals * 3, dtype=np.float64)
        else:
            raise self._bad(c, f"expected <rgb>, <float> or <spectrum>, found <{c.tag}>")
        if not np.all(np.isfinite(arr)):
            raise self._bad(c, f"value {arr.tolist()} is not finite (NaN/inf)")
        if nonneg and np.any(arr < 0):
            raise self._bad(c, f"must be >= 0, got {arr.tolist()}")
        return arr

    def transform(self, name):
        c = self.props.get(name)
        if c is None:
            return None
        if c.tag == "animation":
            raise self._bad(c, "<animation> is only supported for a shape's to_world")
        self._expect(c, ("transform",))
        if c.tag == "_py":
            return _py_matrix(c, c.py, f'{self.what}: property "{name}"')
        return _parse_transform_ops(c, f'{self.what}: transform "{name}"')


# ----------------------------------------------------------------------------- loader
class _Loader:
    def __init__(self, top: List[Node], base_file: str):
        self.top = top
        self.base_file = base_file
        self.scene = Scene(camera=Camera(), path=base_file)
        self.ids: Dict[str, Node] = {}
        self.made: Dict[str, object] = {}  # id -> bsdf index / Texture / emitter index / True
        self.in_progress = set()
        self.default_bsdf: Optional[int] = None
        self.default_emitter_bsdf: Optional[int] = None
        self.animated = []  # (node, t0, t1)
        self.sensor_seen = None
        self.integrator_seen = None
        self.unnamed = 0
        self.shape_names = set()

    # -- helpers
    def what(self, node):
        t = node.attrs.get("type", "?")
        i = node.attrs.get("id") or node.attrs.get("name")
        return f'{node.tag} "{i}" ({t})' if i else f"{node.tag} ({t})"

    def type_of(self, node, allowed):
        t = node.attrs.get("type")
        if t is None:
            raise _err(node, f'<{node.tag}> needs a "type" attribute; supported: ' + ", ".join(allowed))
        if t not in allowed:
            extra = ""
            if node.tag == "bsdf" and t == "thindielectric":
                extra = " (thindielectric is not supported)"
            if node.tag == "integrator" and t == "volpath":
                extra = " (volumetric path tracing is not supported)"
            raise _err(node, f'unsupported {node.tag} type "{t}"{extra}; supported: ' + ", ".join(allowed))
        return t

    def resolve(self, ref: Node, want: tuple):
        rid = ref.attrs.get("id")
        if not rid:
            raise _err(ref, '<ref> needs an "id" attribute')
        target = self.ids.get(rid)
        if target is None:
            known = ", ".join(sorted(self.ids)) or "none"
            raise _err(ref, f'unknown reference id "{rid}"; defined ids: {known}')
        if target.tag not in want:
            raise _err(ref, f'reference "{rid}" is a <{target.tag}>, expected '
                            + " or ".join(f"<{w}>" for w in want))
        return self.instantiate(target), target

    def instantiate(self, node: Node):
        rid = node.attrs.get("id")
        if rid in self.made:
            return self.made[rid]
        if rid in self.in_progress:
            raise _err(node, f'circular reference to "{rid}"')
        self.in_progress.add(rid)
        if node.tag == "bsdf":
            val = self.add_bsdf(self.parse_bsdf(node))
        elif node.tag == "texture":
            val = self.parse_texture(node)
        elif node.tag == "shape":
            self.parse_shape(node)
            val = True
        elif node.tag == "emitter":
            val = self.parse_top_emitter(node)
        else:
            raise _err(node, f"<{node.tag}> cannot have an id here")
        self.in_progress.discard(rid)
        self.made[rid] = val
        return val

    def add_bsdf(self, b: Bsdf) -> int:
        self.scene.bsdfs.append(b)
        return len(self.scene.bsdfs) - 1

    def add_emitter(self, e: Emitter) -> int:
        self.scene.emitters.append(e)
        return len(self.scene.emitters) - 1

    # -- top level
    def run(self) -> Scene:
        for c in self.top:
            if c.tag not in SCENE_CHILDREN:
                raise _err(c, f"unknown element <{c.tag}> in <scene>; supported: " + ", ".join(SCENE_CHILDREN))
            rid = c.attrs.get("id")
            if rid is not None:
                if c.tag not in ("bsdf", "texture", "shape", "emitter"):
                    raise _err(c, f'"id" is not supported on <{c.tag}>')
                if rid in self.ids:
                    prev = self.ids[rid]
                    raise _err(c, f'duplicate id "{rid}" (first defined at {prev.loc})')
                self.ids[rid] = c
        # sensor first: the shutter interval is needed to validate animations
        for c in self.top:
            if c.tag == "sensor":
                if self.sensor_seen is not None:
                    raise _err(c, f"only one <sensor> is supported (first at {self.sensor_seen.loc})")
                self.sensor_seen = c
                self.scene.camera, spp = self.parse_sensor(c)
                if spp is not None:
                    self.scene.defaults.spp = spp
        for c in self.top:
            if c.tag == "integrator":
                if self.integrator_seen is not None:
                    raise _err(c, f"only one <integrator> is supported (first at {self.integrator_seen.loc})")
                self.integrator_seen = c
                self.parse_integrator(c)
            elif c.tag in ("bsdf", "texture", "shape", "emitter"):
                if c.attrs.get("id") is not None:
                    self.instantiate(c)
                elif c.tag == "shape":
                    self.parse_shape(c)
                elif c.tag == "emitter":
                    self.parse_top_emitter(c)
                elif c.tag == "bsdf":
                    self.add_bsdf(self.parse_bsdf(c))
                else:
                    self.parse_texture(c)
        return self.scene

    # -- integrator: its properties are the integrator's declared settings
    def parse_integrator(self, node):
        t = self.type_of(node, integrator_registry.xml_types())
        p = Props(node, self.what(node))
        d = self.scene.defaults
        d.integrator = t
        settings = integrator_registry.xml_settings(t)
        read = {int: p.int, float: p.float, bool: p.bool, str: p.string}
        for s in settings:
            v = read[s.type](s.name, None)
            if v is not None:
                problem = s.problem(v)
                if problem is not None:
                    raise p._bad(p.node_of(s.name), f"{problem}, got {v}")
                d.options[s.name] = v
        p.check({s.name for s in settings})

    # -- sensor
    def parse_sensor(self, node):
        t = self.type_of(node, SENSOR_TYPES)
        w = self.what(node)
        p = Props(node, w)
        cam = Camera(kind=t, loc=node.loc)
        known = {"fov", "fov_axis", "near_clip", "far_clip", "to_world", "focal_length",
                 "shutter_open", "shutter_close"}
        if t == "thinlens":
            known |= {"aperture_radius", "focus_distance"}
        if p.has("fov") and p.has("focal_length"):
            raise _err(p.props["focal_length"], f"{w}: give either fov or focal_length, not both")
        if p.has("focal_length"):
            c = p.props["focal_length"]
            s = p.string("focal_length", "50mm")
            s2 = s[:-2] if s.endswith("mm") else s
            try:
                f = float(s2)
            except ValueError:
                raise _err(c, f'{w}: focal_length "{s}" must look like "50mm"')
            if not f > 0 or not math.isfinite(f):
                raise _err(c, f'{w}: focal_length must be > 0, got "{s}"')
            cam.fov_deg = math.degrees(2 * math.atan(math.sqrt(36.0 ** 2 + 24.0 ** 2) / (2 * f)))
            cam.fov_axis = "diagonal"
            if p.has("fov_axis"):
                raise _err(p.props["fov_axis"], f"{w}: fov_axis cannot be combined with focal_length")
        else:
            cam.fov_deg = p.float("fov", cam.fov_deg, positive=True)
            if not cam.fov_deg < 180:
                raise _err(p.node_of("fov"), f"{w}: fov must be < 180 degrees, got {cam.fov_deg}")
            cam.fov_axis = p.string("fov_axis", "x", ("x", "y", "diagonal", "smaller", "larger"))
        cam.near_clip = p.float("near_clip", cam.near_clip, positive=True)
        cam.far_clip = p.float("far_clip", cam.far_clip, positive=True)
        if not cam.far_clip > cam.near_clip:
            raise _err(p.node_of("far_clip"), f"{w}: far_clip must be > near_clip")
        M = p.transform("to_world")
        if M is not None:
            cam.to_world = M
        cam.shutter_open = p.float("shutter_open", 0.0, minimum=0.0)
        cam.shutter_close = p.float("shutter_close", 0.0, minimum=0.0)
        if cam.shutter_close < cam.shutter_open:
            raise _err(p.node_of("shutter_close"), f"{w}: shutter_close must be >= shutter_open")
        if t == "thinlens":
            cam.aperture_radius = p.float("aperture_radius", 0.0, minimum=0.0)
            cam.focus_distance = p.float("focus_distance", 0.0, minimum=0.0)
        p.check(known, ("film", "sampler"))
        spp = None
        films = [c for c in p.nested if c.tag == "film"]
        samplers = [c for c in p.nested if c.tag == "sampler"]
        if len(films) > 1:
            raise _err(films[1], f"{w}: more than one <film>")
        if len(samplers) > 1:
            raise _err(samplers[1], f"{w}: more than one <sampler>")
        if films:
            self.parse_film(films[0], cam)
        if samplers:
            spp = self.parse_sampler(samplers[0])
        return cam, spp

    def parse_film(self, node, cam):
        self.type_of(node, ("hdrfilm",))
        w = self.what(node)
        p = Props(node, w)
        cam.width = p.int("width", cam.width, minimum=1)
        cam.height = p.int("height", cam.height, minimum=1)
        p.string("pixel_format", "rgb")
        p.string("component_format", "float16")
        p.string("file_format", "openexr")
        p.check({"width", "height", "pixel_format", "component_format", "file_format"}, ("rfilter",))
        rf = [c for c in p.nested if c.tag == "rfilter"]
        if len(rf) > 1:
            raise _err(rf[1], f"{w}: more than one <rfilter>")
        if rf:
            r = rf[0]
            t = self.type_of(r, RFILTER_TYPES)
            rp = Props(r, self.what(r))
            cam.rfilter = t
            if t == "tent":
                cam.rfilter_radius = rp.float("radius", 1.0, positive=True)
                rp.check({"radius"})
            elif t == "gaussian":
                cam.rfilter_stddev = rp.float("stddev", 0.5, positive=True)
                rp.check({"stddev"})
            else:
                rp.check(set())

    def parse_sampler(self, node):
        t = self.type_of(node, SAMPLER_TYPES)
        p = Props(node, self.what(node))
        spp = p.int("sample_count", 4, minimum=1)
        p.int("seed", 0)
        known = {"sample_count", "seed"}
        if t in ("stratified", "multijitter"):
            p.bool("jitter", True)
            known.add("jitter")
        if t == "orthogonal":
            p.bool("jitter", True)
            p.int("strength", 2)
            known |= {"jitter", "strength"}
        p.check(known)
        return spp

    # -- textures
    def parse_texture(self, node) -> Texture:
        t = self.type_of(node, TEXTURE_TYPES)
        w = self.what(node)
        p = Props(node, w)
        tex = Texture(kind=t, loc=node.loc)
        M = p.transform("to_uv")
        if M is not None:
            tex.to_uv = M[np.ix_([0, 1, 3], [0, 1, 3])].copy()
        if t == "checkerboard":
            tex.color0 = p.color("color0", 0.4)
            tex.color1 = p.color("color1", 0.2)
            p.check({"color0", "color1", "to_uv"})
        else:
            if not p.has("filename"):
                raise _err(node, f'{w}: needs a "filename" string property')
            fn = p.string("filename", "")
            path = self.rel_path(node, fn)
            if not os.path.isfile(path):
                raise _err(p.props["filename"], f'{w}: image file not found: "{path}"')
            tex.filter_type = p.string("filter_type", "bilinear", ("bilinear", "nearest"))
            tex.wrap_mode = p.string("wrap_mode", "repeat", ("repeat", "clamp", "mirror"))
            raw = p.bool("raw", False)
            p.check({"filename", "filter_type", "wrap_mode", "raw", "to_uv"})
            tex.data = _load_rgb_image(path, raw, p.props["filename"], w)
        return tex

    def rel_path(self, node, fn):
        if os.path.isabs(fn) or node.file.startswith("<"):
            return fn
        return os.path.join(os.path.dirname(node.file), fn)

    def reflectance(self, p: Props, name, default, nonneg=True):
        c = p.props.get(name)
        if c is None:
            return p.color(name, default)
        if c.tag == "texture":
            return self.parse_texture(c)
        if c.tag == "ref":
            val, _ = self.resolve(c, ("texture",))
            return val
        if c.tag == "_py" and isinstance(c.py, Texture):
            return c.py
        return p.color(name, default, nonneg=nonneg)

    # -- bsdfs
    def parse_bsdf(self, node) -> Bsdf:
        t = self.type_of(node, BSDF_TYPES)
        w = self.what(node)
        p = Props(node, w)
        b = Bsdf(kind=t, id=node.attrs.get("id", ""), loc=node.loc)
        if t == "twosided":
            p.check(set(), ("bsdf", "ref"))
            inner = p.nested
            if len(inner) != 1:
                raise _err(node, f"{w}: must wrap exactly one nested <bsdf> (found {len(inner)})")
            c = inner[0]
            if c.tag == "ref":
                idx, tnode = self.resolve(c, ("bsdf",))
                src = self.scene.bsdfs[idx]
            else:
                src = self.parse_bsdf(c)
            if src.twosided:
                raise _err(c, f"{w}: nested twosided bsdfs are not supported")
            import dataclasses
            out = dataclasses.replace(src, twosided=True, id=b.id, loc=node.loc)
            return out
        if t == "diffuse":
            b.reflectance = self.reflectance(p, "reflectance", 0.5)
            p.check({"reflectance"})
        elif t == "dielectric":
            b.int_ior = self.ior(p, "int_ior", "bk7")
            b.ext_ior = self.ior(p, "ext_ior", "air")
            b.specular_reflectance = self.reflectance(p, "specular_reflectance", 1.0)
            b.specular_transmittance = self.reflectance(p, "specular_transmittance", 1.0)
            p.check({"int_ior", "ext_ior", "specular_reflectance", "specular_transmittance"})
        elif t in ("conductor", "roughconductor"):
            known = {"material", "eta", "k", "specular_reflectance"}
            mat = p.string("material", "none", tuple(CONDUCTOR_TABLE))
            if (p.has("eta") or p.has("k")) and p.has("material"):
                raise _err(p.props["material"], f"{w}: give either material or eta/k, not both")
            eta, k = CONDUCTOR_TABLE[mat]
            if p.has("eta") or p.has("k"):
                eta, k = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
                if p.has("eta"):
                    eta = p.color("eta", None)
                if p.has("k"):
                    k = p.color("k", None)
            b.eta = np.array(eta, dtype=np.float64)
            b.k = np.array(k, dtype=np.float64)
            b.specular_reflectance = self.reflectance(p, "specular_reflectance", 1.0)
            if t == "roughconductor":
                known |= {"distribution", "alpha", "alpha_u", "alpha_v", "sample_visible"}
                b.distribution = p.string("distribution", "beckmann", ("beckmann", "ggx"))
                p.bool("sample_visible", True)
                if p.has("alpha_u") or p.has("alpha_v"):
                    if p.has("alpha"):
                        raise _err(p.props["alpha"], f"{w}: give alpha or alpha_u/alpha_v, not both")
                    au = p.float("alpha_u", 0.1, minimum=0.0)
                    av = p.float("alpha_v", 0.1, minimum=0.0)
                    if au != av:
                        raise _err(p.node_of("alpha_v"), f"{w}: alpha_u != alpha_v: anisotropic not supported")
                    b.alpha = au
                else:
                    b.alpha = p.float("alpha", 0.1, minimum=0.0)
            p.check(known)
        elif t == "plastic":
            b.diffuse_reflectance = self.reflectance(p, "diffuse_reflectance", 0.5)
            b.specular_reflectance = self.reflectance(p, "specular_reflectance", 1.0)
            b.int_ior = self.ior(p, "int_ior", "polypropylene")
            b.ext_ior = self.ior(p, "ext_ior", "air")
            b.nonlinear = p.bool("nonlinear", False)
            p.check({"diffuse_reflectance", "specular_reflectance", "int_ior", "ext_ior", "nonlinear"})
        return b

    def ior(self, p: Props, name, default):
        c = p.props.get(name)
        if c is None:
            return IOR_TABLE[default]
        if c.tag == "string" or (c.tag == "_py" and isinstance(c.py, str)):
            s = p.string(name, default)
            if s.lower() not in IOR_TABLE:
                raise _err(c, f'{p.what}: unknown {name} material "{s}"; known: ' + ", ".join(sorted(IOR_TABLE)))
            return IOR_TABLE[s.lower()]
        return p.float(name, IOR_TABLE[default], positive=True)

    # -- emitters
    def parse_top_emitter(self, node):
        t = self.type_of(node, EMITTER_TYPES)
        if t == "area":
            raise _err(node, 'an "area" emitter must be nested inside a <shape>')
        return self.add_emitter(self.parse_emitter(node))

    def parse_emitter(self, node) -> Emitter:
        t = self.type_of(node, EMITTER_TYPES)
        w = self.what(node)
        p = Props(node, w)
        e = Emitter(kind=t, loc=node.loc)
        if t in ("area", "constant"):
            e.radiance = p.color("radiance", 1.0)
            p.check({"radiance"})
        elif t == "point":
            e.intensity = p.color("intensity", 1.0)
            M = p.transform("to_world")
            pos = p.point("position", None)
            if pos is not None and M is not None:
                raise _err(p.props["position"], f"{w}: give position or to_world, not both")
            if pos is None:
                pos = np.zeros(3) if M is None else S.transform_points(M, np.zeros(3))
            e.position = pos
            if M is not None:
                e.to_world = M
            p.check({"intensity", "position", "to_world"})
        else:  # envmap
            if not p.has("filename"):
                raise _err(node, f'{w}: needs a "filename" string property')
            fn = p.string("filename", "")
            path = self.rel_path(node, fn)
            if not os.path.isfile(path):
                raise _err(p.props["filename"], f'{w}: image file not found: "{path}"')
            e.scale = p.float("scale", 1.0, minimum=0.0)
            M = p.transform("to_world")
            if M is not None:
                e.to_world = M
            p.check({"filename", "scale", "to_world"})
            e.data = _load_rgb_image(path, False, p.props["filename"], w)
            if np.any(~np.isfinite(e.data)) or np.any(e.data < 0):
                raise _err(p.props["filename"], f"{w}: environment map has negative or non-finite pixels")
        return e

    # -- shapes
    def parse_shape(self, node):
        t = self.type_of(node, SHAPE_TYPES)
        w = self.what(node)
        p = Props(node, w)
        name = node.attrs.get("id")
        if not name:
            self.unnamed += 1
            name = f"{t}_{self.unnamed}"
            while name in self.ids or name in self.shape_names:
                self.unnamed += 1
                name = f"{t}_{self.unnamed}"
        self.shape_names.add(name)
        known = {"to_world", "flip_normals"}
        # to_world: transform or animation
        M0 = M1 = None
        tw = p.props.get("to_world")
        if tw is not None and tw.tag == "animation":
            M0, M1 = self.parse_animation(tw, w)
        else:
            M0 = p.transform("to_world")
        flipn = p.bool("flip_normals", False)

        # bsdf / emitter among nested plugins and named refs
        bsdf_idx = None
        emitter_idx = None
        cands = list(p.nested) + [c for c in p.props.values() if c.tag == "ref"]
        for c in p.props.values():
            if c.tag == "ref":
                known.add(c.attrs["name"])
        for c in cands:
            if c.tag == "bsdf" or c.tag == "ref":
                if c.tag == "ref":
                    val, tnode = self.resolve(c, ("bsdf", "emitter"))
                    if tnode.tag == "emitter":
                        raise _err(c, f"{w}: emitters cannot be referenced; nest the <emitter> in the shape")
                    idx = val
                else:
                    idx = None
                if bsdf_idx is not None:
                    raise _err(c, f"{w}: more than one bsdf")
                bsdf_idx = idx if idx is not None else self.add_bsdf(self.parse_bsdf(c))
            elif c.tag == "emitter":
                if emitter_idx is not None:
                    raise _err(c, f"{w}: more than one emitter")
                et = self.type_of(c, EMITTER_TYPES)
                if et != "area":
                    raise _err(c, f'{w}: only "area" emitters can be attached to a shape, found "{et}"')
                emitter_idx = self.add_emitter(self.parse_emitter(c))
            else:
                raise _err(c, f"{w}: unexpected nested <{c.tag}>; allowed here: <bsdf>, <ref>, <emitter>")
        if bsdf_idx is None and emitter_idx is not None:
            # Mitsuba 3 (Shape::Shape): an emitting shape without a bsdf gets a black diffuse
            if self.default_emitter_bsdf is None:
                self.default_emitter_bsdf = self.add_bsdf(Bsdf(kind="diffuse", reflectance=np.zeros(3),
                                                               id="__default_emitter_diffuse"))
            bsdf_idx = self.default_emitter_bsdf
        if bsdf_idx is None:
            if self.default_bsdf is None:
                self.default_bsdf = self.add_bsdf(Bsdf(kind="diffuse", reflectance=np.full(3, 0.5),
                                                       id="__default_diffuse"))
            bsdf_idx = self.default_bsdf

        if t == "sphere":
            known |= {"center", "radius"}
            center = p.point("center", (0.0, 0.0, 0.0))
            radius = p.float("radius", 1.0, positive=True)
            p.check(known, ("bsdf", "ref", "emitter"))
            centers = []
            radii = []
            mats = [np.eye(4) if M0 is None else M0] + ([M1] if M1 is not None else [])
            for M in mats:
                s = S.uniform_scale(M)
                if s is None:
                    raise _err(tw, f"{w}: to_world of a sphere must be a similarity transform "
                                   f"(uniform scale, rotation, translation); non-uniform scale found")
                centers.append(S.transform_points(M, center))
                radii.append(radius * s)
            if len(radii) == 2 and not np.isclose(radii[0], radii[1], rtol=1e-6):
                raise _err(tw, f"{w}: the sphere's radius must not change during the animation")
            sph = Sphere(name=name, center=centers[0], radius=float(radii[0]), bsdf=bsdf_idx,
                         emitter=emitter_idx, flip_normals=flipn, loc=node.loc)
            if len(centers) == 2:
                sph.center_t1 = centers[1]
            self.scene.spheres.append(sph)
            return

        face_normals = False
        if t in MESH_FILE_TYPES:
            known |= {"filename", "face_normals"}
            if t == "obj":
                known.add("flip_tex_coords")
            if not p.has("filename"):
                raise _err(node, f'{w}: needs a "filename" string property')
            fn = p.string("filename", "")
            face_normals = p.bool("face_normals", False)
            flip_tc = p.bool("flip_tex_coords", True)
            p.check(known, ("bsdf", "ref", "emitter"))
            path = self.rel_path(node, fn)
            if not os.path.isfile(path):
                raise _err(p.props["filename"], f'{w}: mesh file not found: "{path}"')
            try:
                data = S.load_mesh_file(path, flip_tc)
            except S.MeshFileError as ex:
                raise _err(p.props["filename"], f"{w}: {ex}")
            if face_normals:
                data = (data[0], data[1], None, data[3])
        else:
            p.check(known, ("bsdf", "ref", "emitter"))
            data = {"rectangle": S.rectangle, "cube": S.cube, "disk": S.disk}[t]()
        if flipn:
            data = S.flip(data)
        v, f, n, uv = data
        if M0 is not None:
            if abs(np.linalg.det(M0[:3, :3])) < 1e-300:
                raise _err(tw, f"{w}: to_world is singular")
            v0 = S.transform_points(M0, v)
            n0 = None if n is None else S.transform_normals(M0, n)
        else:
            v0, n0 = v.copy(), (None if n is None else n.copy())
        normals_from = "shape"
        if t in MESH_FILE_TYPES:
            normals_from = "flat" if face_normals else "file" if n0 is not None else "recomputed"
        if normals_from == "recomputed":
            # Mitsuba 3 recomputes smooth normals for a mesh file without any, on the
            # world-space vertices (after flip_normals' reversed winding, so they flip too)
            n0 = S.vertex_normals(v0, f)
        mesh = Mesh(name=name, vertices=v0, faces=f, normals=n0, uvs=uv, bsdf=bsdf_idx,
                    emitter=emitter_idx, normals_from=normals_from, loc=node.loc)
        if M1 is not None:
            mesh.vertices_t1 = S.transform_points(M1, v)
        if not np.all(np.isfinite(mesh.vertices)):
            raise _err(node, f"{w}: non-finite vertex positions")
        self.scene.meshes.append(mesh)

    def parse_animation(self, node, w):
        frames = []
        for c in node.children:
            if c.tag != "transform":
                raise _err(c, f"{w}: <animation> may only contain <transform time=...> keyframes, found <{c.tag}>")
            ts = c.attrs.get("time")
            if ts is None:
                raise _err(c, f'{w}: animation keyframe needs a "time" attribute')
            tval = _floats(c, ts, f"{w}: keyframe time")
            frames.append((tval[0], _parse_transform_ops(c, f"{w}: keyframe"), c))
        if len(frames) != 2:
            raise _err(node, f"{w}: exactly two animation keyframes are supported, found {len(frames)}")
        (t0, M0, c0), (t1, M1, c1) = frames
        cam = self.scene.camera
        if not (math.isclose(t0, cam.shutter_open, abs_tol=1e-9)
                and math.isclose(t1, cam.shutter_close, abs_tol=1e-9)):
            raise _err(node, f"{w}: keyframe times ({t0:g}, {t1:g}) must equal the sensor's "
                             f"shutter_open/shutter_close ({cam.shutter_open:g}, {cam.shutter_close:g})")
        return M0, M1


# ----------------------------------------------------------------------------- images
def _srgb_to_linear(x):
    try:
        from ..imageio import srgb_to_linear
        return srgb_to_linear(x)
    except ImportError:
        x = np.asarray(x, dtype=np.float32)
        return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4).astype(np.float32)


def _read_image(path):
    try:
        from ..imageio import read_image
    except ImportError:
        read_image = None
    if read_image is not None:
        return read_image(path)
    import OpenImageIO as oiio  # fallback while mltcl.imageio is missing
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise OSError(oiio.geterror())
    try:
        px = inp.read_image(format=oiio.FLOAT)
    finally:
        inp.close()
    px = np.asarray(px, dtype=np.float32)
    return px if px.ndim == 3 else px[..., None]


_FLOAT_EXT = (".exr", ".hdr", ".pfm", ".rgbe", ".tif", ".tiff")


def _is_float_file(path):
    ext = os.path.splitext(path)[1].lower()
    if ext in (".exr", ".hdr", ".pfm", ".rgbe"):
        return True
    try:
        import OpenImageIO as oiio
        inp = oiio.ImageInput.open(path)
        if inp is not None:
            fmt = str(inp.spec().format)
            inp.close()
            return fmt in ("float", "half", "double")
    except Exception:
        pass
    return False


def _load_rgb_image(path, raw, node, what) -> np.ndarray:
    try:
        img = _read_image(path)
    except Exception as e:
        raise _err(node, f'{what}: cannot read image "{path}": {e}')
    img = np.asarray(img, dtype=np.float32)
    if img.ndim == 2:
        img = img[..., None]
    c = img.shape[2]
    if c in (1, 2):
        img = np.repeat(img[..., :1], 3, axis=2)
    elif c >= 3:
        img = img[..., :3]
    if not raw and not _is_float_file(path):
        img = _srgb_to_linear(img)
    return np.ascontiguousarray(img, dtype=np.float32)


# ----------------------------------------------------------------------------- entry points
def _normalize_params(params):
    out = {}
    for k, v in params.items():
        if isinstance(v, bool):
            out[k] = "true" if v else "false"
        elif isinstance(v, (list, tuple, np.ndarray)):
            out[k] = ", ".join(repr(float(x)) for x in np.asarray(v).reshape(-1))
        else:
            out[k] = str(v)
    return out


def _load_root(root: Node, file: str, params) -> Scene:
    _check_version(root)
    params = _normalize_params(params)
    overrides = set(params)
    top = _expand(root, params, overrides)
    for c in top:
        _subst_tree(c, params)
    return _Loader(top, file).run()


def load_xml(path, **params) -> Scene:
    """Read a Mitsuba 3 XML scene; keyword arguments override ``<default>`` values."""
    path = os.fspath(path)
    root = _parse_xml_file(path)
    return _load_root(root, path, params)


def load_string(text: str, path: str = "<string>", **params) -> Scene:
    """Read a Mitsuba XML scene from a string (relative filenames resolve against the
    directory of ``path``)."""
    data = text.encode("utf-8") if isinstance(text, str) else text
    root = _parse_xml_text(data, path)
    return _load_root(root, path, params)


# ----------------------------------------------------------------------------- dict form
_CATEGORY = {}
for _t in SHAPE_TYPES:
    _CATEGORY[_t] = "shape"
for _t in BSDF_TYPES + ("thindielectric", "roughdielectric", "roughplastic", "principled"):
    _CATEGORY[_t] = "bsdf"
for _t in EMITTER_TYPES + ("spot", "directional"):
    _CATEGORY[_t] = "emitter"
for _t in TEXTURE_TYPES:
    _CATEGORY[_t] = "texture"
for _t in SENSOR_TYPES + ("orthographic",):
    _CATEGORY[_t] = "sensor"
for _t in SAMPLER_TYPES:
    _CATEGORY[_t] = "sampler"
for _t in RFILTER_TYPES:
    _CATEGORY[_t] = "rfilter"
for _t in INTEGRATOR_TYPES + ("volpath", "direct", "ptracer", "aov"):
    _CATEGORY[_t] = "integrator"
_CATEGORY["hdrfilm"] = "film"


def _dict_node(key, d, where) -> Node:
    """Turn one dict entry into a Node (plugins recursively, values as '_py' props)."""
    loc_file = "<dict>"
    if isinstance(d, dict):
        t = d.get("type")
        if not isinstance(t, str):
            raise SceneError(f'{where}: dict entry "{key}" has no "type"', loc=Loc(loc_file, 0))
        if t in ("rgb", "spectrum"):
            extra = set(d) - {"type", "value"}
            if extra:
                raise SceneError(f'{where}: "{key}" ({t}): unknown key "{sorted(extra)[0]}"', loc=Loc(loc_file, 0))
            n = Node("_py", {"name": key}, loc_file, 0, py=d.get("value"))
            if t == "spectrum":
                v = np.asarray(d.get("value"), dtype=object).reshape(-1)
                if v.size != 1:
                    raise SceneError(f'{where}: "{key}": only a uniform spectrum (one value) is supported',
                                     loc=Loc(loc_file, 0))
            return n
        if t == "ref":
            return Node("ref", {"name": key, "id": str(d.get("id", ""))}, loc_file, 0)
        cat = _CATEGORY.get(t)
        if cat is None:
            raise SceneError(f'{where}: "{key}": unknown plugin type "{t}"', loc=Loc(loc_file, 0))
        attrs = {"type": t, "name": key}
        if "id" in d:
            attrs["id"] = str(d["id"])
        n = Node(cat, attrs, loc_file, 0)
        for k, v in d.items():
            if k in ("type", "id"):
                continue
            n.children.append(_dict_node(k, v, f"{where}.{key}"))
        return n
    return Node("_py", {"name": key}, loc_file, 0, py=d)


def load_dict(d: dict) -> Scene:
    """Mitsuba ``load_dict``-style scene description -> Scene.

    Top-level keys name plugins (they become their ids); nested dicts with a "type" are
    nested plugins; ``{"type": "ref", "id": ...}`` references a top-level plugin; colours
    are ``{"type": "rgb", "value": [...]}``, a list or a number; ``to_world`` a 4x4 array.
    """
    if not isinstance(d, dict) or d.get("type") != "scene":
        raise SceneError('load_dict: the top-level dict must have "type": "scene"', loc=Loc("<dict>", 0))
    top = []
    for k, v in d.items():
        if k == "type":
            continue
        if not isinstance(v, dict):
            raise SceneError(f'load_dict: top-level entry "{k}" must be a plugin dict', loc=Loc("<dict>", 0))
        n = _dict_node(k, v, "scene")
        if n.tag in ("bsdf", "texture", "shape", "emitter"):
            n.attrs.setdefault("id", k)
        n.attrs.pop("name", None)
        top.append(n)
    return _Loader(top, "<dict>").run()


def load_scene(src, **params) -> Scene:
    """Load a scene from an XML path (with ``$name`` overrides) or a dict."""
    if isinstance(src, dict):
        if params:
            raise SceneError("load_scene: parameters are only supported for XML files")
        return load_dict(src)
    return load_xml(src, **params)
