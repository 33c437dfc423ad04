"""Compatibility names: the Mitsuba XML reader now lives in several modules.

``load.py`` has the entry points, ``xml_reader.py`` the XML parsing, ``values.py`` the
value parsers, ``tables.py`` the named materials (see ``mltcl/scene/__init__.py``).
"""
from .load import load_dict, load_scene, load_string, load_xml  # noqa: F401
from .tables import CONDUCTOR_TABLE, IOR_TABLE  # noqa: F401
from .values import look_at  # noqa: F401
