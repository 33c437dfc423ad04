"""Mitsuba 0.5 / 0.6 scene files -> the Mitsuba 3 form, in memory, as Mitsuba 3 does it.

Mitsuba 3 loads a file whose ``<scene version=...>`` is below 2.0.0 by upgrading it
(``upgrade_from_v1`` in src/core/parser.cpp of recent Mitsuba 3, e.g. 3.9.1; ``upgrade_tree``
in the src/core/xml.cpp of earlier 3.x). :func:`upgrade_tree` does the same on one file's
:class:`~mltcl.scene.nodes.Node` tree; an included file is upgraded by its own version:

1. every property name from camelCase to snake_case (``sampleCount`` -> ``sample_count``,
   ``intIOR`` -> ``int_ior``, ``toWorld`` -> ``to_world``); ``<default>`` names stay;
2. ``<lookAt>`` -> ``<lookat>`` (as xml.cpp did; parser.cpp, e.g. in 3.9.1, rejects ``<lookAt>``);
3. ``diffuse_reflectance`` of a ``diffuse`` bsdf -> ``reflectance``;
4. ``uoffset``/``voffset``/``uscale``/``vscale`` -> a ``to_uv`` transform: translate by the
   offsets, then scale.

(xml.cpp also renamed ids starting with ``_`` to ``ID_...__UPGR`` because it
reserves them; mltcl reserves no ids, so they stay as written.)

Then, beyond Mitsuba 3 (which has no plugins of these 0.6 names), the 0.6 names of plugins
mltcl has are mapped (:data:`OLD_PLUGIN_TYPES`, :data:`OLD_PROPERTIES`). The builders
accept the 0.6 leftovers that only change storage or display (``ldrfilm`` and its tone
mapping, ``banner``, ``attach_log``, ``high_quality_edges``, ``focus_distance`` on a
``perspective``, mipmapped ``filter_type``s: noted in ``Scene.ignored``); ``<default>``
may stand inside any element. What remains outside the supported subset (``twoStage``,
crop windows, ...) is reported as for any Mitsuba 3 file: an error with the file:line.
"""
from __future__ import annotations

from typing import Iterator, Optional, Tuple

from .nodes import Node, scene_error

#: properties Mitsuba 0.6 reads that change what is rendered and mltcl does not have:
#: errors, where another unknown property of a 0.5/0.6 element is ignored with a warning
#: (Mitsuba 0.6 warns about an attribute no plugin queried, and renders)
READ_BY_06 = frozenset({"crop_offset_x", "crop_offset_y", "crop_width", "crop_height", "two_stage"})

#: 0.x versions upgraded here (Mitsuba 0.3 files need Mitsuba 0.6's own XSLT upgrade; a
#: 0.4 file differs from 0.5 only in the name of the bump map, as Mitsuba 0.6's
#: data/schema/upgrade_0.5.0.xsl says)
UPGRADED_MINOR_VERSIONS = (4, 5, 6)

#: (tag, 0.6 type) -> the type mltcl renders it with. Mitsuba 0.6's low-discrepancy
#: samplers have no Mitsuba 3 plugin; mltcl ignores the sampler kind (it draws its own
#: random numbers), so they read as "independent" with their sample count.
OLD_PLUGIN_TYPES = {
    ("sampler", "halton"): "independent",
    ("sampler", "hammersley"): "independent",
    ("sampler", "sobol"): "independent",
    ("integrator", "volpath_simple"): "volpath",
}

#: (tag, type, 0.6 property after step 1) -> the mltcl property; None: dropped (it only
#: changes the sample pattern, which mltcl does not use)
OLD_PROPERTIES = {
    ("integrator", "pssmlt", "luminance_samples"): "bootstrap",
    ("sampler", "independent", "scramble"): None,
    ("sampler", "stratified", "dimension"): None,
    ("sampler", "ldsampler", "dimension"): None,
}


def _ascii_lower(c: str) -> bool:
    return "a" <= c <= "z"


def _ascii_upper(c: str) -> bool:
    return "A" <= c <= "Z"


def snake_case(name: str) -> str:
    """Mitsuba 3's camelCase -> snake_case rule: an upper-case letter after a lower-case
    one gets an ``_`` before it, and it and the capitals right after it are lowered
    (``intIOR`` -> ``int_ior``, ``toWorld`` -> ``to_world``)."""
    out = []
    i = 0
    while i < len(name):
        c = name[i]
        if i > 0 and _ascii_lower(name[i - 1]) and _ascii_upper(c):
            out.append("_" + c.lower())
            while i + 1 < len(name) and _ascii_upper(name[i + 1]):
                i += 1
                out.append(name[i].lower())
        else:
            out.append(c)
        i += 1
    return "".join(out)


def parse_version(node: Node, text: str) -> Tuple[int, int, int]:
    """``"0.6.0"`` -> (0, 6, 0); Mitsuba 3 wants three numbers."""
    parts = text.replace(" ", ".").split(".")
    parts = [p for p in parts if p]
    try:
        if len(parts) != 3:
            raise ValueError
        return tuple(int(p) for p in parts)  # type: ignore[return-value]
    except ValueError:
        raise scene_error(node, f'bad scene version "{text}": a version has three numbers, e.g. "3.0.0"')


