"""``<emitter>``: area (nested in a shape), point, spot, directional, constant, envmap and sunsky."""
from __future__ import annotations

import numpy as np

from . import shapes as S
from . import sunsky as SK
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


_WHEN = tuple(SK.DEFAULT_WHEN)
_SUNSKY_PROPS = ("sun_direction", "turbidity", "albedo", "sun_scale", "sky_scale", "sun_aperture",
                 "complex_sun", "to_world", "sampling_weight", "resolution", "scale", "stretch",
                 "sun_radius_scale") + _WHEN


@builder("emitter", "sunsky", "sky", "sun", props=_SUNSKY_PROPS)
def build_sunsky(ld, node, p):
    """Mitsuba 3's ``sunsky`` (and Mitsuba 0.6's ``sunsky``, ``sky``, ``sun``): the Hosek-Wilkie
    RGB sky and a sun disk (mltcl/scene/sunsky.py), baked into a lat-long image of
    ``resolution`` columns (default 2048) lit as an ``envmap``. The sun is at
    ``sun_direction`` (world space, towards the sun) or where the place and time put it.
    Mitsuba 3's sky has +z as its zenith (``to_world`` turns it); a 0.6 file's, +y."""
    w, kind = node.what, node.attrs["type"]
    turbidity = p.float("turbidity", 3.0)
    if not 1.0 <= turbidity <= 10.0:
        raise scene_error(p.node_of("turbidity"), f"{w}: turbidity must be in [1, 10], got {turbidity:g}")
    albedo = p.color("albedo", 0.15 if node.legacy else 0.3)
    if np.any(albedo > 1.0):
        raise scene_error(p.node_of("albedo"), f"{w}: albedo must be in [0, 1]")
    scale = p.float("scale", 1.0, minimum=0.0)
    sun_scale = scale * p.float("sun_scale", 0.0 if kind == "sky" else 1.0, minimum=0.0)
    sky_scale = scale * p.float("sky_scale", 0.0 if kind == "sun" else 1.0, minimum=0.0)
    aperture = p.float("sun_aperture", SK.SUN_APERTURE, positive=True)
    aperture *= p.float("sun_radius_scale", 1.0, positive=True)
    if not aperture < 180.0:
        raise scene_error(p.node_of("sun_aperture"), f"{w}: sun_aperture must be < 180 degrees")
    width = p.int("resolution", 2048, minimum=16)
    if p.has("complex_sun") and p.bool("complex_sun", False):
        ld.ignored(p.node_of("complex_sun"), f"{w}: complex_sun ignored (the sun is a disk of "
                                             f"uniform radiance, without limb darkening)")
    stretch = p.float("stretch", 1.0, positive=True)
    if stretch != 1.0:
        raise scene_error(p.node_of("stretch"), f"{w}: stretch {stretch:g} is not supported (only 1)")
    sun_dir = p.point("sun_direction", None)
    given = [k for k in _WHEN if p.has(k)]
    when = {k: (p.int(k, SK.DEFAULT_WHEN[k]) if k in ("year", "month", "day") else p.float(k, SK.DEFAULT_WHEN[k]))
            for k in _WHEN}
    M = p.transform("to_world")
    e = _emitter(node, p)
    p.check()
    if sun_dir is not None and given:
        raise scene_error(p.node_of("sun_direction"), f"{w}: give sun_direction or a place and time "
                                                      f"({', '.join(given)}), not both")
    M = np.eye(4) if M is None else M
    sky_to_world = M.copy()
    if node.legacy:                       # 0.6: the zenith is +y
        sky_to_world[:3, :3] = M[:3, :3] @ SK.ENV_TO_SKY.T
    if sun_dir is not None:
        sun = np.linalg.solve(sky_to_world[:3, :3], sun_dir)
        if not np.linalg.norm(sun) > 0:
            raise scene_error(p.node_of("sun_direction"), f"{w}: sun_direction is zero")
        sun /= np.linalg.norm(sun)
    else:
        sun = SK.sun_position(when, node.legacy)
    e.kind = "envmap"
    e.data = SK.bake(turbidity, albedo, sun, sky_scale, sun_scale, aperture, width)
    e.to_world = sky_to_world.copy()
    e.to_world[:3, :3] = sky_to_world[:3, :3] @ SK.ENV_TO_SKY
    return e
