"""Scene loading: Mitsuba 3 XML subset and the dict form -> ``mltcl.scene.types.Scene``."""
from .mitsuba_xml import load_dict, load_scene, load_string, load_xml  # noqa: F401
from .types import (Bsdf, Camera, Emitter, Loc, Mesh, RenderDefaults, Scene,  # noqa: F401
                    Sphere, Texture)
