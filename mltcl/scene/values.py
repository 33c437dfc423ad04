"""Value parsers shared by the builders: number lists, 3-vectors, and transforms.

Transforms follow Mitsuba 3: the operations inside ``<transform>`` apply in the order
written, each one to the result of the ones before (``M = op_n @ ... @ op_1``);
``rotate`` takes an axis and an angle in degrees, ``lookat`` builds Mitsuba's camera
frame (:func:`look_at`), ``matrix`` is row-major 4x4 (or 3x3 for the linear part).
"""
from __future__ import annotations

import math
import re

import numpy as np

from .nodes import Node, scene_error

#: the operations a <transform> may hold (also the "supported:" list of the error)
TRANSFORM_OPS = ("translate", "rotate", "scale", "matrix", "lookat")

#: the largest magnitude of a world-space coordinate, a texture transform's entry or a
#: colour: the kernels compute in float32, square distances (2 sqrt(3) x this between two
#: points: 1.2e37 < FLT_MAX = 3.4e38) and multiply radiances by path throughputs
MAGNITUDE_LIMIT = 1e18


def check_magnitude(node, what: str, label: str, values, radius: float = 0.0) -> None:
    """A SceneError at ``node`` unless ``values`` (and ``radius``) are finite and every value,
    its magnitude grown by ``radius``, is within +-MAGNITUDE_LIMIT: finite scene values can
    leave float32's range after a transform (a scale of 1e39, a product of two 1e200s)."""
    if values is None:
        return
    v = np.asarray(values, np.float64)
    if not (np.all(np.isfinite(v)) and math.isfinite(radius)):
        raise scene_error(node, f"{what}: {label} is not finite (NaN/inf)")
    top = (float(np.max(np.abs(v))) if v.size else 0.0) + radius
    if not top <= MAGNITUDE_LIMIT:
        raise scene_error(node, f"{what}: {label} reaches {top:.3g}, beyond {MAGNITUDE_LIMIT:.0e}, the largest "
                                f"magnitude the float32 kernels can use")


# numbers in an attribute are separated by commas and/or whitespace
_SPLIT_RE = re.compile(r"[,\s]+")


def parse_floats(node, s, what):
    """The finite numbers in the attribute text ``s`` of ``node``."""
    try:
        vals = [float(x) for x in _SPLIT_RE.split(s.strip()) if x != ""]
    except ValueError:
        raise scene_error(node, f'{what}: cannot parse "{s}" as numbers')
    for v in vals:
        if not math.isfinite(v):
            raise scene_error(node, f'{what}: value "{s}" is not finite (NaN/inf)')
    return vals


def parse_float(node, s, what):
    """Exactly one finite number in the attribute text ``s``."""
    vals = parse_floats(node, s, what)
    if len(vals) != 1:
        raise scene_error(node, f'{what}: expected one number, got "{s}"')
    return vals[0]


def required_attr(node, key, what):
    """The attribute ``key`` of ``node``; an error names the element when it is missing."""
    v = node.attrs.get(key)
    if v is None:
        raise scene_error(node, f'{what}: <{node.tag}> needs a "{key}" attribute')
    return v


def vec3_attrs(node, what, default=0.0, allow_uniform=False):
    """x/y/z attributes or value="x, y, z" (or one value if allow_uniform)."""
    if "value" in node.attrs:
        vals = parse_floats(node, node.attrs["value"], what)
        if len(vals) == 1 and allow_uniform:
            vals = vals * 3
        if len(vals) != 3:
            raise scene_error(node, f'{what}: expected 3 values, got "{node.attrs["value"]}"')
        return np.array(vals, dtype=np.float64)
    out = []
    for k in "xyz":
        if k in node.attrs:
            out.append(parse_float(node, node.attrs[k], f"{what} {k}"))
        else:
            out.append(default)
    return np.array(out, dtype=np.float64)


def _rotation(axis, angle_deg):
    """4x4 rotation by ``angle_deg`` degrees about ``axis`` (Rodrigues; right-handed)."""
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
    """Mitsuba's look_at: columns (left, up', dir, origin); None when degenerate
    (origin == target, or up parallel to the view direction)."""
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


def parse_transform(node: Node, what) -> np.ndarray:
    """The 4x4 matrix of a ``<transform>`` element (its operations composed in order)."""
    M = np.eye(4)
    for op in node.children:
        w = f"{what}: <{op.tag}>"
        if op.tag == "translate":
            T = np.eye(4)
            T[:3, 3] = vec3_attrs(op, w)
        elif op.tag == "scale":
            T = np.eye(4)
            T[:3, :3] = np.diag(vec3_attrs(op, w, default=1.0, allow_uniform=True))
        elif op.tag == "rotate":
            ang = op.attrs.get("angle")
            if ang is None:
                raise scene_error(op, f'{w} needs an "angle" attribute (degrees)')
            axis = vec3_attrs(op, w)
            if not np.any(axis):
                raise scene_error(op, f"{w}: rotation axis is zero (give x, y, z or value)")
            T = _rotation(axis, parse_float(op, ang, w + " angle"))
        elif op.tag == "matrix":
            vals = parse_floats(op, required_attr(op, "value", w), w)
            if len(vals) == 16:
                T = np.array(vals, dtype=np.float64).reshape(4, 4)
            elif len(vals) == 9:
                T = np.eye(4)
                T[:3, :3] = np.array(vals).reshape(3, 3)
            else:
                raise scene_error(op, f"{w}: expected 16 (or 9) values, got {len(vals)}")
        elif op.tag == "lookat":
            o = parse_floats(op, required_attr(op, "origin", w), w + " origin")
            t = parse_floats(op, required_attr(op, "target", w), w + " target")
            u = parse_floats(op, op.attrs.get("up", "0, 1, 0"), w + " up")
            if len(o) != 3 or len(t) != 3 or len(u) != 3:
                raise scene_error(op, f"{w}: origin, target and up need 3 values each")
            with np.errstate(over="ignore", invalid="ignore"):   # huge values: not finite, said below
                T = look_at(o, t, u)
            if T is None:
                raise scene_error(op, f"{w}: degenerate (origin == target or up parallel to the view direction)")
        else:
            raise scene_error(op, f'{what}: unknown transform operation <{op.tag}>; supported: '
                                  + ", ".join(TRANSFORM_OPS))
        with np.errstate(over="ignore", invalid="ignore"):       # the same
            M = T @ M
    if not np.all(np.isfinite(M)):
        raise scene_error(node, f"{what}: transform is not finite")
    return M


def matrix_value(node, v, what):
    """A dict-form transform: a 4x4 (or 3x3) array-like, or an object with a ``matrix``
    (Mitsuba's ScalarTransform4f)."""
    try:
        M = np.asarray(v, dtype=np.float64)
    except Exception:
        M = None
    if M is None or M.shape not in ((4, 4), (3, 3)):
        if hasattr(v, "matrix"):  # mitsuba ScalarTransform4f
            return matrix_value(node, np.asarray(v.matrix), what)
        raise scene_error(node, f"{what}: expected a 4x4 matrix")
    if M.shape == (3, 3):
        T = np.eye(4)
        T[:3, :3] = M
        M = T
    if not np.all(np.isfinite(M)):
        raise scene_error(node, f"{what}: matrix is not finite")
    return M
