"""``<bsdf>``: diffuse, dielectric, (rough)conductor, plastic, and the twosided wrapper.

Reflectance-like properties take a colour or a texture (:func:`spectrum_or_texture`);
indices of refraction take a number or a name from ``tables.IOR_TABLE``; conductors take
a ``material`` from ``tables.CONDUCTOR_TABLE`` or explicit ``eta``/``k``.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .nodes import PY_VALUE_TAG, scene_error
from .registry import builder
from .tables import CONDUCTOR_TABLE, IOR_TABLE
from .types import Bsdf, Texture


def _bsdf(node) -> Bsdf:
    return Bsdf(kind=node.attrs["type"], id=node.attrs.get("id", ""), loc=node.loc)


def spectrum_or_texture(ld, p, name, default):
    """A reflectance: a colour (default: ``default``), a nested named ``<texture>``, a
    ``<ref>`` to one, or (dict form) a Texture object."""
    c = p.props.get(name)
    if c is None:
        return p.color(name, default)
    if c.tag == "texture":
        return ld.build(c)
    if c.tag == "ref":
        val, _ = ld.resolve(c, ("texture",))
        return val
    if c.tag == PY_VALUE_TAG and isinstance(c.py, Texture):
        return c.py
    return p.color(name, default)


def _ior(p, name, default):
    """An index of refraction: a positive number or a name from IOR_TABLE (any case);
    ``default`` is a table name."""
    c = p.props.get(name)
    if c is None:
        return IOR_TABLE[default]
    if c.tag == "string" or (c.tag == PY_VALUE_TAG and isinstance(c.py, str)):
        s = p.string(name, default)
        if s.lower() not in IOR_TABLE:
            raise scene_error(c, f'{p.what}: unknown {name} material "{s}"; known: '
                                 + ", ".join(sorted(IOR_TABLE)))
        return IOR_TABLE[s.lower()]
    return p.float(name, IOR_TABLE[default], positive=True)


@builder("bsdf", "diffuse", props=("reflectance",))
def build_diffuse(ld, node, p):
    b = _bsdf(node)
    b.reflectance = spectrum_or_texture(ld, p, "reflectance", 0.5)
    p.check()
    return b


@builder("bsdf", "dielectric",
         props=("int_ior", "ext_ior", "specular_reflectance", "specular_transmittance"))
def build_dielectric(ld, node, p):
    b = _bsdf(node)
    b.int_ior = _ior(p, "int_ior", "bk7")
    b.ext_ior = _ior(p, "ext_ior", "air")
    b.specular_reflectance = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    b.specular_transmittance = spectrum_or_texture(ld, p, "specular_transmittance", 1.0)
    p.check()
    return b


_CONDUCTOR_PROPS = ("material", "eta", "k", "specular_reflectance")


def _conductor(ld, node, p) -> Bsdf:
    """The properties conductor and roughconductor share: (eta, k) and the tint."""
    b = _bsdf(node)
    mat = p.string("material", "none", tuple(CONDUCTOR_TABLE))
    if (p.has("eta") or p.has("k")) and p.has("material"):
        raise scene_error(p.node_of("material"), f"{node.what}: give either material or eta/k, not both")
    eta, k = CONDUCTOR_TABLE[mat]
    if p.has("eta") or p.has("k"):
        # one of them given: the other is that of the perfect mirror
        eta, k = CONDUCTOR_TABLE["none"]
        if p.has("eta"):
            eta = p.color("eta", None)
        if p.has("k"):
            k = p.color("k", None)
    b.eta = np.array(eta, dtype=np.float64)
    b.k = np.array(k, dtype=np.float64)
    b.specular_reflectance = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    return b


@builder("bsdf", "conductor", props=_CONDUCTOR_PROPS)
def build_conductor(ld, node, p):
    b = _conductor(ld, node, p)
    p.check()
    return b


@builder("bsdf", "roughconductor",
         props=_CONDUCTOR_PROPS + ("distribution", "alpha", "alpha_u", "alpha_v", "sample_visible"))
def build_roughconductor(ld, node, p):
    b = _conductor(ld, node, p)
    b.distribution = p.string("distribution", b.distribution, ("beckmann", "ggx"))
    p.bool("sample_visible", True)
    if p.has("alpha_u") or p.has("alpha_v"):
        if p.has("alpha"):
            raise scene_error(p.node_of("alpha"), f"{node.what}: give alpha or alpha_u/alpha_v, not both")
        au = p.float("alpha_u", b.alpha, minimum=0.0)
        av = p.float("alpha_v", b.alpha, minimum=0.0)
        if au != av:
            raise scene_error(p.node_of("alpha_v"), f"{node.what}: alpha_u != alpha_v: anisotropic not supported")
        b.alpha = au
    else:
        b.alpha = p.float("alpha", b.alpha, minimum=0.0)
    p.check()
    return b


@builder("bsdf", "plastic",
         props=("diffuse_reflectance", "specular_reflectance", "int_ior", "ext_ior", "nonlinear"))
def build_plastic(ld, node, p):
    b = _bsdf(node)
    b.diffuse_reflectance = spectrum_or_texture(ld, p, "diffuse_reflectance", 0.5)
    b.specular_reflectance = spectrum_or_texture(ld, p, "specular_reflectance", 1.0)
    b.int_ior = _ior(p, "int_ior", "polypropylene")
    b.ext_ior = _ior(p, "ext_ior", "air")
    b.nonlinear = p.bool("nonlinear", b.nonlinear)
    p.check()
    return b


@builder("bsdf", "twosided", nested=("bsdf", "ref"))
def build_twosided(ld, node, p):
    """The wrapped bsdf (nested or referenced) with ``twosided`` set, under this id."""
    p.check()
    inner = p.nested
    if len(inner) != 1:
        raise scene_error(node, f"{node.what}: must wrap exactly one nested <bsdf> (found {len(inner)})")
    c = inner[0]
    if c.tag == "ref":
        idx, _ = ld.resolve(c, ("bsdf",))
        src = ld.scene.bsdfs[idx]
    else:
        src = ld.build(c)
    if src.twosided:
        raise scene_error(c, f"{node.what}: nested twosided bsdfs are not supported")
    return dataclasses.replace(src, twosided=True, id=node.attrs.get("id", ""), loc=node.loc)
