"""``mixturebsdf`` (Mitsuba 0.6) of two BSDFs with ``weights`` w_0, w_1 that sum to 1: the
sum w_0 f_0 + w_1 f_1 is the blendbsdf of the two with weight w_1 (blendbsdf.py), as Mitsuba
3's documentation suggests for it. More parts, or weights that do not sum to 1 (which 0.6
renders darker, or rescales with ``ensureEnergyConservation``), are an error."""
from ..nodes import scene_error
from ..registry import builder
from .blendbsdf import blend


@builder("bsdf", "mixturebsdf", props=("weights", "ensure_energy_conservation"), nested=("bsdf", "ref"))
def build(ld, node, p):
    text = p.string("weights", "")
    p.bool("ensure_energy_conservation", True)
    p.check()
    try:
        w = [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        raise p.error("weights", f'"{text}" is not a list of numbers')
    if len(w) != 2 or len(p.nested) != 2:
        raise scene_error(node, f"{node.what}: only a mixture of two BSDFs is supported (as a blendbsdf); "
                                f"found {len(w)} weights and {len(p.nested)} nested BSDFs")
    if any(x < 0.0 for x in w) or abs(w[0] + w[1] - 1.0) > 1e-4:
        raise p.error("weights", f"{w} must be at least 0 and sum to 1 (they read as a blendbsdf)")
    return blend(ld, node, p, [w[1]] * 3)
