"""Typed access to the properties of one plugin element, with file:line errors.

A plugin element holds *properties* (``<float name="radius" value="0.5"/>``, or in the
dict form ``"radius": 0.5``) and *nested plugins* (``<bsdf>`` inside ``<shape>``).
:class:`Props` sorts them, reads each with the expected type (``float``, ``color``,
``transform``...) and, through :meth:`Props.check`, rejects every property and nested
plugin the builder did not declare: a typo is an error that lists the known names
(pbrt's "unused parameter", Mitsuba's "unreferenced property").
"""
from __future__ import annotations

import math
from typing import Dict, Iterable, List

import numpy as np

from .colors import COLOR_TAGS, ILLUMINANT, REFLECTANCE, UNBOUNDED, color_element
from .nodes import PY_VALUE_TAG, Node, scene_error
from .registry import UNSUPPORTED_ELEMENTS
from .upgrade import READ_BY_06
from .values import check_magnitude, matrix_value, parse_floats, parse_transform, required_attr, vec3_attrs

#: elements that give a property a value
PROP_TAGS = ("float", "integer", "boolean", "string", "rgb", "srgb", "spectrum", "blackbody", "point",
             "vector", "transform", "animation")
#: elements that are plugins (a named <texture>/<ref> is a property whose value is a plugin)
PLUGIN_TAGS = ("bsdf", "emitter", "texture", "ref", "film", "sampler", "rfilter", "shape",
               "sensor", "integrator")


