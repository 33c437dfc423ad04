"""Builders of scene plugins, registered by (tag, type), each declaring what it reads.

A builder turns one plugin element into host scene objects (``types.py``)::

    @builder("bsdf", "diffuse", props=("reflectance",))
    def build_diffuse(ld, node, p):      # loader, the element, its Props
        ...read p...
        p.check()                        # rejects what the declaration does not name
        return Bsdf(...)

``props`` are the property names the builder reads and ``nested`` the tags of the
nested plugins it accepts; :class:`~mltcl.scene.props.Props` rejects everything else
with the file:line of the culprit. The types registered for a tag, in registration
order, are what the scene format supports (the "supported:" list of an error), and the
dict form derives a plugin's tag from its type through this registry.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Dict, Tuple

from .nodes import Node, scene_error


@dataclass(frozen=True)
class Builder:
    tag: str
    type: str
    build: Callable
    props: Tuple[str, ...] = ()
    nested: Tuple[str, ...] = ()


_BUILDERS: Dict[Tuple[str, str], Builder] = {}

# Mitsuba plugin types known not to be supported: the dict form still recognises their
# tag (so its error says "unsupported bsdf type" rather than "unknown plugin type").
UNSUPPORTED_TYPES: Dict[str, Tuple[str, ...]] = {
    "medium": ("homogeneous", "heterogeneous"),
    "phase": ("isotropic", "hg", "rayleigh", "sggx", "blendphase", "tabphase"),
    "volume": ("gridvolume", "constvolume"),
    "bsdf": ("principled", "principledthin", "hair", "measured", "pplastic", "polarizer", "retarder",
             "circular",
             # Mitsuba 0.6's, which Mitsuba 3 has no form of
             "roughcoating", "difftrans", "hk",
             "irawan", "dipole", "sssbrdf"),
    "emitter": ("projector", "directionalarea", "collimated"),
    "sensor": ("orthographic",),
    # Mitsuba 3's, then Mitsuba 0.6's and other renderers' (a file may still name them)
    "integrator": ("volpath", "volpathmis", "prbvolpath", "direct", "ptracer", "aov", "moment", "prb",
                   "prb_basic", "direct_projective", "prb_projective", "stokes", "depth",
                   "sppm", "ppm", "photonmapper", "vpl", "ao", "erpt", "adaptive", "irrcache",
                   "multichannel", "field", "vcm", "guided", "guided_path"),
}
# ... and what the error adds for some of them
_UNSUPPORTED_HINTS = {
    ("bsdf", "roughcoating"): "Mitsuba 0.6's roughcoating has no Mitsuba 3 form; the nearest is roughplastic",
    ("integrator", "volpath"): "media are not supported",
    ("integrator", "volpathmis"): "media are not supported",
    ("integrator", "prbvolpath"): "media are not supported",
    ("shape", "hair"): "hair is not supported",
    ("shape", "bsplinecurve"): "curves are not supported",
    ("shape", "linearcurve"): "curves are not supported",
    ("shape", "shapegroup"): "instancing is not supported",
    ("shape", "instance"): "instancing is not supported",
}
#: elements of whole features mltcl does not have: what an error says wherever they appear
UNSUPPORTED_ELEMENTS = {"medium": "media are not supported", "phase": "media are not supported",
                        "volume": "media (volume grids) are not supported"}
# ... and for every unsupported type of some tags
_TAG_HINTS = {"integrator": "; or choose one: --integrator NAME, render(..., integrator=NAME)"}


def builder(tag: str, *types: str, props=(), nested=()):
    """Register the decorated function as the builder of ``<tag type=t>`` for each t.
    The order of registration is the order of the "supported:" lists in errors."""
    def register(fn):
        for t in types:
            assert (tag, t) not in _BUILDERS, f"two builders for <{tag} type={t!r}>"
            _BUILDERS[(tag, t)] = Builder(tag, t, fn, tuple(props), tuple(nested))
        return fn
    return register


# tag -> a function giving that tag's builders when asked (for plugins declared elsewhere,
# e.g. <integrator>, whose types and properties are the integrator registry's)
_PROVIDERS: Dict[str, Callable[[], Tuple[Builder, ...]]] = {}


def builders_from(tag: str, provider: Callable[[], Tuple[Builder, ...]]) -> None:
    """Let ``provider()`` give the builders of ``<tag>`` at every lookup."""
    _PROVIDERS[tag] = provider


def _builders() -> Dict[Tuple[str, str], Builder]:
    if not _PROVIDERS:
        return _BUILDERS
    out = dict(_BUILDERS)
    for tag, provider in _PROVIDERS.items():
        out.update(((tag, b.type), b) for b in provider())
    return out


def types_of(tag: str) -> Tuple[str, ...]:
    """The supported types of plugin ``tag``, in registration order."""
    return tuple(t for (g, t) in _builders() if g == tag)


def tag_of_type() -> Dict[str, str]:
    """type -> tag for every registered and every known-unsupported type."""
    out = {t: g for (g, t) in _builders()}
    for g, types in UNSUPPORTED_TYPES.items():
        out.update((t, g) for t in types)
    return out


def plugin_type(node: Node) -> str:
    """The ``type`` of a plugin element, which must be one registered for its tag."""
    allowed = types_of(node.tag)
    t = node.attrs.get("type")
    if t is None:
        raise scene_error(node, f'<{node.tag}> needs a "type" attribute; supported: ' + ", ".join(allowed))
    if t not in allowed:
        hint = _UNSUPPORTED_HINTS.get((node.tag, t))
        extra = f" ({hint})" if hint else ""
        raise scene_error(node, f'unsupported {node.tag} type "{t}"{extra}; supported: ' + ", ".join(allowed)
                          + _TAG_HINTS.get(node.tag, ""))
    return t


def builder_of(node: Node) -> Builder:
    """The builder of a plugin element (its type checked by :func:`plugin_type`)."""
    return _builders()[(node.tag, plugin_type(node))]
