"""``<sensor>`` with its ``<film>`` (and ``<rfilter>``) and ``<sampler>``.

Everything lands in one :class:`~mltcl.scene.types.Camera` (whose fields hold the
defaults), except the sampler's ``sample_count``, which becomes the scene's default
samples per pixel. The film's formats and the sampler's kind, seed, jitter and strength
are checked and then ignored: they do not change how mltcl renders.
"""
from __future__ import annotations

import math

from .nodes import scene_error
from .registry import builder
from .types import Camera, RenderDefaults
from .values import check_magnitude

# A focal length is converted to the diagonal fov of a 36 x 24 mm ("full frame") film,
# as Mitsuba does.
_FILM_DIAGONAL_MM = math.sqrt(36.0 ** 2 + 24.0 ** 2)
_FOV_AXES = ("x", "y", "diagonal", "smaller", "larger")
_SENSOR_PROPS = ("fov", "fov_axis", "near_clip", "far_clip", "to_world", "focal_length",
                 "shutter_open", "shutter_close")


def build_sensor(ld, node, p):
    """-> (Camera, samples per pixel or None when the sensor has no sampler)."""
    t = node.attrs["type"]
    w = node.what
    cam = Camera(kind=t, loc=node.loc)
    if p.has("fov") and p.has("focal_length"):
        raise scene_error(p.node_of("focal_length"), f"{w}: give either fov or focal_length, not both")
    if p.has("focal_length"):
        c = p.node_of("focal_length")
        s = p.string("focal_length", "50mm")
        s2 = s[:-2] if s.endswith("mm") else s
        try:
            f = float(s2)
        except ValueError:
            raise scene_error(c, f'{w}: focal_length "{s}" must look like "50mm"')
        if not f > 0 or not math.isfinite(f):
            raise scene_error(c, f'{w}: focal_length must be > 0, got "{s}"')
        cam.fov_deg = math.degrees(2 * math.atan(_FILM_DIAGONAL_MM / (2 * f)))
        cam.fov_axis = "diagonal"
        if p.has("fov_axis"):
            raise scene_error(p.node_of("fov_axis"), f"{w}: fov_axis cannot be combined with focal_length")
    else:
        cam.fov_deg = p.float("fov", cam.fov_deg, positive=True)
        if not cam.fov_deg < 180:
            raise scene_error(p.node_of("fov"), f"{w}: fov must be < 180 degrees, got {cam.fov_deg}")
        cam.fov_axis = p.string("fov_axis", cam.fov_axis, _FOV_AXES)
    cam.near_clip = p.float("near_clip", cam.near_clip, positive=True)
    cam.far_clip = p.float("far_clip", cam.far_clip, positive=True)
    if not cam.far_clip > cam.near_clip:
        raise scene_error(p.node_of("far_clip"), f"{w}: far_clip must be > near_clip")
    M = p.transform("to_world")
    if M is not None:
        check_magnitude(p.node_of("to_world"), w, "its position (to_world)", M[:3, 3])
        cam.to_world = M
    cam.shutter_open = p.float("shutter_open", cam.shutter_open, minimum=0.0)
    cam.shutter_close = p.float("shutter_close", cam.shutter_close, minimum=0.0)
    if cam.shutter_close < cam.shutter_open:
        raise scene_error(p.node_of("shutter_close"), f"{w}: shutter_close must be >= shutter_open")
    if t == "thinlens":
        cam.aperture_radius = p.float("aperture_radius", cam.aperture_radius, minimum=0.0)
        cam.focus_distance = p.float("focus_distance", cam.focus_distance, minimum=0.0)
    elif p.has("focus_distance"):
        p.float("focus_distance", 0.0, minimum=0.0)
        ld.ignored(p.node_of("focus_distance"), f"{w}: focus_distance ignored (a pinhole camera has no focus; "
                                                "thinlens uses it)")
    p.check()
    spp = None
    films = [c for c in p.nested if c.tag == "film"]
    samplers = [c for c in p.nested if c.tag == "sampler"]
    if len(films) > 1:
        raise scene_error(films[1], f"{w}: more than one <film>")
    if len(samplers) > 1:
        raise scene_error(samplers[1], f"{w}: more than one <sampler>")
    if films:
        ld.build(films[0], cam)
    if samplers:
        spp = ld.build(samplers[0])
    return cam, spp


builder("sensor", "perspective", props=_SENSOR_PROPS + ("focus_distance",), nested=("film", "sampler"))(build_sensor)
builder("sensor", "thinlens", props=_SENSOR_PROPS + ("aperture_radius", "focus_distance"),
        nested=("film", "sampler"))(build_sensor)