class Props:
    """Properties and nested plugins of one plugin element.

    ``known`` and ``nested_ok`` are what its builder declared: the property names it
    reads and the tags of the nested plugins it accepts (in the order the error lists).
    """

    def __init__(self, node: Node, what: str, known: Iterable[str] = (), nested_ok: tuple = ()):
        self.node = node
        self.what = what
        self.known = frozenset(known)
        self.nested_ok = tuple(nested_ok)
        self.checked = False
        self.unqueried: List[Node] = []   # unknown properties of a 0.5/0.6 element (check)
        self.props: Dict[str, Node] = {}
        self.nested: List[Node] = []
        for c in node.children:
            if (c.tag in PROP_TAGS or c.tag == PY_VALUE_TAG
                    or (c.tag in ("texture", "ref") and c.attrs.get("name"))):
                name = c.attrs.get("name")
                if not name:
                    raise scene_error(c, f'{what}: <{c.tag}> needs a "name" attribute')
                if name in self.props:
                    raise scene_error(c, f'{what}: property "{name}" given twice')
                self.props[name] = c
            elif c.tag in PLUGIN_TAGS:
                self.nested.append(c)
            elif c.tag in UNSUPPORTED_ELEMENTS:
                raise scene_error(c, f"{UNSUPPORTED_ELEMENTS[c.tag]} (<{c.tag}> in {what})")
            else:
                raise scene_error(c, f'{what}: unknown element <{c.tag}>; supported here: '
                                     + ", ".join(PROP_TAGS + self.nested_ok))

    def has(self, name):
        return name in self.props

    def node_of(self, name):
        """The element of property ``name`` (the plugin's own element when it is absent)."""
        return self.props.get(name, self.node)

    def declares(self, name) -> bool:
        """Whether the builder declared property ``name``."""
        return name in self.known

    def check(self, also_known: Iterable[str] = ()):
        """Reject undeclared properties and nested plugins. Builders call it once, after
        reading their properties, so an unreadable value is reported before a typo.
        ``also_known``: names known only at load time (a shape's named ``<ref>``s)."""
        known = self.known | set(also_known)
        for name, c in self.props.items():
            if name not in known and self.node.legacy and name not in READ_BY_06:
                self.unqueried.append(c)     # Mitsuba 0.6 warns about it and goes on
            elif name not in known:
                raise scene_error(c, f'{self.what}: unknown property "{name}"; known properties: '
                                     + ", ".join(sorted(known)))
        for c in self.nested:
            if c.tag not in self.nested_ok:
                ok = ", ".join(f"<{t}>" for t in self.nested_ok) if self.nested_ok else "none"
                raise scene_error(c, f"{self.what}: unexpected nested <{c.tag}>; allowed here: {ok}")
        self.checked = True

    def _expect(self, c, tags):
        if c.tag not in tags and c.tag != PY_VALUE_TAG:
            raise scene_error(c, f'{self.what}: property "{c.attrs["name"]}" must be '
                                 + " or ".join(f"<{t}>" for t in tags) + f", found <{c.tag}>")

    def _bad(self, c, msg):
        return scene_error(c, f'{self.what}: property "{c.attrs["name"]}": {msg}')

    def error(self, name, msg):
        """The SceneError for property ``name``'s value (its file:line): ``msg`` says why."""
        return self._bad(self.node_of(name), msg)

    def _number(self, c, tags, py_types, convert, noun):
        """The value of number property ``c``: a ``<tags>`` element's text, or (dict
        form) a Python number of ``py_types`` (never a bool)."""
        self._expect(c, tags)
        if c.tag == PY_VALUE_TAG:
            if isinstance(c.py, bool) or not isinstance(c.py, py_types):
                raise self._bad(c, f"expected {noun}, got {c.py!r}")
            return convert(c.py)
        s = required_attr(c, "value", self.what)
        try:
            return convert(s)
        except ValueError:
            raise self._bad(c, f'cannot parse "{s}" as {noun}')

    def float(self, name, default, minimum=None, positive=False):
        c = self.props.get(name)
        if c is None:
            return default
        v = self._number(c, ("float", "integer"), (int, float, np.floating, np.integer), float, "a number")
        if not math.isfinite(v):
            raise self._bad(c, f"value {v} is not finite (NaN/inf)")
        if positive and not v > 0:
            raise self._bad(c, f"must be > 0, got {v}")
        if minimum is not None and v < minimum:
            raise self._bad(c, f"must be >= {minimum}, got {v}")
        check_magnitude(c, self.what, f'property "{name}"', v)
        return v

    def int(self, name, default, minimum=None):
        c = self.props.get(name)
        if c is None:
            return default
        v = self._number(c, ("integer",), (int, np.integer), int, "an integer")
        if minimum is not None and v < minimum:
            raise self._bad(c, f"must be >= {minimum}, got {v}")
        return v

    def bool(self, name, default):
        c = self.props.get(name)
        if c is None:
            return default
        self._expect(c, ("boolean",))
        if c.tag == PY_VALUE_TAG:
            if not isinstance(c.py, (bool, np.bool_)):
                raise self._bad(c, f"expected a boolean, got {c.py!r}")
            return bool(c.py)
        s = required_attr(c, "value", self.what).strip().lower()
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
        if c.tag == PY_VALUE_TAG:
            if not isinstance(c.py, str):
                raise self._bad(c, f"expected a string, got {c.py!r}")
            v = c.py
        else:
            v = required_attr(c, "value", self.what)
        if choices is not None and v not in choices:
            raise self._bad(c, f'"{v}" is not supported; supported: ' + ", ".join(choices))
        return v

    def point(self, name, default):
        c = self.props.get(name)
        if c is None:
            return None if default is None else np.array(default, dtype=np.float64)
        self._expect(c, ("point", "vector"))
        if c.tag == PY_VALUE_TAG:
            v = np.asarray(c.py, dtype=np.float64).reshape(-1)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise self._bad(c, f"expected 3 finite numbers, got {c.py!r}")
            return v
        return vec3_attrs(c, f'{self.what}: property "{name}"')

    def color_kind(self, name) -> str:
        """How a spectrum in property ``name`` converts to RGB (``colors.py``): an
        emitter's colours are light, ``eta``/``k`` unbounded, the rest reflectances."""
        if self.node.tag == "emitter":
            return ILLUMINANT
        return UNBOUNDED if name in ("eta", "k") else REFLECTANCE

    def color(self, name, default, signed=False):
        """A colour element (``colors.COLOR_TAGS``: rgb, srgb, float, spectrum, blackbody)
        -> linear RGB (3,), all >= 0 unless ``signed`` (a scalar default is grey)."""
        c = self.props.get(name)
        if c is None:
            return None if default is None else np.array(
                [default] * 3 if np.isscalar(default) else default, dtype=np.float64)
        if c.tag == PY_VALUE_TAG:
            v = c.py
            if isinstance(v, dict):
                raise self._bad(c, f"expected a colour, got {v!r}")
            arr = np.asarray(v, dtype=np.float64).reshape(-1)
            if arr.size == 1:
                arr = np.repeat(arr, 3)
            if arr.shape != (3,):
                raise self._bad(c, f"expected 1 or 3 numbers, got {v!r}")
        elif c.tag in COLOR_TAGS:
            arr = color_element(c, self.color_kind(name), f'{self.what}: property "{name}"')
        else:
            raise self._bad(c, "expected " + ", ".join(f"<{t}>" for t in COLOR_TAGS) + f", found <{c.tag}>")
        if not np.all(np.isfinite(arr)):
            raise self._bad(c, f"value {arr.tolist()} is not finite (NaN/inf)")
        if not signed and np.any(arr < 0):
            raise self._bad(c, f"must be >= 0, got {arr.tolist()}")
        check_magnitude(c, self.what, f'property "{name}"', arr)
        return arr

    def _still_animation(self, c):
        """The transform of an ``<animation>`` whose keyframes are all the same (a 0.6
        habit on sensors); one that moves is only supported for a shape's to_world."""
        frames = [parse_transform(k, f'{self.what}: animation keyframe') for k in c.children
                  if k.tag == "transform"]
        if not frames or any(not np.allclose(f, frames[0], rtol=0, atol=1e-12) for f in frames):
            raise self._bad(c, "a moving <animation> is only supported for a shape's to_world")
        return frames[0]

    def transform(self, name):
        c = self.props.get(name)
        if c is None:
            return None
        if c.tag == "animation":
            return self._still_animation(c)
        self._expect(c, ("transform",))
        if c.tag == PY_VALUE_TAG:
            return matrix_value(c, c.py, f'{self.what}: property "{name}"')
        return parse_transform(c, f'{self.what}: transform "{name}"')