def needs_upgrade(version: Tuple[int, int, int]) -> bool:
    return version[0] < 2


def _walk(node: Node) -> Iterator[Node]:
    yield node
    for c in node.children:
        yield from _walk(c)


def _float_attr(n: Node) -> float:
    v = n.attrs.get("value")
    try:
        return float(v)
    except (TypeError, ValueError):
        raise scene_error(n, f'<float name="{n.attrs.get("name")}">: could not parse "{v}" as a number')


def _to_uv(parent: Node) -> None:
    """Step 4 on one element: its uoffset/voffset/uscale/vscale floats -> to_uv."""
    found = {}
    for c in list(parent.children):
        nm = c.attrs.get("name")
        if c.tag == "float" and nm in ("uoffset", "voffset", "uscale", "vscale") and nm not in found:
            found[nm] = _float_attr(c)
            parent.children.remove(c)
    if not found:
        return
    offset = (found.get("uoffset", 0.0), found.get("voffset", 0.0))
    scale = (found.get("uscale", 1.0), found.get("vscale", 1.0))
    trafo = Node("transform", {"name": "to_uv"}, parent.file, parent.line)
    if offset != (0.0, 0.0):
        trafo.children.append(Node("translate", {"x": repr(offset[0]), "y": repr(offset[1])},
                                   parent.file, parent.line))
    if scale != (1.0, 1.0):
        trafo.children.append(Node("scale", {"x": repr(scale[0]), "y": repr(scale[1])},
                                   parent.file, parent.line))
    parent.children.append(trafo)


def _old_names(node: Node) -> None:
    """0.6 plugin and property names of mltcl's plugins (after Mitsuba 3's steps)."""
    for n in _walk(node):
        t = n.attrs.get("type")
        if t is None:
            continue
        t = n.attrs["type"] = OLD_PLUGIN_TYPES.get((n.tag, t), t)
        for c in list(n.children):
            key = (n.tag, t, c.attrs.get("name"))
            if key in OLD_PROPERTIES:
                new = OLD_PROPERTIES[key]
                if new is None:
                    n.children.remove(c)
                else:
                    c.attrs["name"] = new
        if n.tag == "integrator" and t == "pssmlt":
            _pssmlt_bidirectional(n)
        _smooth_bsdf_roughness(n)


#: roughness properties 0.6's smooth BSDFs were often given and ignored (rendering them
#: smooth); upgraded files drop them, as 0.6 rendered them
SMOOTH_BSDF_IGNORED = {"conductor", "dielectric", "plastic", "thindielectric"}
ROUGHNESS_PROPERTIES = {"alpha", "alpha_u", "alpha_v", "distribution"}


def _smooth_bsdf_roughness(n: Node) -> None:
    if n.tag == "bsdf" and n.attrs.get("type") in SMOOTH_BSDF_IGNORED:
        n.children = [c for c in n.children if c.attrs.get("name") not in ROUGHNESS_PROPERTIES]


def _pssmlt_bidirectional(n: Node) -> None:
    """0.6's pssmlt runs over BDPT when ``bidirectional`` is true; mltcl's runs over the
    path tracer (the same image in expectation), so only an explicit true is an error."""
    for c in list(n.children):
        if c.attrs.get("name") == "bidirectional":
            if c.tag == "boolean" and c.attrs.get("value", "").strip().lower() == "false":
                n.children.remove(c)
            else:
                raise scene_error(c, 'pssmlt: bidirectional="true" (Mitsuba 0.6 PSSMLT over BDPT) is not '
                                     'supported; mltcl\'s pssmlt runs over the path tracer: remove the '
                                     'property or set it to "false"')


def upgrade_tree(root: Node, version: Optional[Tuple[int, int, int]]) -> None:
    """Rewrite one file's tree from Mitsuba 0.5/0.6 form to Mitsuba 3 form in place
    (nothing to do for version None or >= 2.0.0)."""
    if version is None or not needs_upgrade(version):
        return
    nodes = list(_walk(root))
    for n in nodes:
        n.legacy = True
        if version[1] == 4 and n.tag == "bsdf" and n.attrs.get("type") == "bump":    # 0.4 -> 0.5
            n.attrs["type"] = "bumpmap"
    for n in nodes:                                            # 1. camelCase names
        if "name" in n.attrs and n.tag != "default":
            n.attrs["name"] = snake_case(n.attrs["name"])
    for n in nodes:                                            # 2. <lookAt>
        if n.tag == "lookAt":
            n.tag = "lookat"
    for n in nodes:                                            # 3. diffuse_reflectance
        if n.tag == "bsdf" and n.attrs.get("type") == "diffuse":
            for c in n.children:
                if c.attrs.get("name") == "diffuse_reflectance":
                    c.attrs["name"] = "reflectance"
    for n in nodes:                                            # 4. to_uv
        _to_uv(n)
    _old_names(root)