#: film limits: pixel positions stay exact in float32 (2^24 / 256 sub-pixel steps per
#: side), and a film's host accumulators (7 float64 per pixel) stay within reach
MAX_FILM_SIDE = 65536
MAX_FILM_PIXELS = 1 << 28


#: film properties that only change how a film is stored or displayed (Mitsuba 0.6's
#: banner, log, edge quality, ldrfilm's tone mapping): read, checked and ignored, since mltcl
#: writes the radiance in the format of the output file it is given
_FILM_DISPLAY = {"banner": "bool", "attach_log": "bool", "high_quality_edges": "bool", "gamma": "float"}
_LDRFILM_DISPLAY = dict(_FILM_DISPLAY, exposure="float", tonemap_method="string", key="float", burn="float")
_FILM_FORMATS = ("width", "height", "pixel_format", "component_format", "file_format")


def build_film(ld, node, p, cam):
    """Sets the image size and reconstruction filter of ``cam``. ``ldrfilm`` (Mitsuba 0.6)
    renders as ``hdrfilm``: its tone mapping is a display option, noted as ignored."""
    cam.width = p.int("width", cam.width, minimum=1)
    cam.height = p.int("height", cam.height, minimum=1)
    for name, v in (("width", cam.width), ("height", cam.height)):
        if v > MAX_FILM_SIDE:
            raise p.error(name, f"must be at most {MAX_FILM_SIDE} (film coordinates are float32 on the device), "
                                f"got {v}")
    if cam.width * cam.height > MAX_FILM_PIXELS:
        raise p.error("width", f"a {cam.width} x {cam.height} film has {cam.width * cam.height} pixels; "
                               f"at most {MAX_FILM_PIXELS} (2^28: its float64 accumulators alone would "
                               f"need {cam.width * cam.height * 56 / 2 ** 30:.0f} GiB)")
    p.string("pixel_format", "rgb")
    p.string("component_format", "float16")
    p.string("file_format", "openexr")
    display = _LDRFILM_DISPLAY if node.attrs["type"] == "ldrfilm" else _FILM_DISPLAY
    read = {"bool": p.bool, "float": p.float, "string": p.string}
    given = [n for n, kind in display.items() if read[kind](n, None) is not None]
    if given:
        ld.ignored(p.node_of(given[0]), f"{node.what}: {', '.join(given)} ignored (display options; the output "
                                        f"file gets the rendered radiance)")
    p.check()
    rf = [c for c in p.nested if c.tag == "rfilter"]
    if len(rf) > 1:
        raise scene_error(rf[1], f"{node.what}: more than one <rfilter>")
    if rf:
        ld.build(rf[0], cam)


builder("film", "hdrfilm", props=_FILM_FORMATS + tuple(_FILM_DISPLAY), nested=("rfilter",))(build_film)
builder("film", "ldrfilm", props=_FILM_FORMATS + tuple(_LDRFILM_DISPLAY), nested=("rfilter",))(build_film)


@builder("rfilter", "box")
def build_box_filter(ld, node, p, cam):
    cam.rfilter = "box"
    p.check()


@builder("rfilter", "tent", props=("radius",))
def build_tent_filter(ld, node, p, cam):
    cam.rfilter = "tent"
    cam.rfilter_radius = p.float("radius", cam.rfilter_radius, positive=True)
    p.check()


@builder("rfilter", "gaussian", props=("stddev",))
def build_gaussian_filter(ld, node, p, cam):
    cam.rfilter = "gaussian"
    cam.rfilter_stddev = p.float("stddev", cam.rfilter_stddev, positive=True)
    p.check()


# Every sampler reads sample_count and seed; some also accept jitter and strength.
_SAMPLER_PROPS = ("sample_count", "seed")


def build_sampler(ld, node, p):
    """-> samples per pixel."""
    spp = p.int("sample_count", RenderDefaults.spp, minimum=1)
    p.int("seed", 0)
    if p.declares("jitter"):
        p.bool("jitter", True)
    if p.declares("strength"):
        p.int("strength", 2)
    p.check()
    return spp


builder("sampler", "independent", props=_SAMPLER_PROPS)(build_sampler)
builder("sampler", "stratified", "multijitter", props=_SAMPLER_PROPS + ("jitter",))(build_sampler)
builder("sampler", "orthogonal", props=_SAMPLER_PROPS + ("jitter", "strength"))(build_sampler)
builder("sampler", "ldsampler", props=_SAMPLER_PROPS)(build_sampler)
