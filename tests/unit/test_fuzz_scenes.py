"""Property-based fuzzing of scene files (hypothesis) over the XML grammar of the supported
subset: every plugin type, property values (ordinary, huge, tiny, negative, zero, NaN/inf,
malformed), nesting (shapes holding BSDFs, emitters, textures), references (to ids that
exist or not, $parameters with and without <default>), transforms (translate, scale,
rotate, lookat, matrix) and scene versions (upgrades). Every generated file either loads
or raises an MltclError (a message naming file and line); those that load (every
RENDER_EVERY-th) render at 2 x 2 pixels with path and bdpt without an internal error (an
MltclError is allowed: a singular sensor transform, say).

CI runs MLTCL_FUZZ_EXAMPLES (default 500) examples with a fixed seed (derandomize: the same
files every run, about a minute on 2 cores); developers run more:

    MLTCL_FUZZ_EXAMPLES=5000 python -m pytest -q tests/unit/test_fuzz_scenes.py

and, to draw new files rather than the fixed ones, MLTCL_FUZZ_RANDOM=1.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="hypothesis (the [test] extra) is not installed")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import mltcl  # noqa: E402
from mltcl.errors import MltclError  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data", "scenes")
OBJ = os.path.join(DATA, "features", "quad.obj")
PNG = os.path.join(DATA, "features", "tex.png")
EXR = os.path.join(DATA, "features", "env.exr")
EXAMPLES = int(os.environ.get("MLTCL_FUZZ_EXAMPLES", "500"))
#: every RENDER_EVERY-th loaded scene is rendered (1: all; 500 files are ~170 loads)
RENDER_EVERY = 1

# ---------------------------------------------------------------- values

def mostly(good, bad, p_bad=0.1):
    """``good`` values, ``bad`` ones with probability about p_bad (so that most files get
    past their first property and reach the deeper parts of the loader)."""
    cut = round(100 * (1 - p_bad))     # hypothesis draws small integers more often: good first
    return st.integers(0, 99).flatmap(lambda k: bad if k >= cut else good)


#: numbers that parse but are out of the ordinary: overflow float32 (or float64 after a
#: product), underflow, or are at float32's edges
EXTREME = st.one_of(st.sampled_from(["1e308", "-1e308", "1e39", "-1e39", "1e-39", "1e-320", "1e18", "-1e18",
                                     "3e38", "1e20", "1e-30"]),
                    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr))
#: numbers that do not parse, or are not finite
GARBAGE = st.sampled_from(["nan", "inf", "-inf", "1e", "", "abc", "0x10", " 1 ", "1,2", "--1"])
BAD_NUMBERS = st.one_of(EXTREME, GARBAGE)


def coin(p_true=0.5):
    """True with probability about p_true (hypothesis' own booleans lean to False)."""
    return mostly(st.just(True), st.just(False), 1.0 - p_true)

NUMBERS = mostly(mostly(st.one_of(st.sampled_from(["0", "1", "-1", "0.5", "2", "0.25", "3"]),
                                  st.floats(-10, 10, allow_nan=False).map(repr)), EXTREME, 0.12),
                 GARBAGE, 0.04)
POSITIVE = mostly(st.one_of(st.sampled_from(["1", "0.3", "2", "45", "1.5"]),
                            st.floats(0.01, 100).map(repr)), st.one_of(BAD_NUMBERS, st.sampled_from(["0", "-1"])))
INTS = mostly(st.sampled_from(["1", "2", "3", "4"]), st.one_of(BAD_NUMBERS, st.sampled_from(
    ["0", "-1", "99999999999", "2.5"])))


@st.composite
def vec3(draw, sep=", "):
    n = draw(mostly(st.just(3), st.sampled_from([1, 2, 4])))
    return sep.join(draw(st.lists(NUMBERS, min_size=n, max_size=n)))


@st.composite
def rgb(draw, name):
    tag = draw(mostly(st.sampled_from(["rgb", "spectrum"]), st.just("float"), 0.1))
    value = draw(mostly(st.sampled_from(["0.5", "0.2, 0.4, 0.6", "1", "0", "10"]), vec3(), 0.3))
    return f'<{tag} name="{name}" value="{value}"/>'


@st.composite
def transform(draw, name="to_world"):
    steps = []
    for _ in range(draw(mostly(st.integers(1, 3), st.just(0), 0.2))):
        kind = draw(st.sampled_from(["translate", "scale", "scale1", "rotate", "lookat", "matrix"]))
        if kind == "translate":
            steps.append(f'<translate x="{draw(NUMBERS)}" y="{draw(NUMBERS)}" z="{draw(NUMBERS)}"/>')
        elif kind == "scale":
            axis = draw(st.sampled_from("xyz"))
            steps.append(f'<scale {axis}="{draw(NUMBERS)}"/>')
        elif kind == "scale1":
            steps.append(f'<scale value="{draw(NUMBERS)}"/>')
        elif kind == "rotate":
            steps.append(f'<rotate {draw(st.sampled_from("xyz"))}="1" angle="{draw(NUMBERS)}"/>')
        elif kind == "lookat":
            steps.append(f'<lookat origin="{draw(vec3())}" target="{draw(vec3())}" up="{draw(vec3())}"/>')
        else:
            n = draw(mostly(st.just(16), st.sampled_from([9, 12, 15])))
            vals = draw(st.lists(NUMBERS, min_size=n, max_size=n))
            steps.append(f'<matrix value="{" ".join(vals)}"/>')
    return f'<transform name="{name}">{"".join(steps)}</transform>'


# ---------------------------------------------------------------- plugins

@st.composite
def texture(draw, name):
    if draw(coin()):
        return (f'<texture type="checkerboard" name="{name}">{draw(rgb("color0"))}{draw(rgb("color1"))}'
                f'{draw(transform("to_uv")) if draw(coin()) else ""}</texture>')
    path = draw(mostly(st.sampled_from([PNG, EXR]), st.just("missing.png"), 0.05))
    return f'<texture type="bitmap" name="{name}"><string name="filename" value="{path}"/></texture>'


@st.composite
def bsdf(draw, ids, depth=0):
    kind = draw(mostly(st.sampled_from(["diffuse", "conductor", "roughconductor", "dielectric", "thindielectric",
                                        "plastic", "twosided"]), st.just("nosuch"), 0.05))
    ident = f' id="{draw(st.sampled_from(ids))}"' if ids and draw(coin()) else ""
    body = []
    if kind == "diffuse":
        body.append(draw(texture("reflectance")) if draw(coin()) else draw(rgb("reflectance")))
    elif kind in ("conductor", "roughconductor"):
        if draw(coin()):
            body.append(f'<string name="material" value="{draw(st.sampled_from(["Au", "Cu", "none", "Ag", "Xx"]))}"/>')
        if kind == "roughconductor":
            body.append(f'<float name="alpha" value="{draw(POSITIVE)}"/>')
    elif kind in ("dielectric", "thindielectric", "plastic"):
        body.append(f'<float name="int_ior" value="{draw(POSITIVE)}"/>')
    elif kind == "twosided" and depth < 2:
        body.append(draw(bsdf([], depth + 1)))
    return f'<bsdf type="{kind}"{ident}>{"".join(body)}</bsdf>'


@st.composite
def emitter(draw, area):
    kind = "area" if area else draw(st.sampled_from(["point", "constant", "envmap", "spot", "directional"]))
    value = {"area": "radiance", "constant": "radiance", "directional": "irradiance"}.get(kind, "intensity")
    body = [draw(rgb(value))]
    if kind == "envmap":
        body = [f'<string name="filename" value="{draw(mostly(st.just(EXR), st.just("missing.exr"), 0.05))}"/>',
                f'<float name="scale" value="{draw(POSITIVE)}"/>']
    if kind == "point":
        body.append(f'<point name="position" value="{draw(vec3())}"/>' if draw(coin())
                    else draw(transform()))
    if kind == "spot":                     # at the origin of to_world, lighting along its +z
        body.append(draw(transform()))
        for name in ("cutoff_angle", "beam_width"):
            if draw(coin()):
                body.append(f'<float name="{name}" value="{draw(mostly(POSITIVE, st.sampled_from(["179", "180"])))}"/>')
    if kind == "directional":              # direction or to_world (both: an error)
        if draw(coin()):
            body.append(f'<vector name="direction" value="{draw(vec3())}"/>')
        if draw(coin(0.3)):
            body.append(draw(transform()))
    return f'<emitter type="{kind}">{"".join(body)}</emitter>'


@st.composite
def shape(draw, ids):
    kind = draw(mostly(st.sampled_from(["sphere", "rectangle", "cube", "disk", "cylinder", "obj"]),
                       st.just("nosuch"), 0.05))
    body = []
    if kind == "sphere" and draw(coin()):
        body.append(f'<float name="radius" value="{draw(POSITIVE)}"/>')
        if draw(coin()):
            body.append(f'<point name="center" value="{draw(vec3())}"/>')
    if kind == "cylinder":
        body.append(f'<float name="radius" value="{draw(POSITIVE)}"/>')
    if kind == "obj":
        body.append(f'<string name="filename" value="{draw(mostly(st.just(OBJ), st.just("missing.obj"), 0.05))}"/>')
    if draw(coin()):
        body.append(draw(transform()))
    if draw(coin()):
        body.append(f'<boolean name="flip_normals" value="{draw(mostly(st.sampled_from(["true", "false"]), st.just("2"), 0.05))}"/>')
    which = draw(st.sampled_from(["ref", "bsdf", "none"]))
    if which == "ref" and ids:
        body.append(f'<ref id="{draw(mostly(st.sampled_from(ids), st.just("missing"), 0.05))}"/>')
    elif which == "bsdf":
        body.append(draw(bsdf([])))
    if draw(coin()):
        body.append(draw(emitter(area=True)))
    return f'<shape type="{kind}">{"".join(body)}</shape>'


@st.composite
def sensor(draw):
    kind = draw(mostly(st.sampled_from(["perspective", "thinlens"]), st.just("orthographic")))
    body = [f'<float name="fov" value="{draw(mostly(st.sampled_from(["40", "20", "90"]), POSITIVE, 0.3))}"/>']
    if kind == "thinlens":
        body += [f'<float name="aperture_radius" value="{draw(POSITIVE)}"/>',
                 f'<float name="focus_distance" value="{draw(POSITIVE)}"/>']
    body.append(draw(st.one_of(st.just('<transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" '
                                       'up="0, 1, 0"/></transform>'), transform())))
    w, h = draw(mostly(st.just("2"), st.just("$res"), 0.3)), draw(mostly(st.just("2"), INTS, 0.3))
    rf = draw(mostly(st.sampled_from(["box", "tent", "gaussian"]), st.just("nosuch"), 0.05))
    body.append(f'<film type="hdrfilm"><integer name="width" value="{w}"/><integer name="height" value="{h}"/>'
                f'<rfilter type="{rf}"/></film>')
    body.append(f'<sampler type="independent"><integer name="sample_count" value="{draw(INTS)}"/></sampler>')
    return f'<sensor type="{kind}">{"".join(body)}</sensor>'


@st.composite
def scene_xml(draw):
    version = draw(mostly(st.sampled_from(["3.0.0", "2.1.0", "0.6.0"]), st.sampled_from(["4.0", "x", ""]), 0.05))
    ids = draw(st.lists(st.sampled_from(["a", "b", "white", "light"]), max_size=3, unique=True))
    parts = []
    if draw(mostly(st.just(True), st.just(False), 0.2)):
        parts.append(f'<default name="res" value="{draw(mostly(st.just("2"), INTS, 0.3))}"/>')
    if draw(coin()):
        integ = draw(mostly(st.sampled_from(["path", "bdpt", "pssmlt", "mmlt", "mlt"]),
                            st.sampled_from(["volpath", "nosuch"]), 0.05))
        parts.append(f'<integrator type="{integ}"><integer name="max_depth" value="{draw(INTS)}"/></integrator>')
    if draw(st.integers(0, 9)) > 0:
        parts.append(draw(sensor()))
    for i in ids:
        parts.append(draw(bsdf([i])))
    parts += draw(st.lists(shape(ids), max_size=4))
    if draw(coin()):
        parts.append(draw(emitter(area=False)))
    parts = draw(st.permutations(parts)) if draw(st.integers(0, 4)) == 0 else parts
    return f'<?xml version="1.0"?>\n<scene version="{version}">\n' + "\n".join(parts) + "\n</scene>\n"


# ---------------------------------------------------------------- the property

_loaded = [0]


@settings(max_examples=EXAMPLES, derandomize=not os.environ.get("MLTCL_FUZZ_RANDOM"), deadline=None,
          database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                HealthCheck.function_scoped_fixture])
@given(xml=scene_xml())
def test_load_or_scene_error_render_no_internal_error(xml, tmp_path_factory, device):
    path = tmp_path_factory.mktemp("fuzz") / "scene.xml"
    path.write_text(xml)
    try:
        sc = mltcl.load_scene(str(path))
    except MltclError as e:
        assert str(e).strip(), xml
        return
    _loaded[0] += 1
    if _loaded[0] % RENDER_EVERY:
        return
    sc.camera.width = min(int(sc.camera.width), 2)
    sc.camera.height = min(int(sc.camera.height), 2)
    for integrator in ("path", "bdpt"):
        try:
            img = mltcl.render(sc, integrator=integrator, spp=1, max_depth=3, device=device)
        except MltclError:
            continue
        assert img.shape == (sc.camera.height, sc.camera.width, 3), xml
        assert np.all(np.isfinite(img)), xml   # non-finite samples are left out of the film
