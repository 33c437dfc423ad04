"""``<bsdf>``: the builders live with their plug-ins, one module per BSDF in ``bsdfs/``
(declarations: ``bsdf_plugin.py``); importing this registers them all.

Reflectance-like properties take a colour or a texture (``spectrum_or_texture``);
indices of refraction take a number or a name from ``tables.IOR_TABLE``; conductors take
a ``material`` from ``tables.CONDUCTOR_TABLE`` or explicit ``eta``/``k``.
"""
from . import bsdfs  # noqa: F401
from .bsdf_plugin import BSDF_MODIFIERS, BSDF_PLUGINS, spectrum_or_texture  # noqa: F401
