"""``<emitter>``: area (nested in a shape), point, spot, directional, constant and envmap."""
from __future__ import annotations

import numpy as np

from . import shapes as S
from .images import image_path, load_rgb_image
from .nodes import scene_error
from .registry import builder
from .types import Emitter
from .values import check_magnitude


def _emitter(node, p) -> Emitter:
    """An Emitter of the element's kind with its ``sampling_weight`` (every emitter's)."""
    return Emitter(kind=node.attrs["type"], sampling_weight=p.float("sampling_weight", 1.0, minimum=0.0),
                   loc=node.loc)


def build_radiance_emitter(ld, node, p):
    """area: uniform radiance leaving the surface of the shape it is nested in;
    constant: uniform radiance arriving from every direction."""
    e = _emitter(node, p)
    e.radiance = p.color("radiance", 1.0)
    p.check()
    return e


# registered in the order errors list the types: area, point, spot, directional, constant, envmap
builder("emitter", "area", props=("radiance", "sampling_weight"))(build_radiance_emitter)


@builder("emitter", "point", props=("intensity", "position", "to_world", "sampling_weight"))
def build_point(ld, node, p):
    """A point light at ``position`` or at the origin of ``to_world`` (not both)."""
    intensity = p.color("intensity", 1.0)
    M = p.transform("to_world")
    pos = p.point("position", None)
    if pos is not None and M is not None:
        raise scene_error(p.node_of("position"), f"{node.what}: give position or to_world, not both")
    if pos is None:
        pos = np.zeros(3) if M is None else S.transform_points(M, np.zeros(3))
    e = _emitter(node, p)
    p.check()
    check_magnitude(node, node.what, "its position", pos)
    e.intensity, e.position = intensity, pos
    if M is not None:
        e.to_world = M
    return e


@builder("emitter", "spot", props=("intensity", "cutoff_angle", "beam_width", "to_world", "sampling_weight"))
def build_spot(ld, node, p):
    """Mitsuba 3's spot: at the origin of ``to_world``, lighting along its +z axis, full
    intensity within ``beam_width`` (default 3/4 of ``cutoff_angle``, default 20 degrees),
    falling linearly in the angle to 0 at the cutoff. A beam wider than the cutoff is the
    cutoff (noted, as Mitsuba 3 warns)."""
    e = _emitter(node, p)
    e.intensity = p.color("intensity", 1.0)
    e.cutoff_angle = p.float("cutoff_angle", e.cutoff_angle, positive=True)
    if not e.cutoff_angle < 180.0:
        raise scene_error(p.node_of("cutoff_angle"), f"{node.what}: cutoff_angle must be < 180 degrees, "
                                                     f"got {e.cutoff_angle:g}")
    e.beam_width = p.float("beam_width", 0.75 * e.cutoff_angle, minimum=0.0)
    if e.beam_width > e.cutoff_angle:
        ld.ignored(p.node_of("beam_width"), f"{node.what}: beam_width {e.beam_width:g} > cutoff_angle "
                                            f"{e.cutoff_angle:g}: the beam is the cutoff")
        e.beam_width = e.cutoff_angle
    M = p.transform("to_world")
    p.check()
    if M is not None:
        e.to_world = M
    e.position = S.transform_points(e.to_world, np.zeros(3))
    check_magnitude(node, node.what, "its position", e.position)
    return e


@builder("emitter", "directional", props=("irradiance", "direction", "to_world", "sampling_weight"))
def build_directional(ld, node, p):
    """Mitsuba 3's directional light: ``irradiance`` (W/m^2) arriving along ``direction``
    (the direction the light travels) or the +z axis of ``to_world`` (not both)."""
    e = _emitter(node, p)
    e.irradiance = p.color("irradiance", 1.0)
    d = p.point("direction", None)
    M = p.transform("to_world")
    p.check()
    if d is not None and M is not None:
        raise scene_error(p.node_of("direction"), f"{node.what}: give direction or to_world, not both")
    if d is None:
        d = (np.eye(4) if M is None else M)[:3, :3] @ np.array([0.0, 0.0, 1.0])
    n = np.linalg.norm(d)
    if not n > 0:
        raise scene_error(p.node_of("direction" if p.has("direction") else "to_world"),
                          f"{node.what}: the direction is zero")
    e.direction = d / n
    return e


builder("emitter", "constant", props=("radiance", "sampling_weight"))(build_radiance_emitter)


@builder("emitter", "envmap", props=("filename", "scale", "to_world", "sampling_weight"))
def build_envmap(ld, node, p):
    """A lat-long environment image (linear, never sRGB-decoded) scaled by ``scale``."""
    path = image_path(node, p)
    e = _emitter(node, p)
    w = node.what
    e.scale = p.float("scale", e.scale, minimum=0.0)
    M = p.transform("to_world")
    if M is not None:
        e.to_world = M
    p.check()
    e.data = load_rgb_image(path, False, p.node_of("filename"), w)
    if np.any(~np.isfinite(e.data)) or np.any(e.data < 0):
        raise scene_error(p.node_of("filename"), f"{w}: environment map has negative or non-finite pixels")
    return e
